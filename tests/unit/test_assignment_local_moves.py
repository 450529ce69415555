"""The local-search moves: each proposed change lowers the score and keeps a valid plan, the
descent and the iterated search never make a plan worse or invalid, and 2-opt* and or-opt find
improvements where relocate and swap are stuck."""

from __future__ import annotations

import random

from services.assignment.costs import CUMULATIVE, MINMAX, Tables
from services.assignment.instances import euclidean, mixed
from services.assignment.local import LocalSearch, Routes, trace
from services.assignment.local_ils import insert_best, ruin_recreate
from services.assignment.local_moves import or_opt_at, relocate_at, swap_at, two_opt_at
from services.assignment.local_tails import two_opt_star_at
from services.assignment.problem import Instance

NEVER = lambda: False  # noqa: E731  (a clock that never runs out)


def _instances() -> list[tuple[Instance, str]]:
    out = []
    for seed in range(4):
        out.append((euclidean(3, 14, seed, lines=True), MINMAX))
        out.append((mixed(3, 14, seed), CUMULATIVE))
        out.append((euclidean(2, 16, seed), MINMAX))
        out.append((euclidean(2, 8, seed, relationships=".(p100 p101 p102)"), MINMAX))
    return out


def _one_per_task(inst: Instance) -> list[int]:
    seen: set[int] = set()
    firsts = []
    for k in range(len(inst.options)):
        if k not in seen:
            group = inst.formula.alternatives(k)
            seen.update(group)
            firsts.append(k)
    return firsts


def _scrambled(ls: LocalSearch, seed: int) -> Routes:
    """A valid but poor plan: cheapest insertion, then each route shuffled until valid."""
    tb = ls.tb
    routes: Routes = [[] for _ in range(tb.V)]
    fin = [0.0] * tb.V
    for k in _one_per_task(tb.inst):
        assert insert_best(ls, routes, fin, k)
    rng = random.Random(seed)
    for _ in range(50):
        trial = [rng.sample(r, len(r)) for r in routes]
        if ls.valid(trial):
            return trial
    return routes


def _check_plan(tb: Tables, inst: Instance, routes: Routes) -> None:
    tasks = [inst.options[k].task for r in routes for k in r]
    assert sorted(tasks) == sorted({o.task for o in inst.options})
    for vi, r in enumerate(routes):
        assert all(inst.options[k].allows(inst.vehicles[vi]) for k in r)
    assert trace(tb, routes) is not None


def _score(tb: Tables, routes: Routes) -> tuple[float, float]:
    return tb.score([tb.route_time(vi, r) for vi, r in enumerate(routes)])


def _proposals(ls: LocalSearch, routes: list[list[int]], fin: list[float]):
    """(move name, routes after it) for every change any move proposes from ``routes``."""
    tb = ls.tb
    places = [(a, i) for a in range(tb.V) for i in range(len(routes[a]))]
    calls = [(f, p) for f in (relocate_at, swap_at, or_opt_at) for p in places]
    calls += [(two_opt_at, (vi,)) for vi in range(tb.V)]
    calls += [(two_opt_star_at, (a, b)) for a in range(tb.V) for b in range(a + 1, tb.V)]
    for move, args in calls:
        change = move(ls, routes, fin, *args)
        if change is None:
            continue
        new = list(routes)
        for vi, r in change.items():
            new[vi] = r
        yield move.__name__, new, change


def test_every_move_proposes_only_changes_that_lower_the_score() -> None:
    proposed = 0
    for n, (inst, fn) in enumerate(_instances()):
        tb = Tables(inst, fn)
        ls = LocalSearch(tb, NEVER)
        routes = _scrambled(ls, n)
        fin = [tb.route_time(vi, r) for vi, r in enumerate(routes)]
        for name, new, change in _proposals(ls, routes, fin):
            proposed += 1
            assert _score(tb, new) < _score(tb, routes), name
            tasks = [inst.options[k].task for r in new for k in r]
            assert sorted(tasks) == sorted({o.task for o in inst.options}), name
            for vi, r in change.items():
                assert all(inst.options[k].allows(inst.vehicles[vi]) for k in r)
    assert proposed > 50


def test_descent_and_iterated_search_keep_the_plan_valid_and_never_worse() -> None:
    for n, (inst, fn) in enumerate(_instances()):
        tb = Tables(inst, fn)
        ls = LocalSearch(tb, NEVER)
        ls.chains = n % 2 == 0  # or-opt in the descent half of the time
        start = _scrambled(ls, n)
        polished = ls.improve(start, sweep=n % 3 == 0)
        _check_plan(tb, inst, polished)
        assert _score(tb, polished) <= _score(tb, start)
        walked = ruin_recreate(ls, polished, rounds=15, seed=n)
        _check_plan(tb, inst, walked)
        assert _score(tb, walked) <= _score(tb, polished)


def test_two_opt_star_and_or_opt_improve_plans_relocate_and_swap_cannot() -> None:
    """On plans where no relocate or swap helps, 2-opt* and or-opt still find improvements."""
    found = {"two_opt_star_at": 0, "or_opt_at": 0}
    for seed in range(12):
        for inst in (euclidean(2, 14, seed, lines=True), euclidean(3, 15, seed)):
            tb = Tables(inst, MINMAX)
            ls = LocalSearch(tb, NEVER)
            ls.deep = False  # relocate and swap only
            routes = ls.improve(_scrambled(ls, seed), sweep=True)
            fin = [tb.route_time(vi, r) for vi, r in enumerate(routes)]
            places = [(a, i) for a in range(tb.V) for i in range(len(routes[a]))]
            assert all(relocate_at(ls, routes, fin, a, i) is None for a, i in places)
            assert all(swap_at(ls, routes, fin, a, i) is None for a, i in places)
            pairs = [(a, b) for a in range(tb.V) for b in range(a + 1, tb.V)]
            for move, calls in ((two_opt_star_at, pairs), (or_opt_at, places)):
                for args in calls:
                    change = move(ls, routes, fin, *args)
                    if change is not None:
                        new = list(routes)
                        for vi, r in change.items():
                            new[vi] = r
                        assert _score(tb, new) < _score(tb, routes)
                        found[move.__name__] += 1
    assert found["two_opt_star_at"] > 0 and found["or_opt_at"] > 0, found


def test_two_opt_flies_a_reversed_stretch_of_lines_the_other_way() -> None:
    """Reversing a stretch of line tasks switches each line to its reverse option."""
    inst = euclidean(1, 10, 3, lines=True)
    tb = Tables(inst, MINMAX)
    ls = LocalSearch(tb, NEVER)
    route = [k for k in range(len(inst.options)) if inst.options[k].option == 1]
    fin = [tb.route_time(0, route)]
    change = two_opt_at(ls, [route], fin, 0)
    assert change is not None
    new = change[0]
    moved = [k for k in new if k not in route]
    assert moved and all(inst.options[k].option == 2 for k in moved)
    assert tb.route_time(0, new) < fin[0]


def test_the_iterated_search_is_the_same_every_run() -> None:
    inst = mixed(3, 18, 5)
    tb = Tables(inst, MINMAX)
    runs = []
    for _ in range(2):
        ls = LocalSearch(tb, NEVER)
        runs.append(ruin_recreate(ls, _scrambled(ls, 1), rounds=20, seed=7))
    assert runs[0] == runs[1]


def test_under_a_smoothed_score_moves_lower_it_and_may_lengthen_the_longest_route() -> None:
    """With LocalSearch.smooth every proposed change lowers weight x longest + total; some of
    them lengthen the longest route (which the lexicographic score never allows)."""
    proposed = longer = 0
    for n, (inst, fn) in enumerate(_instances()):
        if fn != MINMAX:
            continue
        tb = Tables(inst, fn)
        ls = LocalSearch(tb, NEVER)
        routes = ls.improve(_scrambled(ls, n))  # a lexicographic local optimum
        ls.smooth(1.0)
        fin = [tb.route_time(vi, r) for vi, r in enumerate(routes)]
        for name, new, _ in _proposals(ls, routes, fin):
            proposed += 1
            new_fin = [tb.route_time(vi, r) for vi, r in enumerate(new)]
            assert ls.score(new_fin) < ls.score(fin), name
            assert max(new_fin) + sum(new_fin) < max(fin) + sum(fin)
            longer += max(new_fin) > max(fin)
        ls.smooth(None)
        assert ls.score(fin) == tb.score(fin)
    assert proposed > 0 and longer > 0, (proposed, longer)


def test_the_smoothed_iterated_search_keeps_the_plan_valid_and_never_worse() -> None:
    for n, (inst, fn) in enumerate(_instances()):
        tb = Tables(inst, fn)
        ls = LocalSearch(tb, NEVER)
        start = ls.improve(_scrambled(ls, n))
        walked = ruin_recreate(ls, start, rounds=15, seed=n, smooth=1.0)
        _check_plan(tb, inst, walked)
        assert _score(tb, walked) <= _score(tb, start)
        assert ls.blend is None and ls.prune == (fn == MINMAX)
