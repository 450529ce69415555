"""2-opt* over every pair of cut points at once, with numpy, for long routes.

:func:`~services.assignment.local_moves.two_opt_star_at` tries the cut points next to each
option's neighbours, one pair at a time in Python: on two routes of 72 lines, about 1,900 pairs
and a sixth of a walk's round. Here every pair of the two routes is scored in a few array
operations, so the neighbourhood is whole and cheaper. The scores are those of
:meth:`LocalSearch.key` (all times are whole milliseconds, so the float sums are exact), and
of the least the first in (i, j) order is taken, as the pairwise loop does.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from services.assignment.costs import INF
from services.assignment.local_moves import Change, _tail_times, prefix

if TYPE_CHECKING:
    from services.assignment.local import LocalSearch, Routes

MIN_PAIRS = 400  # below this many cut-point pairs the pairwise loop is as quick
MAX_CELLS = 4_000_000  # dense travel tables for all vehicles, at most (32 MB)


def dense_rows(ls: LocalSearch, vi: int) -> np.ndarray:
    """Vehicle ``vi``'s travel table as floats, INF for no leg (built once, kept on ``ls``)."""
    got = ls.dense.get(vi)
    if got is None:
        rows = ls.tb.tt[vi]
        got = np.array([[INF if t is None else t for t in row] for row in rows], dtype=float)
        ls.dense[vi] = got
    return got


def usable(ls: LocalSearch, la: int, lb: int) -> bool:
    """Whether the dense 2-opt* serves routes of these lengths under this score."""
    tb = ls.tb
    return (
        not ls.ranked and (la + 1) * (lb + 1) >= MIN_PAIRS and (tb.n + 1) * tb.n * tb.V <= MAX_CELLS
    )


def two_opt_star_dense(ls: LocalSearch, routes: Routes, fin: list[float], a: int, b: int) -> Change:
    """Exchange the tails of routes a and b (a[:i] + b[j:], b[:j] + a[i:]) at the best pair of
    cut points, each tail's options switched to the alternative its new vehicle may do."""
    tb, start = ls.tb, ls.tb.start
    ra, rb = routes[a], routes[b]
    la, lb = len(ra), len(rb)
    cost = np.asarray(tb.cost + [0], dtype=float)  # index -1 (no alternative) reads 0
    pa = np.asarray(prefix(ls, a, ra))
    pb = np.asarray(prefix(ls, b, rb))
    b_on_a = [ls.same[k][a] for k in rb]
    a_on_b = [ls.same[k][b] for k in ra]
    sa = np.asarray(_tail_times(ls, a, b_on_a))
    sb = np.asarray(_tail_times(ls, b, a_on_b))
    prev_a = np.asarray([start, *ra])
    prev_b = np.asarray([start, *rb])
    s_of = np.asarray(b_on_a, dtype=int)  # b's tail options on a
    t_of = np.asarray(a_on_b, dtype=int)  # a's tail options on b
    na = np.empty((la + 1, lb + 1))
    na[:, lb] = pa
    if lb:
        legs = dense_rows(ls, a)[np.ix_(prev_a, np.maximum(s_of, 0))]
        na[:, :lb] = pa[:, None] + legs + cost[s_of][None, :] + sa[None, :lb]
        na[:, :lb][:, (s_of < 0) | (sa[:lb] == INF)] = INF
    nb = np.empty((la + 1, lb + 1))
    nb[la, :] = pb
    if la:
        legs = dense_rows(ls, b)[np.ix_(prev_b, np.maximum(t_of, 0))].T
        nb[:la, :] = pb[None, :] + legs + cost[t_of][:, None] + sb[:la, None]
        nb[:la, :][(t_of < 0) | (sb[:la] == INF), :] = INF
    na[0, 0] = nb[0, 0] = na[la, lb] = nb[la, lb] = INF  # no exchange at all
    rest = ls.rest(fin, a, b)
    mx = np.maximum(np.maximum(na, nb), rest[0])
    total = rest[-1] + na + nb
    if ls.blend is not None and ls.minmax:
        first, second = ls.blend * mx + total, mx
    elif ls.minmax:
        first, second = mx, total
    else:
        first, second = total, mx
    first = np.where(np.isfinite(na) & np.isfinite(nb) & np.isfinite(first), first, INF)
    least = first.min()
    if least == INF:
        return None
    at = np.flatnonzero(first == least)
    pick = at[np.argmin(second.ravel()[at])]  # argmin: the first of equal ones
    if (float(least), float(second.ravel()[pick])) >= ls.score(fin):
        return None
    i, j = divmod(int(pick), lb + 1)
    return {a: ra[:i] + b_on_a[j:], b: rb[:j] + a_on_b[i:]}
