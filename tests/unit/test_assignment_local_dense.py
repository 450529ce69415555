"""The dense 2-opt* takes the exchange of route tails that key() ranks least over every pair of
cut points (the first of equals in (i, j) order), for each kind of score."""

from __future__ import annotations

import random

from services.assignment.costs import CUMULATIVE, INF, MINMAX, Tables
from services.assignment.instances import euclidean
from services.assignment.local import LocalSearch
from services.assignment.local_ils import insert_best
from services.assignment.local_moves import prefix
from services.assignment.local_tails import two_opt_star_at, two_opt_star_dense, usable
from tests.unit.test_assignment_local_moves import NEVER, _one_per_task, _scrambled


def _every_pair(ls: LocalSearch, routes, fin, a: int, b: int):
    """2-opt* written plainly: every (i, j), each new route timed from scratch."""
    ra, rb = routes[a], routes[b]
    b_on_a = [ls.same[k][a] for k in rb]
    a_on_b = [ls.same[k][b] for k in ra]
    best_sc, best = ls.score(fin), None
    for i in range(len(ra) + 1):
        for j in range(len(rb) + 1):
            if (i, j) in ((0, 0), (len(ra), len(rb))):
                continue
            new_a, new_b = ra[:i] + b_on_a[j:], rb[:j] + a_on_b[i:]
            if min(new_a + new_b, default=0) < 0:
                continue
            na, nb = prefix(ls, a, new_a)[-1], prefix(ls, b, new_b)[-1]
            if na == INF or nb == INF:
                continue
            sc = ls.key(ls.rest(fin, a, b), na, nb)
            if sc < best_sc:
                best_sc, best = sc, {a: new_a, b: new_b}
    return best


def _knock_out(tb: Tables, seed: int) -> None:
    """Vehicle 0 loses every leg into a fifth of the options (it may not do them) and a tenth
    of its other legs (a tail flown on it may have no route)."""
    rng = random.Random(seed)
    rows = [r for r in tb.tt[0] if any(t is not None for t in r)]
    for k in rng.sample(range(tb.n), tb.n // 5):
        for row in rows:
            row[k] = None
        tb.inmin[0][k] = INF
    for row in rows:
        for k in range(tb.n):
            if rng.random() < 0.1:
                row[k] = None


def _flyable(ls: LocalSearch, seed: int):
    """Scrambled routes if every vehicle can fly its own, else cheapest insertion's."""
    routes = _scrambled(ls, seed)
    if all(ls.tb.route_time(vi, r) < INF for vi, r in enumerate(routes)):
        return routes
    routes, fin = [[] for _ in range(ls.tb.V)], [0.0] * ls.tb.V
    for k in _one_per_task(ls.tb.inst):
        assert insert_best(ls, routes, fin, k)
    return routes


def searches(fleets, tasks: int):
    """(seed, LocalSearch, flyable routes) for each seed, (vehicles, function, blend) of
    ``fleets``, and region: the cases the dense moves are checked against their oracles in. A
    3 m square has many equal times, so ties; holes: legs and options missing."""
    for seed in range(3):
        for vehicles, function, blend in fleets:
            for size, holes in ((20_000.0, False), (3.0, False), (20_000.0, True)):
                inst = euclidean(vehicles, tasks, seed, lines=True, size_m=size, line_m=size / 10)
                tb = Tables(inst, function)
                if holes:
                    _knock_out(tb, seed)
                ls = LocalSearch(tb, NEVER)
                ls.smooth(blend)
                yield seed, ls, _flyable(ls, seed)


def test_the_dense_tail_exchange_is_the_best_of_every_pair() -> None:
    found = 0
    fleets = [(3, MINMAX, None), (3, MINMAX, 1.0), (3, CUMULATIVE, None)]
    for seed, ls, routes in searches(fleets, 30):
        rng = random.Random(seed)
        for _ in range(4):
            a, b = sorted(rng.sample(range(3), 2))
            fin = [ls.tb.route_time(vi, r) for vi, r in enumerate(routes)]
            got = two_opt_star_dense(ls, routes, fin, a, b)
            assert got == _every_pair(ls, routes, fin, a, b)
            if got:
                found += 1
                for vi, r in got.items():
                    routes[vi] = r
    assert found >= 10  # improving exchanges were there to find


def test_the_dense_exchange_serves_long_routes_under_the_unranked_scores() -> None:
    ls = LocalSearch(Tables(euclidean(2, 8, 0), MINMAX), NEVER)
    assert usable(ls, 30, 30) and not usable(ls, 5, 5)
    big = LocalSearch(Tables(euclidean(6, 8, 0), MINMAX), NEVER)  # ranked: 5 or more vehicles
    assert big.ranked and not usable(big, 30, 30)


def test_no_tail_exchange_gives_a_vehicle_an_option_it_may_not_do() -> None:
    """A tail holding an option the other vehicle may not do cannot move there, in either
    2-opt* (its missing legs once read as the start row's and the last column's)."""
    proposed = 0
    for seed in range(10):
        for function in (MINMAX, CUMULATIVE):
            inst = euclidean(3, 30, seed, lines=True, size_m=20_000.0, line_m=2_000.0)
            tb = Tables(inst, function)
            _knock_out(tb, seed)
            ls = LocalSearch(tb, NEVER)
            routes = _flyable(ls, seed)
            fin = [tb.route_time(vi, r) for vi, r in enumerate(routes)]
            for a, b in ((0, 1), (0, 2), (1, 2)):
                for move in (two_opt_star_at, two_opt_star_dense):
                    change = move(ls, routes, fin, a, b)
                    if change:
                        proposed += 1
                        assert all(k >= 0 for r in change.values() for k in r)
                        for vi, r in change.items():
                            assert tb.route_time(vi, r) < INF
    assert proposed >= 10
