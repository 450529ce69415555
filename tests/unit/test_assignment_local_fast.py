"""The descent's shortcuts give what the plain code gives: insertion places read from the
positions the descent keeps, and relocate's inlined comparison of (longest, total) scores."""

from __future__ import annotations

import random

from services.assignment.costs import MINMAX, Tables
from services.assignment.instances import euclidean
from services.assignment.local import LocalSearch
from services.assignment.local_moves import insertion_finish, relocate_at
from tests.unit.test_assignment_local_moves import NEVER, _scrambled


def _long_routes(seed: int, size_m: float = 10_000.0) -> tuple[LocalSearch, list[list[int]]]:
    """Two vehicles, 40 lines: routes far longer than the 12 neighbours places() looks next to
    (in a small square, many legs take the same whole milliseconds: ties)."""
    inst = euclidean(2, 40, seed, lines=True, size_m=size_m, line_m=size_m / 10)
    ls = LocalSearch(Tables(inst, MINMAX), NEVER)
    return ls, _scrambled(ls, seed)


def test_places_from_the_kept_positions_equal_a_scan_of_the_route() -> None:
    for seed in range(4):
        ls, routes = _long_routes(seed)
        assert min(len(r) for r in routes) > ls.k_near
        # positions as a descent keeps them: right for every placed option, stale for one
        # that is not placed any more
        gone = routes[0].pop(3)
        where = {k: (vi, i) for vi, r in enumerate(routes) for i, k in enumerate(r)}
        where[gone] = (1, 2)
        ls.where = where
        rng = random.Random(seed)
        for _ in range(300):
            a = rng.randrange(2)
            i = rng.randrange(len(routes[a]))
            reduced = routes[a][:i] + routes[a][i + 1 :]
            for vi in range(2):
                base = reduced if vi == a else routes[vi]
                for s in range(ls.tb.n):
                    assert ls.places_without(routes, vi, s, base, a, i) == ls.places(vi, s, base)
        ls.where = None


def _first_best_insertion(ls: LocalSearch, routes, fin, a: int, i: int):
    """relocate's choice written plainly: every place, scored by key(), the first least."""
    tb = ls.tb
    k = routes[a][i]
    p = routes[a][i - 1] if i else tb.start
    q = routes[a][i + 1] if i + 1 < len(routes[a]) else None
    rows = tb.tt[a]
    removed = fin[a] - rows[p][k] - tb.cost[k]
    if q is not None:
        removed += rows[p][q] - rows[k][q]
    reduced = routes[a][:i] + routes[a][i + 1 :]
    best_sc, best = ls.score(fin), None
    for b in range(tb.V):
        base = reduced if b == a else routes[b]
        fb = removed if b == a else fin[b]
        fa = 0 if b == a else removed
        for s in ls.variants[k][b]:
            for j in ls.places(b, s, base):
                if b == a and j == i and s == k:
                    continue
                nb = insertion_finish(tb.tt[b], tb.start, base, j, s, tb.cost[s], fb)
                if nb is None:
                    continue
                sc = ls.key(ls.rest(fin, a, b), fa, nb)
                if sc < best_sc:
                    best_sc, best = sc, {a: reduced, b: base[:j] + [s] + base[j:]}
    return best


def test_relocate_proposes_the_first_insertion_key_ranks_least() -> None:
    for seed, size_m in [(seed, size) for seed in range(4) for size in (10_000.0, 2.0)]:
        ls, routes = _long_routes(seed, size_m)
        tb = ls.tb
        fin = [tb.route_time(vi, r) for vi, r in enumerate(routes)]
        for a in range(2):
            for i in range(len(routes[a])):
                want = _first_best_insertion(ls, routes, fin, a, i)
                assert relocate_at(ls, routes, fin, a, i) == want
