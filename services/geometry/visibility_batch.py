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

from services.distinct import distinct
from services.geometry.visibility import VisibilityMap, _tangent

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
    if not len(legs):
        return np.full(0, NO_ROUTE)
    index, inverse = distinct_points(np.asarray(legs, dtype=float).reshape(-1, 2))
    return lengths_between(vmap, index, inverse.reshape(-1, 2))


def lengths_between(vmap: VisibilityMap, index: list[Point], ends: np.ndarray) -> np.ndarray:
    """:func:`leg_lengths` of legs given as (start, end) rows of indices into distinct
    ``index`` points, for a caller that has them already (one sort of the points, not two)."""
    out = np.full(len(ends), NO_ROUTE)
    if not len(ends):
        return out
    vmap.cache_size = max(vmap.cache_size, 2 * len(index))
    given = np.array(index, dtype=float)
    usable = np.ones(len(given), dtype=bool)
    proj = given.copy()
    # the same band projection and verdict as a single route
    for i, (why, q) in enumerate(vmap.entries(index)):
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
    points = distinct(np.concatenate([s, e]))
    reach = _reach_rows(vmap, proj[points])
    out = np.full(len(s), np.inf)
    order = np.argsort(s, kind="stable")
    starts, first = np.unique(s[order], return_index=True)
    bounds = [*first[1:], len(order)]
    for src, lo, hi in zip(starts.tolist(), first.tolist(), bounds, strict=True):
        rows = order[lo:hi]
        from_s = reach[np.searchsorted(points, src)]
        seen = np.flatnonzero(np.isfinite(from_s))
        if not len(seen):
            continue
        d_s = np.min(from_s[seen, None] + vmap.dist[seen], axis=0)
        into = reach[np.searchsorted(points, e[rows])]
        out[rows] = np.min(d_s[None, :] + into, axis=1)
    return out


REACH_CHUNK = 1024  # points per vectorised tangent test: (chunk, nodes, 2) floats at a time


def _reach_rows(vmap: VisibilityMap, pts: np.ndarray) -> np.ndarray:
    """For each point, its distance to every graph node it sees along a tangent segment (inf
    elsewhere): what route() reads from its per-point candidates and visibility memo. Points
    the memo holds are read from it; the others are tested together, one tangent test and
    one visibility test for all of them, and their memo entries are left as route() would
    have left them."""
    n = len(vmap.nodes.xy)
    out = np.full((len(pts), n), np.inf)
    fresh = []
    for k, p in enumerate(pts):
        entry = vmap._cache.get((float(p[0]), float(p[1])))
        if entry is None:
            fresh.append(k)
        elif len(entry[0]):
            seen = vmap._sees(p, entry, np.arange(len(entry[0])))
            out[k, entry[0][seen]] = entry[1][seen]
    nodes = np.arange(n)[None, :]
    for lo in range(0, len(fresh), REACH_CHUNK):
        rows = np.array(fresh[lo : lo + REACH_CHUNK])
        p = pts[rows]
        pi, ni = np.nonzero(_tangent(vmap.nodes, nodes, p[:, None, :]))  # row-major: pi sorted
        ends = vmap.nodes.xy[ni]
        dist = np.hypot(*(ends - p[pi]).T)
        seen = vmap.clear(shapely.linestrings(np.stack([p[pi], ends], axis=1)))
        out[rows[pi[seen]], ni[seen]] = dist[seen]
        cut = np.searchsorted(pi, np.arange(1, len(rows)))
        per_point = zip(np.split(ni, cut), np.split(dist, cut), np.split(seen, cut), strict=True)
        for q, (cand, d, vis) in zip(p.tolist(), per_point, strict=True):
            vmap._remember_candidates((q[0], q[1]), [cand, d, vis.astype(np.int8)])
    return out
