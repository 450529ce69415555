"""Property: on random small instances branch and bound finds exactly the brute-force optimum."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from services.assignment import exhaustive
from services.assignment.algebra import TaskComposition, mission_formula, to_text
from services.assignment.costs import CUMULATIVE, INF, MINMAX
from services.assignment.problem import Instance, Option, build
from services.assignment.search import solve

SETTINGS = settings(
    max_examples=300,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)


@st.composite
def relationships(draw: st.DrawFn, tasks: list[int]) -> str:
    """A random task-level formula using every task once (or '' for the default)."""
    if draw(st.booleans()):
        return ""
    order = draw(st.permutations(tasks))

    def tree(items: list[int]) -> str:
        if len(items) == 1 and draw(st.booleans()):
            return f"p{items[0]}"
        op = draw(st.sampled_from(".+|"))
        cut = (
            sorted(draw(st.sets(st.integers(1, len(items) - 1), min_size=1, max_size=2)))
            if len(items) > 1
            else []
        )
        parts, prev = [], 0
        for c in [*cut, len(items)]:
            parts.append(items[prev:c])
            prev = c
        kids = [tree(p) if len(p) > 1 else f"p{p[0]}" for p in parts]
        return f"{op}(" + " ".join(kids) + ")"

    return tree(list(order))


@st.composite
def instances(draw: st.DrawFn) -> Instance:
    n_vehicles = draw(st.integers(1, 3))
    n_tasks = draw(st.integers(1, 5 if n_vehicles == 1 else 4))
    vehicles = [100 + i for i in range(n_vehicles)]
    tasks = [i + 1 for i in range(n_tasks)]
    options: list[Option] = []
    plans: dict[int, TaskComposition] = {}
    for t in tasks:
        n_opt = draw(st.integers(1, 2))
        ids = tuple(range(1, n_opt + 1))
        for o in ids:
            eligible = tuple(v for v in vehicles if draw(st.integers(0, 4)) > 0)
            if draw(st.integers(0, 3)) == 0:
                eligible = ()
            options.append(Option(t, o, draw(st.integers(0, 50)) * 100, eligible))
        plans[t] = TaskComposition("+(" + " ".join(f"p{o}" for o in ids) + ")", ids)
    rel = draw(relationships(tasks))
    root = mission_formula(rel, tasks, plans)
    keys = [(o.task, o.option) for o in options]
    travel = {}
    for v in vehicles:
        for b in keys:
            for a in [None, *keys]:
                if a == b:
                    continue
                if draw(st.integers(0, 9)) == 0:
                    continue  # no route for this leg
                travel[(v, a, b)] = draw(st.integers(1, 100)) * 100
    return build(vehicles, options, root, travel)


@SETTINGS
@given(instances(), st.sampled_from([MINMAX, CUMULATIVE]), st.booleans())
def test_branch_and_bound_equals_exhaustive(inst: Instance, function: str, improve: bool) -> None:
    ref = exhaustive.by_traces(inst, function)
    got = solve(inst, function, node_limit=0, time_budget_s=None, improve=improve)
    assert got.optimal, to_text(inst.root)
    if ref == INF:
        assert got.cost is None
    else:
        assert got.cost == ref, to_text(inst.root)
        finish = [max((a.completed for a in r), default=0) for r in got.routes.values()]
        assert (max(finish) if function == MINMAX else sum(finish)) == got.cost


@settings(max_examples=40, derandomize=True, deadline=None)
@given(instances(), st.sampled_from([MINMAX, CUMULATIVE]))
def test_partition_reference_agrees_with_trace_reference(inst: Instance, function: str) -> None:
    assert exhaustive.by_partitions(inst, function) == exhaustive.by_traces(inst, function)


@settings(max_examples=60, derandomize=True, deadline=None)
@given(instances())
def test_tables_hold_exactly_the_legs_of_the_instance(inst: Instance) -> None:
    """Tables are built from the travel entries; every lookup equals the instance's own rule: a
    leg to an option the vehicle may do, from anywhere but the option itself."""
    from services.assignment.costs import Tables
    from services.assignment.problem import START

    tb = Tables(inst)
    n = len(inst.options)
    for vi, v in enumerate(inst.vehicles):
        for frm in range(-1, n):
            for k, o in enumerate(inst.options):
                want = inst.travel.get((v, frm, k)) if o.allows(v) and frm != k else None
                assert tb.tt[vi][n if frm == START else frm][k] == want
        for k in range(n):
            ins = [tb.tt[vi][f][k] for f in range(n + 1) if tb.tt[vi][f][k] is not None]
            assert tb.inmin[vi][k] == (min(ins) + tb.cost[k] if ins else INF)
