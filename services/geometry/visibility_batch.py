"""Leg lengths of a whole cost matrix at once, without a path object per leg.

A cost matrix asks many legs between few distinct points (a 20 × 200 matrix: ~60k legs, ~250
points). :func:`leg_lengths` gives the same lengths as :meth:`VisibilityMap.route`, computed per
distinct point instead of per leg: every point's clearance-band projection and visible graph
nodes once; every straight leg in one vectorised segment test (both directions of a pair share
it); and for the legs that are not straight, one "Dijkstra per source" from the Floyd-Warshall
table, ``D_s = min_u (|s-u| + dist[u, :])`` once per distinct start, then per end ``e``:
``min_v (D_s[v] + |v-e|)``, which is the route's least (entry node, exit node) pair regrouped.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import shapely

from services.geometry.visibility import VisibilityMap

NO_ROUTE = -1.0

Point = tuple[float, float]


def distinct_points(xy: np.ndarray) -> tuple[list[Point], np.ndarray]:
    """The distinct rows of an (n, 2) array in one sort (each pair as one complex number,
    -0.0 equal to 0.0), and the index of each row's point among them."""
    flat = np.ascontiguousarray(xy, dtype=float).reshape(-1, 2)
    points, inverse = np.unique(flat.view(np.complex128).ravel(), return_inverse=True)
    return list(zip(points.real.tolist(), points.imag.tolist(), strict=True)), inverse.reshape(-1)


def leg_lengths(
    vmap: VisibilityMap, legs: Sequence[tuple[Point, Point]] | np.ndarray
) -> np.ndarray:
    """Length in metres of every leg, given as ((x0, y0), (x1, y1)) or an (n, 2, 2) array, or
    :data:`NO_ROUTE` where ``vmap.route`` finds none (ask ``vmap.route`` for the reason: those
    legs are few)."""
    out = np.full(len(legs), NO_ROUTE)
    if not len(legs):
        return out
    index, inverse = distinct_points(np.asarray(legs, dtype=float).reshape(-1, 2))
    ends = inverse.reshape(-1, 2)
    vmap.cache_size = max(vmap.cache_size, 2 * len(index))
    given = np.array(index, dtype=float)
    usable = np.ones(len(given), dtype=bool)
    proj = given.copy()
    for i, (x, y) in enumerate(index):
        why, q = vmap._entry(x, y)  # the same band projection and verdict as a single route
        usable[i] = why is None
        proj[i] = q
    # the hop from a point in the clearance band to its projection, as route() flies it
    hop = np.hypot(*(given - proj).T)
    ok = usable[ends[:, 0]] & usable[ends[:, 1]]
    legs_ok = np.flatnonzero(ok)
    if not len(legs_ok):
        return out
    s, e = ends[legs_ok, 0], ends[legs_ok, 1]
    straight = _straight(vmap, proj, s, e)
    direct = np.hypot(*(proj[s] - proj[e]).T)
    out[legs_ok[straight]] = hop[s[straight]] + direct[straight] + hop[e[straight]]
    bent = ~straight
    if bent.any() and len(vmap.nodes.xy):
        around = _around(vmap, proj, s[bent], e[bent])
        found = np.isfinite(around)
        rows = legs_ok[bent][found]
        sb, eb = s[bent][found], e[bent][found]
        out[rows] = hop[sb] + around[found] + hop[eb]
    return out


def _straight(vmap: VisibilityMap, proj: np.ndarray, s: np.ndarray, e: np.ndarray) -> np.ndarray:
    """The straight-segment test of every leg, once per unordered pair of points."""
    # a segment's coverage by the free space does not depend on its direction
    width = len(proj)
    codes, back = np.unique(np.minimum(s, e) * width + np.maximum(s, e), return_inverse=True)
    segs = np.stack([proj[codes // width], proj[codes % width]], axis=1)
    clear = vmap.clear(shapely.linestrings(segs))
    return clear[back.reshape(-1)]


def _around(vmap: VisibilityMap, proj: np.ndarray, s: np.ndarray, e: np.ndarray) -> np.ndarray:
    """Shortest length through the graph (s → entry node … exit node → e) of each leg; inf
    where no visible node pair connects them."""
    n = len(vmap.nodes.xy)
    points = np.unique(np.concatenate([s, e]))
    reach = {int(p): _reach(vmap, proj[p], n) for p in points}
    out = np.full(len(s), np.inf)
    order = np.argsort(s, kind="stable")
    starts, first = np.unique(s[order], return_index=True)
    bounds = [*first[1:], len(order)]
    for src, lo, hi in zip(starts.tolist(), first.tolist(), bounds, strict=True):
        rows = order[lo:hi]
        from_s = reach[src]
        seen = np.flatnonzero(np.isfinite(from_s))
        if not len(seen):
            continue
        d_s = np.min(from_s[seen, None] + vmap.dist[seen], axis=0)
        into = np.stack([reach[int(p)] for p in e[rows]])
        out[rows] = np.min(d_s[None, :] + into, axis=1)
    return out


def _reach(vmap: VisibilityMap, p: np.ndarray, n: int) -> np.ndarray:
    """Distance from p to every graph node it sees along a tangent segment, inf elsewhere: the
    candidates and visibility memo that route() uses."""
    entry = vmap._candidates(p)
    cand, dist = entry[0], entry[1]
    row = np.full(n, np.inf)
    if len(cand):
        seen = vmap._sees(p, entry, np.arange(len(cand)))
        row[cand[seen]] = dist[seen]
    return row
