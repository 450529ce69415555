"""RouteAggregatorService: the aggregator (RouteRequest) and collector (AssignmentCostMatrix)."""

from __future__ import annotations

from pathlib import Path

import pytest

from services.bus import Bus
from services.clock import Clock
from services.context import ScenarioContext
from services.messages import cmasi, route, uxtask, vehicles
from services.routing.aggregator import RouteAggregatorService
from services.routing.visibility_planner import RoutePlannerVisibilityService
from services.scenario import load_scenario
from services.service import Service
from tests.unit.test_routing_visibility import FRAME, Probe, air_config, leg, loc, rect_zone

SCENARIO = Path(__file__).resolve().parents[3] / "shared/scenarios/openuxas/05_AssignTasks"


class HoldingPlanner(Service):
    """An aircraft planner that answers only when told to, so requests stay in flight."""

    TYPE_NAME = "HoldingPlanner"

    def start(self) -> None:
        self.held: list[tuple[str, route.RoutePlanRequest]] = []
        self.on(route.RoutePlanRequest, lambda m: self.held.append((self.envelope.sender, m)))
        self.join("AircraftPathPlanner")

    def release(self, index: int, cost: int = 1000) -> None:
        sender, req = self.held.pop(index)
        plans = [route.RoutePlan(RouteID=c.RouteID, RouteCost=cost) for c in req.RouteRequests]
        resp = route.RoutePlanResponse(
            ResponseID=req.RequestID, VehicleID=req.VehicleID, RouteResponses=plans
        )
        self.send(resp, sender)


def task_points(task: cmasi.Task) -> list[cmasi.Location3D]:
    """Two hand-picked option ends per task: the search point, the line's ends, two corners
    of an area (or its centre)."""
    if isinstance(task, cmasi.PointSearchTask):
        return [task.SearchLocation, task.SearchLocation]
    if isinstance(task, cmasi.LineSearchTask):
        return [task.PointList[0], task.PointList[-1]]
    area = task.SearchArea
    if isinstance(area, cmasi.Circle):
        return [area.CenterPoint, area.CenterPoint]
    pts = area.BoundaryPoints
    return [pts[0], pts[len(pts) // 2]]


def hand_made_options(request_id: int, task: cmasi.Task) -> uxtask.TaskPlanOptions:
    a, b = task_points(task)
    options = [
        uxtask.TaskOption(
            TaskID=task.TaskID,
            OptionID=10,
            Cost=5000,
            StartLocation=a,
            EndLocation=b,
            StartHeading=0.0,
            EndHeading=90.0,
        ),
        uxtask.TaskOption(
            TaskID=task.TaskID,
            OptionID=11,
            Cost=5000,
            StartLocation=b,
            EndLocation=a,
            StartHeading=180.0,
            EndHeading=270.0,
        ),
    ]
    return uxtask.TaskPlanOptions(
        CorrespondingAutomationRequestID=request_id,
        TaskID=task.TaskID,
        Composition="+(p10 p11)",
        Options=options,
    )


@pytest.mark.parametrize("merge", [False, True])
def test_collector_builds_complete_matrix_for_05_assign_tasks(merge):
    scenario = load_scenario(SCENARIO / "AssignTasks_cfg.xml")
    bus = Bus(Clock())
    aggregator = RouteAggregatorService(scenario.context)
    aggregator.configure(MergeEquivalentOptions=str(merge).lower())
    bus.add(aggregator)
    planner = RoutePlannerVisibilityService(scenario.context)
    planner.configure()
    bus.add(planner)
    probe = bus.add(Probe(uxtask.AssignmentCostMatrix, cmasi.ServiceStatus))
    tasks = scenario.objects(cmasi.Task)
    (request,) = scenario.objects(cmasi.AutomationRequest)
    for msg in scenario.objects():
        if not isinstance(msg, (cmasi.Task, cmasi.AutomationRequest)):
            bus.publish(msg, sender="scenario")
    bus.run_until_idle()
    # some options first, then the request, then the rest: order must not matter
    for task in tasks[:3]:
        bus.publish(hand_made_options(1, task), sender="tasks")
    bus.publish(uxtask.UniqueAutomationRequest(RequestID=1, OriginalRequest=request), "validator")
    bus.run_until_idle()
    assert probe.of(uxtask.AssignmentCostMatrix) == []
    for task in tasks[3:]:
        bus.publish(hand_made_options(1, task), sender="tasks")
    bus.run_until_idle()
    (matrix,) = probe.of(uxtask.AssignmentCostMatrix)
    assert matrix.CorrespondingAutomationRequestID == 1 and matrix.OperatingRegion == 10
    assert matrix.TaskList == [1, 2, 3, 4, 5, 6]
    assert matrix.TaskLevelRelationship == request.TaskRelationships
    # merged: a task whose two options start and end at one point keeps option 10 only
    options = [
        (t.TaskID, o)
        for t in tasks
        for o in ((10,) if merge and len({id(p) for p in task_points(t)}) == 1 else (10, 11))
    ]
    assert len(options) == (9 if merge else 12)  # three tasks keep one option
    expected = set()
    for v in (1, 2):
        expected |= {(v, 0, 0, t, o) for t, o in options}
        # alternatives of one task never follow each other: no legs between them
        expected |= {(v, *a, *b) for a in options for b in options if a[0] != b[0]}
    got = [
        (
            c.VehicleID,
            c.IntialTaskID,
            c.IntialTaskOption,
            c.DestinationTaskID,
            c.DestinationTaskOption,
        )
        for c in matrix.CostMatrix
    ]
    full = 2 * (12 + 12 * 10)
    assert len(got) == len(expected) == (2 * (9 + 9 * 8 - 6) if merge else full)
    assert set(got) == expected
    assert all(c.TimeToGo >= 0 for c in matrix.CostMatrix)
    statuses = [s.Info[0].Key for s in probe.of(cmasi.ServiceStatus)]
    assert statuses == ["AssignmentMatrix - full"]
    # a late duplicate TaskPlanOptions does not rebuild the matrix
    bus.publish(hand_made_options(1, tasks[0]), sender="tasks")
    bus.run_until_idle()
    assert len(probe.of(uxtask.AssignmentCostMatrix)) == 1
    assert bus.faults == []


def _small_world(planner: Service, **params: str) -> tuple[Bus, Probe]:
    bus = Bus(Clock())
    agg = RouteAggregatorService(ScenarioContext(frame=FRAME))
    agg.configure(FastPlan="true", **params)
    bus.add(agg)
    bus.add(planner)
    probe = bus.add(Probe(uxtask.AssignmentCostMatrix, cmasi.ServiceStatus, route.RouteResponse))
    for msg in (
        air_config(1),
        air_config(2),
        vehicles.GroundVehicleConfiguration(ID=3, NominalSpeed=5.0),
        cmasi.AirVehicleState(ID=1, Location=loc(-1000, 0)),
        cmasi.AirVehicleState(ID=2, Location=loc(1000, 0)),
        cmasi.AirVehicleState(ID=3, Location=loc(0, -1000)),
        rect_zone(cmasi.KeepInZone, 1, 0, 0, 4000, 4000),
        rect_zone(cmasi.KeepOutZone, 2, 0, 0, 200, 200),
        cmasi.OperatingRegion(ID=10, KeepInAreas=[1], KeepOutAreas=[2]),
    ):
        bus.publish(msg, sender="scenario")
    bus.run_until_idle()
    return bus, probe


def _request(rid: int, entities: list[int], tasks: list[int]) -> uxtask.UniqueAutomationRequest:
    ar = cmasi.AutomationRequest(EntityList=entities, TaskList=tasks, OperatingRegion=10)
    return uxtask.UniqueAutomationRequest(RequestID=rid, OriginalRequest=ar)


def _options(rid: int, task: int, *points: tuple[float, float]) -> uxtask.TaskPlanOptions:
    opts = [
        uxtask.TaskOption(TaskID=task, OptionID=10 + i, StartLocation=loc(*p), EndLocation=loc(*p))
        for i, p in enumerate(points)
    ]
    return uxtask.TaskPlanOptions(CorrespondingAutomationRequestID=rid, TaskID=task, Options=opts)


def test_aggregator_routes_every_vehicle_and_answers_once():
    planner = RoutePlannerVisibilityService(ScenarioContext(frame=FRAME))
    planner.configure(Clearance_m="1")  # the hand-checked length below
    bus, probe = _small_world(planner)
    probe.publish(
        route.RouteRequest(
            RequestID=77, OperatingRegion=10, RouteRequests=[leg(1, (-300, 0), (300, 0))]
        )
    )
    bus.run_until_idle()
    (resp,) = probe.of(route.RouteResponse)
    assert resp.ResponseID == 77 and [r.VehicleID for r in resp.Routes] == [1, 2, 3]
    air = resp.Routes[0].RouteResponses[0].RouteCost
    assert air == pytest.approx((2 * (199**2 + 101**2) ** 0.5 + 202) / 20 * 1000, abs=50)
    # the ground vehicle goes straight (FastPlan) at its own 5 m/s
    assert resp.Routes[2].RouteResponses[0].RouteCost == pytest.approx(600 / 5 * 1000, abs=2)
    assert bus.faults == []


def test_several_matrices_in_flight_are_kept_apart():
    holder = HoldingPlanner()
    # one round of plan requests per matrix (no first round of dominance legs)
    bus, probe = _small_world(holder, PruneDominatedOptions="false")
    bus.publish(_request(1, [1, 2], [5]), "validator")
    bus.publish(_request(2, [1], [6]), "validator")
    bus.publish(_options(2, 6, (500, 500)), "tasks")
    bus.publish(_options(1, 5, (500, 500), (-500, 500)), "tasks")
    bus.run_until_idle()
    assert len(holder.held) == 3 and probe.of(uxtask.AssignmentCostMatrix) == []
    holder.release(2, cost=222)  # request 1, vehicle 2
    holder.release(0, cost=111)  # request 2, vehicle 1
    bus.run_until_idle()
    (second,) = probe.of(uxtask.AssignmentCostMatrix)
    assert second.CorrespondingAutomationRequestID == 2
    assert [(c.VehicleID, c.TimeToGo) for c in second.CostMatrix] == [(1, 111)]
    holder.release(0, cost=333)
    bus.run_until_idle()
    first = probe.of(uxtask.AssignmentCostMatrix)[1]
    assert first.CorrespondingAutomationRequestID == 1 and len(first.CostMatrix) == 2 * 2
    assert {c.TimeToGo for c in first.CostMatrix if c.VehicleID == 2} == {222}
    assert bus.faults == []


def test_unreachable_legs_are_kept_negative_and_reported():
    planner = RoutePlannerVisibilityService(ScenarioContext(frame=FRAME))
    planner.configure()
    bus, probe = _small_world(planner)
    bus.publish(_request(4, [1], [7]), "validator")
    bus.publish(_options(4, 7, (500, 500), (0, 0)), "tasks")  # option 11 inside the keep-out
    bus.run_until_idle()
    (matrix,) = probe.of(uxtask.AssignmentCostMatrix)
    bad = [c for c in matrix.CostMatrix if c.TimeToGo < 0]
    assert {(c.IntialTaskOption, c.DestinationTaskOption) for c in bad} == {(0, 11)}
    status = probe.of(cmasi.ServiceStatus)[-1]
    assert status.Info[0].Key.startswith("RoutesNotFound")
    assert "V[1](0,0)-(7,11)\n" in status.Info[0].Value
    assert bus.faults == []


def test_options_of_a_task_that_chains_them_get_legs_between_them():
    planner = RoutePlannerVisibilityService(ScenarioContext(frame=FRAME))
    planner.configure()
    bus, probe = _small_world(planner)
    bus.publish(_request(5, [1], [8]), "validator")
    opts = _options(5, 8, (500, 500), (-500, 500))
    opts.Composition = ".(p10 p11)"  # fly option 10, then option 11
    bus.publish(opts, "tasks")
    bus.run_until_idle()
    (matrix,) = probe.of(uxtask.AssignmentCostMatrix)
    pairs = {(c.IntialTaskOption, c.DestinationTaskOption) for c in matrix.CostMatrix}
    assert pairs == {(0, 10), (0, 11), (10, 11), (11, 10)}
    assert bus.faults == []


def test_shared_legs_keep_each_vehicle_kind_on_its_own_planner():
    """Two alike aircraft share their option→option legs; the FastPlan ground vehicle is its own
    group, costed straight at its own speed: every entry equals the unshared matrix's."""
    got = {}
    for share in ("true", "false"):
        planner = RoutePlannerVisibilityService(ScenarioContext(frame=FRAME))
        planner.configure()
        bus, probe = _small_world(planner, ShareVehicleLegs=share)
        bus.publish(_request(9, [1, 2, 3], [5, 6]), "validator")
        bus.publish(_options(9, 5, (500, 500), (-500, 500)), "tasks")
        bus.publish(_options(9, 6, (-600, -700)), "tasks")
        bus.run_until_idle()
        (matrix,) = probe.of(uxtask.AssignmentCostMatrix)
        got[share] = {
            (c.VehicleID, c.IntialTaskID, c.IntialTaskOption, c.DestinationTaskID,
             c.DestinationTaskOption): c.TimeToGo
            for c in matrix.CostMatrix
        }  # fmt: skip
        assert bus.faults == []
    assert got["true"] == got["false"] and len(got["true"]) == 3 * (3 + 4)
    assert all(t > 0 for t in got["true"].values())
    # the ground vehicle's leg from (500, 500) to (-600, -700), straight at 5 m/s
    ground = got["true"][(3, 5, 10, 6, 10)]
    assert ground == int(((1100**2 + 1200**2) ** 0.5) / 5 * 1000)
