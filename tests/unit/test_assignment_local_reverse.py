"""The dense 2-opt reverses the stretch key() ranks least over every stretch of the route (the
first of equals in (i, j) order), for each kind of score, and serves the long routes."""

from __future__ import annotations

import random

from services.assignment import local_reverse
from services.assignment.costs import CUMULATIVE, INF, MINMAX, Tables
from services.assignment.instances import euclidean
from services.assignment.local import LocalSearch
from services.assignment.local_moves import prefix, two_opt_at
from services.assignment.local_reverse import MIN_ROUTE, reverse_stretch, two_opt_dense
from tests.unit.test_assignment_local_dense import _flyable, searches
from tests.unit.test_assignment_local_moves import NEVER


def _every_stretch(ls: LocalSearch, routes, fin, vi: int):
    """2-opt written plainly: every i < j, the new route timed from scratch."""
    r = routes[vi]
    best_sc, best = ls.score(fin), None
    for i in range(len(r)):
        for j in range(i + 1, len(r)):
            new = r[:i] + [ls.reverse[k][vi] for k in r[i : j + 1]][::-1] + r[j + 1 :]
            t = prefix(ls, vi, new)[-1]
            if t == INF:
                continue
            sc = ls.key(ls.rest(fin, vi, vi), 0, t)
            if sc < best_sc:
                best_sc, best = sc, {vi: new}
    return best


def test_the_dense_two_opt_is_the_best_of_every_stretch() -> None:
    found = missed_by_the_loop = 0
    fleets = [(2, MINMAX, None), (2, MINMAX, 1.0), (2, CUMULATIVE, None)]
    fleets.append((6, MINMAX, None))  # ranked: longest, second longest, total
    for seed, ls, routes in searches(fleets, 40):
        for vi in random.Random(seed).sample(range(ls.tb.V), 2):
            fin = [ls.tb.route_time(v, r) for v, r in enumerate(routes)]
            got = two_opt_dense(ls, routes, fin, vi)
            assert got == _every_stretch(ls, routes, fin, vi)
            if got:
                found += 1
                missed_by_the_loop += two_opt_at(ls, routes, fin, vi) != got
                routes[vi] = got[vi]
    assert found >= 20  # improving reversals were there to find
    assert missed_by_the_loop >= 1  # and the neighbours' stretches alone do not hold them all


def test_long_routes_take_the_dense_two_opt(monkeypatch) -> None:
    ls = LocalSearch(Tables(euclidean(2, 60, 0, lines=True), MINMAX), NEVER)
    routes = _flyable(ls, 0)
    fin = [ls.tb.route_time(v, r) for v, r in enumerate(routes)]
    monkeypatch.setattr(local_reverse, "two_opt_dense", lambda *args: "dense")
    monkeypatch.setattr(local_reverse, "two_opt_at", lambda *args: "loop")
    long_one = max(range(2), key=lambda v: len(routes[v]))
    assert len(routes[long_one]) >= MIN_ROUTE
    assert reverse_stretch(ls, routes, fin, long_one) == "dense"
    short = [routes[long_one][: MIN_ROUTE - 1], routes[1 - long_one]]
    assert reverse_stretch(ls, short, fin, long_one) == "loop"
