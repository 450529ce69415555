"""Dropping dominated options (``PruneDominatedOptions``) keeps the assignment's optimum: on
random regions with the visibility planner, the exact optimum with pruning equals the one
without, while the pruned matrix has fewer entries."""

from __future__ import annotations

import random

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from services.assignment.costs import CUMULATIVE, MINMAX
from services.assignment.problem import from_messages
from services.assignment.search import solve
from services.context import ScenarioContext
from services.messages import uxtask
from services.routing.visibility_planner import RoutePlannerVisibilityService
from tests.unit.test_cost_matrix_merge import _matrix, _world
from tests.unit.test_routing_visibility import FRAME, loc


def _free(rng: random.Random) -> tuple[float, float]:
    while True:
        p = (rng.uniform(-3500, 3500), rng.uniform(-3500, 3500))
        if not (abs(p[0]) < 700 and abs(p[1]) < 500):
            return p


def area_task(rng: random.Random, task: int, vehicles: int, k: int) -> uxtask.TaskPlanOptions:
    """An area-like answer: k sweeps per vehicle group, each from its own start to its own
    end, of different lengths; some options only for one vehicle."""
    base = rng.uniform(0, 3000)
    opts = []
    for i in range(k):
        s, e = _free(rng), _free(rng)
        eligible = [] if rng.random() < 0.5 else [rng.randint(1, vehicles)]
        opts.append(
            uxtask.TaskOption(
                TaskID=task,
                OptionID=i + 1,
                Cost=int(base * 20 + rng.uniform(0, 400_000)),
                StartLocation=loc(*s),
                EndLocation=loc(*e),
                EligibleEntities=eligible,
            )
        )
    return uxtask.TaskPlanOptions(CorrespondingAutomationRequestID=1, TaskID=task, Options=opts)


def _scenario(seed: int, vehicles: int, areas: int, k: int):
    configs, states, zones, region, request, plans = _world(seed, vehicles, points=1, lines=1)
    rng = random.Random(seed + 1)
    plans = plans + [area_task(rng, 300 + a, vehicles, k) for a in range(areas)]
    request.OriginalRequest.TaskList = [p.TaskID for p in plans]
    return configs, states, zones, region, request, plans


def _planner() -> RoutePlannerVisibilityService:
    p = RoutePlannerVisibilityService(ScenarioContext(frame=FRAME))
    p.configure()
    return p


@settings(max_examples=15, derandomize=True, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.integers(0, 10_000), st.integers(1, 2), st.integers(1, 2), st.integers(2, 5))
def test_pruning_dominated_options_keeps_the_optimum(seed, vehicles, areas, k):
    world = _scenario(seed, vehicles, areas, k)
    request, plans = world[4], {p.TaskID: p for p in world[5]}
    full = _matrix(world, _planner(), merge=True, prune=False)
    lean = _matrix(world, _planner(), merge=True, prune=True)
    assert len(lean.CostMatrix) <= len(full.CostMatrix)
    entries = {
        (c.VehicleID, c.IntialTaskID, c.IntialTaskOption, c.DestinationTaskID,
         c.DestinationTaskOption): c.TimeToGo
        for c in full.CostMatrix
    }  # fmt: skip
    for c in lean.CostMatrix:  # the legs kept are the same legs
        key = (c.VehicleID, c.IntialTaskID, c.IntialTaskOption)
        assert entries[(*key, c.DestinationTaskID, c.DestinationTaskOption)] == c.TimeToGo
    for function in (MINMAX, CUMULATIVE):
        costs = []
        for matrix in (full, lean):
            res = solve(from_messages(request, plans, matrix), function, time_budget_s=None)
            assert res.optimal
            costs.append(res.cost)
        assert costs[0] == costs[1]


def test_a_sweep_much_longer_than_another_of_the_same_task_gets_no_entries():
    """Two vehicles, one area with a 40 s and a 400 s sweep starting and ending near each
    other: the long one is dominated for both vehicles, so nobody has a leg into it."""
    world = list(_world(5, vehicles=2, points=1, lines=0))
    a, b = (-2000.0, 2000.0), (2000.0, 2000.0)
    sweeps = ((40_000, a, b), (400_000, (a[0], a[1] + 50), b))
    opts = [
        uxtask.TaskOption(TaskID=300, OptionID=i, Cost=cost, StartLocation=loc(*s),
                          EndLocation=loc(*e))
        for i, (cost, s, e) in enumerate(sweeps, start=1)
    ]  # fmt: skip
    area = uxtask.TaskPlanOptions(CorrespondingAutomationRequestID=1, TaskID=300, Options=opts)
    world[5] = [*world[5], area]
    world[4].OriginalRequest.TaskList = [p.TaskID for p in world[5]]
    lean = _matrix(world, _planner(), merge=True, prune=True)
    full = _matrix(world, _planner(), merge=True, prune=False)
    into = {(c.DestinationTaskID, c.DestinationTaskOption) for c in lean.CostMatrix}
    assert (300, 1) in into and (300, 2) not in into
    assert (300, 2) in {(c.DestinationTaskID, c.DestinationTaskOption) for c in full.CostMatrix}
