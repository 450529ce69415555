"""2-opt*: exchange the tails of two routes, each tail's options switched to the alternative its
new vehicle may do.

:func:`two_opt_star_at` tries the cut points next to each option's neighbours, one pair at a
time in Python. On long routes (two of 72 lines: about 1,900 pairs, a sixth of a walk's round)
:func:`two_opt_star_dense` scores every pair of the two routes in a few numpy operations, so the
neighbourhood is whole and cheaper. Its scores are those of :meth:`LocalSearch.key` (all times
are whole milliseconds, so the float sums are exact), and of the least the first in (i, j)
order is taken, as the pairwise loop does. :func:`tail_exchange` picks between them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from services.assignment.costs import INF, Tables
from services.assignment.local_moves import Change, prefix

if TYPE_CHECKING:
    from services.assignment.local import LocalSearch, Routes


def _tail_times(ls: LocalSearch, vi: int, tail: list[int]) -> list[float]:
    """``out[j]``: time vehicle ``vi`` needs from completing ``tail[j]`` to the end of tail."""
    rows, cost = ls.tb.tt[vi], ls.tb.cost
    out = [0.0] * (len(tail) + 1)
    for j in range(len(tail) - 2, -1, -1):
        here, after = tail[j], tail[j + 1]
        # -1: an option this vehicle may not do (no alternative of it is its own); a tail
        # holding one cannot move here (its "legs" would read the start row and last column)
        leg = rows[here][after] if here >= 0 and after >= 0 else None
        nxt = out[j + 1]
        out[j] = INF if leg is None or nxt == INF else leg + cost[after] + nxt
    return out


def _tail_pairs(
    ls: LocalSearch,
    a: int,
    ra: list[int],
    b_on_a: list[int],
    b: int,
    rb: list[int],
    a_on_b: list[int],
) -> list[tuple[int, int]]:
    """Cut points (i, j) worth trying: one of the two new arcs joins neighbours, or leaves a
    start, or a tail is empty; all of them if the routes are short."""
    if len(ra) <= ls.k_near and len(rb) <= ls.k_near:
        pairs = {(i, j) for i in range(len(ra) + 1) for j in range(len(rb) + 1)}
    else:
        at_b = {k: j for j, k in enumerate(b_on_a)}
        at_a = {k: i for i, k in enumerate(a_on_b)}
        pairs = {(len(ra), j) for j in range(len(rb))} | {(i, len(rb)) for i in range(len(ra))}
        pairs |= {(0, j) for j in range(len(rb) + 1)} | {(i, 0) for i in range(len(ra) + 1)}
        for i in range(1, len(ra) + 1):
            pairs.update((i, at_b[m]) for m in ls.near(a, ra[i - 1]) if m in at_b)
        for j in range(1, len(rb) + 1):
            pairs.update((at_a[m], j) for m in ls.near(b, rb[j - 1]) if m in at_a)
    pairs.discard((len(ra), len(rb)))
    pairs.discard((0, 0))
    return sorted(pairs)


def two_opt_star_at(ls: LocalSearch, routes: Routes, fin: list[float], a: int, b: int) -> Change:
    """Exchange the tails of routes a and b: a[:i] + b[j:] and b[:j] + a[i:], each tail's
    options switched to the alternative its new vehicle may do."""
    tb, cost, start = ls.tb, ls.tb.cost, ls.tb.start
    ra, rb = routes[a], routes[b]
    if not ra and not rb:
        return None
    pa, pb = prefix(ls, a, ra), prefix(ls, b, rb)
    b_on_a = [ls.same[k][a] for k in rb]
    a_on_b = [ls.same[k][b] for k in ra]
    sa = _tail_times(ls, a, b_on_a)
    sb = _tail_times(ls, b, a_on_b)
    rest = ls.rest(fin, a, b)
    best_sc, best = ls.score(fin), None
    rows_a, rows_b = tb.tt[a], tb.tt[b]
    for i, j in _tail_pairs(ls, a, ra, b_on_a, b, rb, a_on_b):
        if pa[i] == INF or pb[j] == INF:
            continue
        if i < len(ra) and (a_on_b[i] < 0 or sb[i] == INF):
            continue
        if j < len(rb):
            s = b_on_a[j]
            leg = rows_a[ra[i - 1] if i else start][s] if s >= 0 else None
            if leg is None or sa[j] == INF:
                continue
            na = pa[i] + leg + cost[s] + sa[j]
        else:
            na = pa[i]
        if i < len(ra):
            leg = rows_b[rb[j - 1] if j else start][a_on_b[i]]
            if leg is None:
                continue
            nb = pb[j] + leg + cost[a_on_b[i]] + sb[i]
        else:
            nb = pb[j]
        sc = ls.key(rest, na, nb)
        if sc < best_sc:
            best_sc, best = sc, (i, j)
    if best is None:
        return None
    i, j = best
    return {a: ra[:i] + b_on_a[j:], b: rb[:j] + a_on_b[i:]}


MIN_PAIRS = 400  # below this many cut-point pairs the pairwise loop is as quick
MAX_CELLS = 4_000_000  # dense travel tables for all vehicles, at most (32 MB)


class DenseTables:
    """The travel tables as float arrays (INF for no leg), each vehicle's built when first
    asked for, and the on-task times (index -1, no alternative, reads 0)."""

    def __init__(self, tb: Tables) -> None:
        self.tb = tb
        self.cost = np.asarray([*tb.cost, 0], dtype=float)
        self._rows: dict[int, np.ndarray] = {}

    def rows(self, vi: int) -> np.ndarray:
        got = self._rows.get(vi)
        if got is None:
            got = np.array(
                [[INF if t is None else t for t in row] for row in self.tb.tt[vi]], dtype=float
            )
            self._rows[vi] = got
        return got


def fits(tb: Tables) -> bool:
    """Whether every vehicle's dense travel table (:class:`DenseTables`) fits in MAX_CELLS."""
    return (tb.n + 1) * tb.n * tb.V <= MAX_CELLS


def usable(ls: LocalSearch, la: int, lb: int) -> bool:
    """Whether :func:`two_opt_star_dense` serves routes of these lengths under this score."""
    return not ls.ranked and (la + 1) * (lb + 1) >= MIN_PAIRS and fits(ls.tb)


def two_opt_star_dense(ls: LocalSearch, routes: Routes, fin: list[float], a: int, b: int) -> Change:
    """Exchange the tails of routes a and b (a[:i] + b[j:], b[:j] + a[i:]) at the best pair of
    cut points, each tail's options switched to the alternative its new vehicle may do."""
    start = ls.tb.start
    ra, rb = routes[a], routes[b]
    la, lb = len(ra), len(rb)
    if ls.dense is None:
        ls.dense = DenseTables(ls.tb)
    dense, cost = ls.dense, ls.dense.cost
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
        legs = dense.rows(a)[np.ix_(prev_a, np.maximum(s_of, 0))]
        na[:, :lb] = pa[:, None] + legs + cost[s_of][None, :] + sa[None, :lb]
        na[:, :lb][:, (s_of < 0) | (sa[:lb] == INF)] = INF
    nb = np.empty((la + 1, lb + 1))
    nb[la, :] = pb
    if la:
        legs = dense.rows(b)[np.ix_(prev_b, np.maximum(t_of, 0))].T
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


def tail_exchange(ls: LocalSearch, routes: Routes, fin: list[float], a: int, b: int) -> Change:
    """The best 2-opt* of routes a < b: over every pair of cut points where that is quicker."""
    dense = usable(ls, len(routes[a]), len(routes[b]))
    return (two_opt_star_dense if dense else two_opt_star_at)(ls, routes, fin, a, b)
