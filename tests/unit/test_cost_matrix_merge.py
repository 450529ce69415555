"""The lean cost matrix (equivalent options merged, legs shared by vehicles that plan alike)
against the full one, and the assignment's pruning of options nothing reaches."""

from __future__ import annotations

import random

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from services.assignment.algebra import ALT, Atom, Op, drop_alternatives, parse, to_text
from services.assignment.costs import MINMAX
from services.assignment.problem import Option, build, from_messages
from services.assignment.search import solve
from services.bus import Bus
from services.clock import Clock
from services.context import ScenarioContext
from services.messages import cmasi, route, uxtask
from services.routing.aggregator import RouteAggregatorService
from services.routing.visibility_planner import RoutePlannerVisibilityService
from services.service import Service
from tests.unit.test_routing_visibility import FRAME, Probe, air_config, loc, rect_zone

HEADINGS = 16


def point_task(rid: int, task: int, p: tuple[float, float]) -> uxtask.TaskPlanOptions:
    """A PointSearchTask's answer: one option per approach heading, all at the search point."""
    opts = [
        uxtask.TaskOption(
            TaskID=task,
            OptionID=k + 1,
            Cost=30_000,
            StartLocation=loc(*p),
            StartHeading=360.0 * k / HEADINGS,
            EndLocation=loc(*p),
            EndHeading=360.0 * k / HEADINGS,
        )
        for k in range(HEADINGS)
    ]
    return uxtask.TaskPlanOptions(CorrespondingAutomationRequestID=rid, TaskID=task, Options=opts)


def line_task(rid: int, task: int, a: tuple[float, float], b: tuple[float, float]):
    """A LineSearchTask's answer: forward and reverse (different ends: nothing to merge)."""
    opts = [
        uxtask.TaskOption(
            TaskID=task, OptionID=i + 1, Cost=50_000, StartLocation=loc(*s), EndLocation=loc(*e)
        )
        for i, (s, e) in enumerate(((a, b), (b, a)))
    ]
    return uxtask.TaskPlanOptions(CorrespondingAutomationRequestID=rid, TaskID=task, Options=opts)


class CountingPlanner(Service):
    """An aircraft planner that costs every leg by its ends (like ours) at unit speed and
    counts the legs it was asked."""

    TYPE_NAME = "CountingPlanner"

    def start(self) -> None:
        self.legs = 0
        self.on(route.RoutePlanRequest, self._on_request)
        self.join("AircraftPathPlanner")

    def _on_request(self, req: route.RoutePlanRequest) -> None:
        self.legs += len(req.RouteRequests)
        plans = [
            route.RoutePlan(
                RouteID=c.RouteID,
                RouteCost=round(
                    abs(c.StartLocation.Latitude - c.EndLocation.Latitude) * 1e9
                    + abs(c.StartLocation.Longitude - c.EndLocation.Longitude) * 1e9
                ),
            )
            for c in req.RouteRequests
        ]
        self.reply(
            route.RoutePlanResponse(
                ResponseID=req.RequestID, VehicleID=req.VehicleID, RouteResponses=plans
            )
        )


def _matrix(world, planner: Service, merge: bool, share: bool = True, prune: bool = False):
    """The AssignmentCostMatrix of one request through aggregator + planner on a fresh bus
    (dominated options kept unless ``prune``: these tests count the legs of the matrix)."""
    configs, states, zones, region, request, plans = world
    bus = Bus(Clock())
    agg = RouteAggregatorService(ScenarioContext(frame=FRAME))
    agg.configure(
        MergeEquivalentOptions=str(merge).lower(),
        ShareVehicleLegs=str(share).lower(),
        PruneDominatedOptions=str(prune).lower(),
    )
    bus.add(agg)
    bus.add(planner)
    probe = bus.add(Probe(uxtask.AssignmentCostMatrix))
    for msg in (*configs, *states, *zones, region):
        bus.publish(msg, sender="scenario")
    bus.run_until_idle()
    bus.publish(request, "validator")
    for p in plans:
        bus.publish(p, "tasks")
    bus.run_until_idle()
    (matrix,) = probe.of(uxtask.AssignmentCostMatrix)
    assert bus.faults == []
    return matrix


def _world(seed: int, vehicles: int, points: int, lines: int, speeds=(20.0, 25.0)):
    rng = random.Random(seed)

    def free() -> tuple[float, float]:
        while True:
            p = (rng.uniform(-3500, 3500), rng.uniform(-3500, 3500))
            if not (abs(p[0]) < 700 and abs(p[1]) < 500):  # clear of the keep-out
                return p

    configs = [air_config(v, speed=speeds[v % len(speeds)]) for v in range(1, vehicles + 1)]
    states = [cmasi.AirVehicleState(ID=v, Location=loc(*free())) for v in range(1, vehicles + 1)]
    zones = [
        rect_zone(cmasi.KeepInZone, 1, 0, 0, 8000, 8000),
        rect_zone(cmasi.KeepOutZone, 2, 0, 0, 1200, 800, rng.uniform(0, 90)),
    ]
    region = cmasi.OperatingRegion(ID=10, KeepInAreas=[1], KeepOutAreas=[2])
    plans = [point_task(1, 100 + t, free()) for t in range(points)]
    plans += [line_task(1, 200 + t, free(), free()) for t in range(lines)]
    tasks = [p.TaskID for p in plans]
    ar = cmasi.AutomationRequest(
        EntityList=list(range(1, vehicles + 1)), TaskList=tasks, OperatingRegion=10
    )
    request = uxtask.UniqueAutomationRequest(RequestID=1, OriginalRequest=ar)
    return configs, states, zones, region, request, plans


def _entries(matrix: uxtask.AssignmentCostMatrix) -> dict[tuple, int]:
    return {
        (c.VehicleID, c.IntialTaskID, c.IntialTaskOption, c.DestinationTaskID,
         c.DestinationTaskOption): c.TimeToGo
        for c in matrix.CostMatrix
    }  # fmt: skip


@settings(max_examples=6, derandomize=True, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.integers(0, 10_000), st.integers(2, 3), st.integers(2, 3))
def test_merged_matrix_equals_the_full_one_and_plans_the_same_cost(seed, vehicles, points):
    world = _world(seed, vehicles, points, lines=1)

    def planner() -> RoutePlannerVisibilityService:
        p = RoutePlannerVisibilityService(ScenarioContext(frame=FRAME))
        p.configure()
        return p

    full = _entries(_matrix(world, planner(), merge=False, share=False))
    lean = _entries(_matrix(world, planner(), merge=True))
    assert len(lean) < len(full)
    rep = {(p.TaskID, o.OptionID): (p.TaskID, 1 if p.TaskID < 200 else o.OptionID)
           for p in world[5] for o in p.Options}  # fmt: skip
    for key, t in lean.items():
        assert full[key] == t
    for (v, ta, oa, tb, ob), t in full.items():
        a = (0, 0) if ta == 0 else rep[(ta, oa)]
        assert lean[(v, *a, *rep[(tb, ob)])] == t
    request, plans = world[4], {p.TaskID: p for p in world[5]}
    costs = []
    for matrix in (_entries_back(full), _entries_back(lean)):
        inst = from_messages(request, plans, matrix)
        res = solve(inst, MINMAX, time_budget_s=None)
        assert res.optimal
        costs.append(res.cost)
    assert costs[0] == costs[1]


def _entries_back(entries: dict[tuple, int]) -> uxtask.AssignmentCostMatrix:
    return uxtask.AssignmentCostMatrix(
        CorrespondingAutomationRequestID=1,
        CostMatrix=[
            uxtask.TaskOptionCost(
                VehicleID=v,
                IntialTaskID=ta,
                IntialTaskOption=oa,
                DestinationTaskID=tb,
                DestinationTaskOption=ob,
                TimeToGo=t,
            )
            for (v, ta, oa, tb, ob), t in entries.items()
        ],
    )


def test_eight_vehicles_sixteen_point_tasks_ask_a_few_hundred_legs_not_half_a_million():
    world = _world(7, vehicles=8, points=16, lines=0, speeds=(20.0,))
    lean_planner, full_planner = CountingPlanner(), CountingPlanner()
    lean = _matrix(world, lean_planner, merge=True)
    full = _matrix(world, full_planner, merge=False, share=False)
    # full: per vehicle 256 start legs and 256 × 240 option pairs of different tasks
    assert full_planner.legs == 8 * (16 * 16 + 256 * 240) == 493_568
    # lean: one option per task; one group of alike vehicles asks the legs between the 16
    # places once (16 × 16, the 16 from a place to itself are of length 0)
    assert lean_planner.legs == 8 * 16 + 16 * 16
    assert len(lean.CostMatrix) == 8 * (16 + 16 * 15) < len(full.CostMatrix) // 200


def test_vehicles_of_two_speeds_ask_the_pairs_once_per_speed():
    world = _world(3, vehicles=4, points=3, lines=1)
    counting = CountingPlanner()
    matrix = _matrix(world, counting, merge=True)
    options = 3 + 2  # one per point task, two for the line
    places = 3 + 2  # the three points and the line's two ends
    assert counting.legs == 4 * options + 2 * places * places
    pairs = options * options - options - 2  # not an option to itself nor line to line
    assert len(matrix.CostMatrix) == 4 * (options + pairs)


def test_drop_alternatives_keeps_an_alternative_that_would_go_whole():
    root = parse("|(+(p1 p2 p3) +(p4 p5) .(p6 +(p7 p8)) p9)")
    gone = {2, 3, 4, 5, 7, 9}
    out = drop_alternatives(root, lambda a: a.key in gone)
    assert to_text(out) == "|(+(p1) +(p4 p5) .(p6 +(p8)) p9)"
    assert drop_alternatives(Atom(1), lambda a: True) == Atom(1)
    assert drop_alternatives(Op(ALT, ()), lambda a: True) == Op(ALT, ())


def test_build_leaves_out_options_nothing_reaches_and_only_those():
    opts = [Option(1, 1, 10), Option(1, 2, 10), Option(2, 1, 10), Option(3, 1, 5, (9,))]
    root = parse("|(+(p1 p2) +(p3) +(p4))")
    from services.assignment.algebra import substitute

    keyed = substitute(root, lambda a: Atom({1: (1, 1), 2: (1, 2), 3: (2, 1), 4: (3, 1)}[a.key]))
    travel = {(7, None, (1, 1)): 100, (7, (1, 1), (2, 1)): -1, (7, None, (2, 1)): -1}
    travel[(8, None, (1, 2))] = 50  # vehicle 8 is not in the fleet: its legs do not count
    inst = build([7], opts, keyed, travel)
    # option (1, 2) goes; (2, 1) and (3, 1) have no leg either but are alone in their choice
    assert [(o.task, o.option) for o in inst.options] == [(1, 1), (2, 1), (3, 1)]
    assert solve(inst, MINMAX, time_budget_s=None).cost is None
