"""2-opt within a route over every stretch at once, with numpy, for long routes.

:func:`~services.assignment.local_moves.two_opt_at` tries the stretches whose new first arc
joins neighbours, one at a time in Python. On routes longer than the neighbour lists that
misses some: undoing a reversed stretch a walk's scatter left was missed in 13 of 60 perturbed
routes of two of 72 lines. :func:`two_opt_dense` scores every stretch of the route in a few
array operations, quicker there (0.10 ms a call against 0.17 ms). The score of a route's new
finish grows with it under every score :meth:`LocalSearch.key` ranks, so the best stretch is
the one finishing soonest, the first of equal ones in (i, j) order, as in the loop.
:func:`reverse_stretch` picks between them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from services.assignment.costs import INF
from services.assignment.local_moves import Change, prefix, two_opt_at
from services.assignment.local_tails import DenseTables, fits

if TYPE_CHECKING:
    from services.assignment.local import LocalSearch, Routes

MIN_ROUTE = 24  # shorter routes keep the loop: as quick there, and its walks are the tuned ones
_ABOVE: dict[int, np.ndarray] = {}


def _above(m: int) -> np.ndarray:
    """(m, m): 0 where j > i (a stretch of two or more), INF elsewhere."""
    got = _ABOVE.get(m)
    if got is None:
        got = np.where(np.triu(np.ones((m, m), dtype=bool), 1), 0.0, INF)
        _ABOVE[m] = got
    return got


def two_opt_dense(ls: LocalSearch, routes: Routes, fin: list[float], vi: int) -> Change:
    """Reverse the best stretch r[i..j] of route ``vi``, each option switched to its reverse
    alternative (a line flown the other way)."""
    tb = ls.tb
    r = routes[vi]
    m = len(r)
    if m < 2:
        return None
    if ls.dense is None:
        ls.dense = DenseTables(tb)
    d, cost = ls.dense.rows(vi), ls.dense.cost
    pre = np.asarray(prefix(ls, vi, r))
    if pre[-1] == INF:
        return None
    reversed_ = [ls.reverse[k][vi] for k in r]
    rev, ra = np.asarray(reversed_), np.asarray(r)
    leg = d[rev[1:], rev[:-1]]  # rev[t + 1] -> rev[t]
    gaps = np.isinf(leg)
    sums = np.zeros(m)  # sums over stretches of those legs plus rev[t]'s time
    np.cumsum(np.where(gaps, 0.0, leg + cost[rev[:-1]]), out=sums[1:])
    prev = np.empty(m, dtype=ra.dtype)
    prev[0], prev[1:] = tb.start, ra[:-1]
    # t[i, j]: the finish with r[i..j] reversed, summed in the loop's order
    t = pre[:m, None] + d[prev[:, None], rev] + cost[rev] + sums - sums[:m, None]
    q = ra[1:]
    t[:, : m - 1] += d[rev[:, None], q] + cost[q] + (fin[vi] - pre[2:])
    t += _above(m)
    if gaps.any():  # a stretch over a reversed leg that has no route
        nones = np.zeros(m, dtype=np.int64)
        np.cumsum(gaps, out=nones[1:])
        t[nones[None, :] != nones[:, None]] = INF
    at = int(t.argmin())
    least = float(t.flat[at])
    if least == INF or ls.key(ls.rest(fin, vi, vi), 0, least) >= ls.score(fin):
        return None
    i, j = divmod(at, m)
    return {vi: r[:i] + reversed_[i : j + 1][::-1] + r[j + 1 :]}


def reverse_stretch(ls: LocalSearch, routes: Routes, fin: list[float], vi: int) -> Change:
    """The best 2-opt of route ``vi``: over every stretch where the loop would look at only
    some (a route longer than the neighbour lists) and the dense tables fit."""
    dense = len(routes[vi]) >= MIN_ROUTE and fits(ls.tb)
    return (two_opt_dense if dense else two_opt_at)(ls, routes, fin, vi)
