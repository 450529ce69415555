"""Branch and bound on hand-made instances: cost functions, limits, algebra, eligibility."""

from __future__ import annotations

import itertools

from services.assignment import exhaustive
from services.assignment.algebra import TaskComposition, mission_formula
from services.assignment.costs import CUMULATIVE, MINMAX
from services.assignment.cuts import CutClock
from services.assignment.instances import euclidean
from services.assignment.problem import Instance, Option, build
from services.assignment.search import ILS_SHARE, TREE_SHARE, solve


def _instance(
    vehicles: list[int],
    options: list[Option],
    travel: dict,
    relationships: str = "",
) -> Instance:
    tasks = list(dict.fromkeys(o.task for o in options))
    plans = {}
    for t in tasks:
        ids = tuple(o.option for o in options if o.task == t)
        plans[t] = TaskComposition("+(" + " ".join(f"p{i}" for i in ids) + ")", ids)
    return build(vehicles, options, mission_formula(relationships, tasks, plans), travel)


def _full_travel(vehicles: list[int], options: list[Option], leg) -> dict:
    keys = [(o.task, o.option) for o in options]
    travel = {}
    for v in vehicles:
        for b in keys:
            travel[(v, None, b)] = leg(v, None, b)
            for a in keys:
                if a[0] != b[0]:
                    travel[(v, a, b)] = leg(v, a, b)
    return travel


def test_worked_example_of_the_spec() -> None:
    opts = [Option(1, 1, 10_000), Option(2, 1, 5_000)]
    travel = {
        (7, None, (1, 1)): 20_000,
        (7, None, (2, 1)): 30_000,
        (7, (1, 1), (2, 1)): 8_000,
        (7, (2, 1), (1, 1)): 9_000,
    }
    res = solve(_instance([7], opts, travel))
    assert res.cost == 43_000 and res.optimal and res.greedy_cost == 43_000
    assert [(a.task, a.completed) for a in res.routes[7]] == [(1, 30_000), (2, 43_000)]
    assert res.nodes >= 4  # root, two children, one grandchild at least


def test_minmax_and_cumulative_choose_different_assignments() -> None:
    # vehicle 1 is near both tasks; vehicle 2 a little further: one vehicle doing both is the
    # least total flying, splitting them finishes earliest.
    opts = [Option(1, 1, 0), Option(2, 1, 0)]

    def leg(v, a, b):
        if a is not None:
            return 10_000
        return 10_000 if v == 1 else 15_000

    inst = _instance([1, 2], opts, _full_travel([1, 2], opts, leg))
    cum = solve(inst, CUMULATIVE)
    mm = solve(inst, MINMAX)
    assert cum.optimal and mm.optimal
    assert cum.cost == 20_000 and set(cum.routes) == {1}
    assert mm.cost == 15_000 and set(mm.routes) == {1, 2}


def _greedy_not_optimal() -> Instance:
    for seed in itertools.count():
        inst = euclidean(2, 6, seed)
        full = solve(inst, improve=False, time_budget_s=None)
        if full.greedy_cost > full.cost:
            return inst
    raise AssertionError("unreachable")


def test_node_limit_is_honoured() -> None:
    inst = _greedy_not_optimal()
    full = solve(inst, improve=False, time_budget_s=None)
    assert full.optimal and full.nodes > 200
    cut = solve(inst, node_limit=200, improve=False, time_budget_s=None)
    assert cut.stopped == "nodes" and not cut.optimal
    assert cut.nodes == 200
    assert cut.cost >= full.cost
    # as in the original, the limit never stops the search before one complete assignment
    first = solve(inst, node_limit=1, improve=False, time_budget_s=None)
    assert first.cost == first.greedy_cost == full.greedy_cost and first.complete == 1
    assert not first.optimal
    # the same limit gives the same answer every time
    again = solve(inst, node_limit=200, improve=False, time_budget_s=None)
    assert (again.cost, again.nodes, again.sequence) == (cut.cost, cut.nodes, cut.sequence)


def test_time_budget_uses_the_injected_clock() -> None:
    inst = _greedy_not_optimal()
    ticks = itertools.count()
    res = solve(inst, improve=False, time_budget_s=25, time_source=lambda: next(ticks))
    assert res.stopped == "time" and not res.optimal
    assert res.seconds >= 25
    frozen = solve(inst, improve=False, time_budget_s=0.001, time_source=lambda: 0.0)
    assert frozen.optimal and frozen.stopped == ""


def test_choice_picks_exactly_one_branch() -> None:
    opts = [Option(1, 1, 1_000), Option(2, 1, 1_000), Option(3, 1, 1_000)]
    travel = _full_travel([1], opts, lambda v, a, b: 5_000 if b[0] == 2 else 1_000)
    res = solve(_instance([1], opts, travel, "|(+(p1 p2) p3)"))
    tasks = sorted(a.task for a in res.sequence)
    assert tasks == [1, 3]
    res = solve(_instance([1], opts, travel, "+(p1 .(p2 p3))"))
    assert [a.task for a in res.sequence] == [1]


def test_sequence_order_is_held_per_vehicle() -> None:
    # the cheap order is 3, 2, 1; the algebra demands 1, 2, 3
    opts = [Option(t, 1, 0) for t in (1, 2, 3)]

    def leg(v, a, b):
        return 1_000 if (a is None and b[0] == 3) or (a and a[0] == b[0] + 1) else 20_000

    travel = _full_travel([1], opts, leg)
    free = solve(_instance([1], opts, travel))
    assert [a.task for a in free.routes[1]] == [3, 2, 1]
    held_inst = _instance([1], opts, travel, ".(p1 p2 p3)")
    held = solve(held_inst)
    assert [a.task for a in held.routes[1]] == [1, 2, 3]
    assert held.cost == exhaustive.by_traces(held_inst) == 60_000


def test_sequence_across_vehicles_is_ordered_in_the_summary_sequence() -> None:
    inst = euclidean(2, 6, 3, relationships="|(.(p100 +(p102 p104)) .(p101 p103 p105))")
    res = solve(inst)
    order = [a.task for a in res.sequence]
    assert order.index(101) < order.index(103) < order.index(105)
    assert len({102, 104} & set(order)) == 1
    assert order.index(100) < order.index(next(t for t in order if t in (102, 104)))
    assert res.cost == exhaustive.by_traces(inst)


def test_options_go_only_to_their_eligible_entities() -> None:
    opts = [Option(1, 1, 0, (2,)), Option(2, 1, 0)]

    def leg(v, a, b):
        return 1_000 if v == 1 else 50_000

    res = solve(_instance([1, 2], opts, _full_travel([1, 2], opts, leg)), CUMULATIVE)
    assert [a.task for a in res.routes[2]] == [1]
    assert [a.task for a in res.routes[1]] == [2]


def test_infeasible_is_proven_and_explained() -> None:
    opts = [Option(1, 1, 0, (9,)), Option(2, 1, 0)]
    travel = _full_travel([1], opts, lambda v, a, b: 1_000)
    res = solve(_instance([1], opts, travel))
    assert res.cost is None and res.optimal
    assert "task 1 option 1" in res.reason


def test_local_search_keeps_the_optimum_and_the_algebra() -> None:
    inst = euclidean(2, 5, 11, lines=True)
    plain = solve(inst, improve=False, time_budget_s=None)
    polished = solve(inst, improve=True, time_budget_s=None)
    assert plain.optimal and polished.optimal and plain.cost == polished.cost
    assert polished.nodes <= plain.nodes
    assert sorted(a.task for a in polished.sequence) == list(range(100, 105))


def _ticking(seconds_per_reading: float):
    readings = itertools.count()
    return lambda: next(readings) * seconds_per_reading


def test_recorded_cuts_replay_the_same_search_however_fast_the_clock() -> None:
    """A search cut by its budget records where; CutClock(cuts) stops it at the same points, while
    a faster clock (a faster machine) without them searches further and ends elsewhere."""
    differed = 0
    for seed in (0, 1, 3):
        inst = euclidean(2, 30, seed, lines=True, size_m=20_000)
        slow = solve(inst, MINMAX, time_budget_s=1.0, time_source=_ticking(2e-3))
        assert slow.stopped == "time" and [limit for _, limit in slow.cuts] == [
            TREE_SHARE * 1.0,
            ILS_SHARE * 1.0,
            1.0,
        ]
        again = solve(inst, MINMAX, time_budget_s=1.0, time_source=CutClock(slow.cuts))
        assert (again.cost, again.nodes, again.sequence) == (slow.cost, slow.nodes, slow.sequence)
        assert again.cuts == slow.cuts
        fast = solve(inst, MINMAX, time_budget_s=1.0, time_source=_ticking(5e-5))
        differed += fast.sequence != slow.sequence
    assert differed >= 2


def test_a_search_the_budget_did_not_cut_records_no_cuts() -> None:
    inst = euclidean(2, 5, 11)
    res = solve(inst, MINMAX, time_budget_s=10.0)
    assert res.optimal and res.cuts == []
