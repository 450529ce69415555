"""The service on a bus: 05_AssignTasks' algebra end to end, errors, configuration, results."""

from __future__ import annotations

import math
import random
import xml.etree.ElementTree as ET

import pytest

from services.assignment.service import AssignmentTreeBranchBoundService
from services.bus import Bus
from services.clock import Clock
from services.messages import LmcpObject, cmasi, uxtask

ASSIGN_TASKS = "|(.(p1 +(p3 p5)) .(p2 p4 p6))"
COMPOSITIONS = {
    1: "+(p1 p2)",
    2: "+(p1 p2)",
    3: "+(+(p1 p2) +(p3 p4))",
    4: "+(+(p1 p2) +(p3 p4))",
    5: "+(p1 p2 p3)",
    6: "+(p1 p2 p3)",
}


def _messages(rid: int = 1, relationships: str = ASSIGN_TASKS, seed: int = 5):
    """A UniqueAutomationRequest, six TaskPlanOptions and their cost matrix (2 vehicles)."""
    rng = random.Random(seed)
    vehicles = {1: (0.0, 0.0), 2: (6000.0, 0.0)}
    plans, ends = [], {}
    for task, comp in COMPOSITIONS.items():
        options = []
        for oid in range(1, comp.count("p") + 1):
            a = (rng.uniform(0, 8000), rng.uniform(0, 8000))
            b = (a[0] + rng.uniform(-500, 500), a[1] + rng.uniform(-500, 500))
            ends[(task, oid)] = (a, b)
            eligible = [2] if (task, oid) == (6, 3) else []
            options.append(
                uxtask.TaskOption(
                    TaskID=task,
                    OptionID=oid,
                    EligibleEntities=eligible,
                    Cost=round(math.dist(a, b) / 22 * 1000),
                )
            )
        plans.append(
            uxtask.TaskPlanOptions(
                CorrespondingAutomationRequestID=rid, TaskID=task, Composition=comp, Options=options
            )
        )

    def ms(p, q):
        return round(math.dist(p, q) / 22 * 1000)

    costs = []
    for v, home in vehicles.items():
        for dest, (begin, _) in ends.items():
            costs.append(
                uxtask.TaskOptionCost(
                    VehicleID=v,
                    DestinationTaskID=dest[0],
                    DestinationTaskOption=dest[1],
                    TimeToGo=ms(home, begin),
                )
            )
            for frm, (_, end) in ends.items():
                if frm[0] != dest[0]:
                    costs.append(
                        uxtask.TaskOptionCost(
                            VehicleID=v,
                            IntialTaskID=frm[0],
                            IntialTaskOption=frm[1],
                            DestinationTaskID=dest[0],
                            DestinationTaskOption=dest[1],
                            TimeToGo=ms(end, begin),
                        )
                    )
    request = uxtask.UniqueAutomationRequest(
        RequestID=rid,
        OriginalRequest=cmasi.AutomationRequest(
            EntityList=[1, 2],
            TaskList=list(COMPOSITIONS),
            TaskRelationships=relationships,
            OperatingRegion=10,
        ),
    )
    matrix = uxtask.AssignmentCostMatrix(
        CorrespondingAutomationRequestID=rid,
        TaskLevelRelationship=relationships,
        TaskList=list(COMPOSITIONS),
        OperatingRegion=10,
        CostMatrix=costs,
    )
    return request, plans, matrix


def _bus(**cfg: str) -> tuple[Bus, AssignmentTreeBranchBoundService, list[LmcpObject]]:
    bus = Bus(Clock())
    seen: list[LmcpObject] = []
    bus.observers.append(lambda env: seen.append(env.msg))
    svc = AssignmentTreeBranchBoundService()
    svc.configure(ET.Element("Service", {"Type": svc.TYPE_NAME, **cfg}))
    bus.add(svc)
    return bus, svc, seen


def _summaries(seen: list[LmcpObject]) -> list[uxtask.TaskAssignmentSummary]:
    return [m for m in seen if isinstance(m, uxtask.TaskAssignmentSummary)]


def _errors(seen: list[LmcpObject]) -> list[cmasi.ServiceStatus]:
    return [
        m
        for m in seen
        if isinstance(m, cmasi.ServiceStatus) and m.StatusType == cmasi.ServiceStatusType.Error
    ]


@pytest.mark.parametrize("options_first", [True, False])
def test_assign_tasks_algebra_end_to_end(options_first: bool) -> None:
    bus, svc, seen = _bus(NumberNodesMaximum="0", CostFunction="MINMAX")
    request, plans, matrix = _messages()
    order = [*plans, request, matrix] if options_first else [matrix, request, *plans]
    for msg in order:
        bus.publish(msg, sender="test")
    bus.run_until_idle()
    assert bus.faults == []
    [summary] = _summaries(seen)
    assert summary.CorrespondingAutomationRequestID == 1 and summary.OperatingRegion == 10
    tasks = [a.TaskID for a in summary.TaskList]
    assert sorted(tasks) in ([1, 2, 3, 4, 6], [1, 2, 4, 5, 6])  # one branch of +(p3 p5)
    chosen = 3 if 3 in tasks else 5
    assert tasks.index(1) < tasks.index(chosen)
    assert tasks.index(2) < tasks.index(4) < tasks.index(6)
    for v in (1, 2):
        mine = [a for a in summary.TaskList if a.AssignedVehicle == v]
        times = [a.TimeTaskCompleted for a in mine]
        assert times == sorted(times)
        order_v = [a.TaskID for a in mine]
        for before, after in ((1, chosen), (2, 4), (4, 6), (2, 6)):
            if before in order_v and after in order_v:
                assert order_v.index(before) < order_v.index(after)
    assert all(a.TimeThreshold == 0 for a in summary.TaskList)
    six = next(a for a in summary.TaskList if a.TaskID == 6)
    assert six.OptionID != 3 or six.AssignedVehicle == 2
    [result] = svc.results
    assert result["RequestID"] == 1 and result["Optimal"] is True
    assert result["Cost"] == max(a.TimeTaskCompleted for a in summary.TaskList)
    assert result["Nodes"] > 1 and result["Seconds"] >= 0
    info = [m for m in seen if isinstance(m, cmasi.ServiceStatus)]
    assert [kv.Key for m in info for kv in m.Info] == ["AssignmentComplete"]


def test_cost_function_setting_is_used() -> None:
    costs = {}
    for fn in ("MINMAX", "CUMULATIVE"):
        bus, svc, seen = _bus(CostFunction=fn)
        request, plans, matrix = _messages()
        for msg in [request, *plans, matrix]:
            bus.publish(msg, sender="test")
        bus.run_until_idle()
        [summary] = _summaries(seen)
        finish = {}
        for a in summary.TaskList:
            finish[a.AssignedVehicle] = a.TimeTaskCompleted
        costs[fn] = (svc.results[0]["Cost"], max(finish.values()), sum(finish.values()))
    assert costs["MINMAX"][0] == costs["MINMAX"][1]
    assert costs["CUMULATIVE"][0] == costs["CUMULATIVE"][2]
    assert costs["CUMULATIVE"][2] <= costs["MINMAX"][2]
    assert costs["MINMAX"][1] <= costs["CUMULATIVE"][1]


def test_node_limit_from_config() -> None:
    bus, svc, seen = _bus(NumberNodesMaximum="5")
    request, plans, matrix = _messages()
    for msg in [request, *plans, matrix]:
        bus.publish(msg, sender="test")
    bus.run_until_idle()
    assert len(_summaries(seen)) == 1
    assert svc.results[0]["Optimal"] is False
    assert svc.last_result.stopped == "nodes" and svc.last_result.complete == 1


def test_bad_algebra_is_an_error_and_no_summary() -> None:
    bus, svc, seen = _bus()
    request, plans, matrix = _messages(relationships="|(.(p1 +(p3 p5)) .(p2 p4 p6)")
    for msg in [request, *plans, matrix]:
        bus.publish(msg, sender="test")
    bus.run_until_idle()
    assert bus.faults == [] and _summaries(seen) == []
    [err] = _errors(seen)
    assert err.Info[0].Key == "No UniqueAutomationResponse"
    assert err.Info[0].Value.startswith("AssignmentTree: algebra parse error at position 28")
    assert svc.results == [
        {"RequestID": 1, "Cost": None, "Optimal": False, "Nodes": 0, "Seconds": 0.0}
    ]


def test_unknown_task_in_algebra_and_infeasible_request() -> None:
    bus, svc, seen = _bus()
    request, plans, matrix = _messages(rid=1, relationships="|(p1 p9)")
    for msg in [request, *plans, matrix]:
        bus.publish(msg, sender="test")
    request, plans, matrix = _messages(rid=2)
    matrix.CostMatrix = [c for c in matrix.CostMatrix if c.DestinationTaskID != 4]
    for msg in [request, *plans, matrix]:
        bus.publish(msg, sender="test")
    bus.run_until_idle()
    assert bus.faults == [] and _summaries(seen) == []
    first, second = (e.Info[0].Value for e in _errors(seen))
    assert "Composition not found for Task Id[9]" in first
    assert second.startswith("AssignmentTree: Assignment not found:") and "task 4" in second
    assert [r["RequestID"] for r in svc.results] == [1, 2]
    assert svc.results[1]["Cost"] is None


def test_waits_for_every_task_and_keys_by_request() -> None:
    bus, svc, seen = _bus()
    r1, p1, m1 = _messages(rid=1)
    r2, p2, m2 = _messages(rid=2, relationships="", seed=9)
    for msg in [r1, r2, m2, m1, *p1[:-1], *p2]:
        bus.publish(msg, sender="test")
    bus.run_until_idle()
    assert [s.CorrespondingAutomationRequestID for s in _summaries(seen)] == [2]
    bus.publish(p1[-1], sender="test")
    bus.run_until_idle()
    assert [s.CorrespondingAutomationRequestID for s in _summaries(seen)] == [2, 1]
    assert [r["RequestID"] for r in svc.results] == [2, 1]
    assert len(_summaries(seen)[0].TaskList) == 6  # default: all six tasks in parallel


def test_time_budget_through_injected_clock() -> None:
    ticks = iter(range(0, 10**9, 1))
    bus = Bus(Clock())
    svc = AssignmentTreeBranchBoundService(time_source=lambda: next(ticks) / 1000)
    svc.configure(TimeBudget_ms="40")
    bus.add(svc)
    request, plans, matrix = _messages(relationships="")
    for msg in [request, *plans, matrix]:
        bus.publish(msg, sender="test")
    bus.run_until_idle()
    assert bus.faults == []
    assert svc.last_result.stopped == "time" and svc.results[0]["Optimal"] is False


def test_default_budget_grows_with_the_instance_and_an_explicit_one_is_honoured(
    monkeypatch,
) -> None:
    import services.assignment.service as module
    from services.assignment.instances import euclidean, mixed
    from services.assignment.problem import from_messages
    from services.assignment.search import default_budget_s

    assert default_budget_s(euclidean(2, 8, 1)) < default_budget_s(mixed(20, 60, 1))
    request, plans, matrix = _messages(relationships="")
    inst = from_messages(request, {p.TaskID: p for p in plans}, matrix)
    budgets: list[float | None] = []
    real = module.solve

    def spy(inst, function, node_limit, budget, clock, *more):
        budgets.append(budget)
        return real(inst, function, node_limit, budget, clock, *more)

    monkeypatch.setattr(module, "solve", spy)
    for cfg in ({}, {"TimeBudget_ms": "40"}, {"TimeBudget_ms": "0"}):
        svc = AssignmentTreeBranchBoundService()
        svc.configure(**cfg)
        bus = Bus(Clock())
        bus.add(svc)
        for msg in [request, *plans, matrix]:
            bus.publish(msg, sender="test")
        bus.run_until_idle()
        assert svc.results and svc.results[-1]["Cost"] is not None
    assert budgets == [default_budget_s(inst), 0.04, None]


def test_walk_chains_chooses_whether_a_helper_may_walk(monkeypatch) -> None:
    """By default the service hands the search a forked walker (which itself declines where
    forking is unsafe); WalkChains="1" walks alone; a replayed search never forks."""
    import services.assignment.service as module
    from services.assignment.walker import ForkWalker

    request, plans, matrix = _messages(relationships="")
    walkers: list[object] = []
    real = module.solve

    def spy(inst, function, node_limit, budget, clock, improve, walker, helper):
        walkers.append(walker)
        return real(inst, function, node_limit, budget, clock, improve, walker, helper)

    monkeypatch.setattr(module, "solve", spy)
    for cfg, replay in (({}, False), ({"WalkChains": "1"}, False), ({}, True)):
        svc = AssignmentTreeBranchBoundService()
        svc.configure(**cfg)
        if replay:
            svc.replay_cuts = {request.RequestID: []}
        bus = Bus(Clock())
        bus.add(svc)
        for msg in [request, *plans, matrix]:
            bus.publish(msg, sender="test")
        bus.run_until_idle()
    assert [type(w) for w in walkers] == [ForkWalker, type(None), type(None)]
