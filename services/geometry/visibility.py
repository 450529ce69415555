"""Shortest paths through an OperatingRegion: a reduced visibility graph over its free space.

The free space is the union of the keep-in zones (the whole plane if there are none) minus the
keep-out zones, shrunk by a small clearance so that the straight segments of a route stay a little
away from every zone edge. Only corners where the free space is reflex can lie on a shortest path,
and only segments tangent to the obstacles at both ends are needed, so the graph keeps just those
(the classic reduced visibility graph): the result is the exact shortest path of the shrunk free
space, with far fewer visibility tests. Node-to-node distances are precomputed once per region.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import shapely
import shapely.ops
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from services.geometry.zones import grow

EPS = 1e-3  # m: tolerance of the visibility test (a segment may touch the free-space boundary)
SIMPLIFY = 1e-2  # m: near-duplicate and collinear vertices closer than this are merged
CACHE_POINTS = 8192  # entries of each per-point / per-leg memo, at least


@dataclass
class Route:
    """A planned leg: planar points (east, north) from start to end and their length in metres."""

    points: list[tuple[float, float]]
    length: float


@dataclass
class NoRoute:
    """Why a leg has no route (start or end forbidden, or not connected)."""

    reason: str


@dataclass
class _Nodes:
    xy: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    prev: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    next: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))

    def __post_init__(self) -> None:
        self.to_prev = self.prev - self.xy
        self.to_next = self.next - self.xy
        self.arm = np.hypot(*self.to_prev.T) * np.hypot(*self.to_next.T)


def _shortest_paths(weights: np.ndarray) -> np.ndarray:
    """All-pairs shortest path lengths of a dense weight matrix (Floyd-Warshall, one numpy
    min-plus step per corner). networkx's floyd_warshall_numpy runs this very loop after
    converting its graph to the matrix we already hold; importing networkx would cost `gcs
    plan` 0.15-0.25 s, a fifth of its budget, for this one call (the road network of the
    OsmPlanner, a real graph, still uses it)."""
    dist = weights.copy()
    for k in range(len(dist)):
        np.minimum(dist, dist[:, k, None] + dist[None, k, :], out=dist)
    return dist


def _polygons(geom: BaseGeometry | None) -> list[Polygon]:
    if geom is None or geom.is_empty:
        return []
    if isinstance(geom, Polygon):
        return [geom]
    return [g for g in getattr(geom, "geoms", []) if isinstance(g, Polygon) and not g.is_empty]


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _corners(polys: list[Polygon], left_turns: bool) -> _Nodes:
    """Ring vertices turning the given way (rings oriented with the kept side on their left)."""
    xy, prev, nxt = [], [], []
    for poly in polys:
        poly = shapely.geometry.polygon.orient(poly, 1.0)
        for ring in (poly.exterior, *poly.interiors):
            c = np.asarray(ring.coords)[:-1]
            if len(c) < 3:
                continue
            p, n = np.roll(c, 1, axis=0), np.roll(c, -1, axis=0)
            turn = _cross(c - p, n - c)
            scale = np.linalg.norm(c - p, axis=1) * np.linalg.norm(n - c, axis=1)
            mask = turn > 1e-9 * scale if left_turns else turn < -1e-9 * scale
            xy.append(c[mask])
            prev.append(p[mask])
            nxt.append(n[mask])
    if not xy:
        return _Nodes()
    return _Nodes(np.concatenate(xy), np.concatenate(prev), np.concatenate(nxt))


class VisibilityMap:
    """Free space of one OperatingRegion with its reduced visibility graph and distance table."""

    def __init__(
        self,
        keep_ins: Sequence[Polygon] = (),
        keep_outs: Sequence[Polygon] = (),
        clearance: float = 1.0,
    ):
        self.clearance = max(0.0, float(clearance))
        allowed = shapely.unary_union(list(keep_ins)) if keep_ins else None
        blocked = shapely.unary_union(list(keep_outs)) if keep_outs else None
        self.bounded = allowed is not None
        self.allowed, self.blocked = allowed, blocked
        plan_blocked = grow(blocked, self.clearance) if blocked is not None else None
        if self.bounded:
            free = grow(allowed, -self.clearance)
            if plan_blocked is not None:
                free = free.difference(plan_blocked)
            free = shapely.simplify(free, SIMPLIFY, preserve_topology=True)
            self._free = free
            pieces = _polygons(free)
            outer = shapely.unary_union([Polygon(p.exterior) for p in pieces])
            holes = [Polygon(r) for p in pieces for r in p.interiors]
            self._outer = outer.buffer(EPS, join_style="mitre")
            self._test = grow(shapely.unary_union(holes), -EPS) if holes else None
            self.nodes = _corners(pieces, left_turns=False)
        else:
            self._free = None
            self._outer = None
            if plan_blocked is not None:
                plan_blocked = shapely.simplify(plan_blocked, SIMPLIFY, preserve_topology=True)
                self._test = grow(plan_blocked, -EPS)
            else:
                self._test = None
            self.nodes = _corners(_polygons(plan_blocked), left_turns=True)
        self._plan_blocked = plan_blocked
        guard = self.clearance / 2.0
        self._guard_in = grow(allowed, -guard) if allowed is not None else None
        self._guard_out = grow(blocked, guard) if blocked is not None else None
        for g in (allowed, blocked, self._test, self._outer, self._guard_in, self._guard_out):
            if g is not None:
                shapely.prepare(g)
        self.weights = self._build_graph()
        self.dist = _shortest_paths(self.weights)
        self._adj = []
        for i, row in enumerate(self.weights):
            nbrs = np.flatnonzero(np.isfinite(row))
            nbrs = nbrs[nbrs != i]
            self._adj.append((nbrs, row[nbrs]))
        self._cache: dict[tuple[float, float], list] = {}
        self._points: dict[tuple[float, float], tuple[str | None, tuple[float, float]]] = {}
        self._legs: dict[tuple, Route | NoRoute] = {}  # vehicles of one region share legs
        self.cache_size = CACHE_POINTS  # grown to the largest request seen (see routes())

    # -- visibility ---------------------------------------------------------------------------
    def clear(self, lines: np.ndarray) -> np.ndarray:
        """For each LineString, True if it stays in the (clearance-shrunk) free space."""
        ok = np.ones(len(lines), dtype=bool)
        if self._outer is not None:
            ok &= shapely.covers(self._outer, lines)
        if self._test is not None:
            ok[ok] = ~shapely.intersects(self._test, lines[ok])
        return ok

    def safe(self, points: Sequence[tuple[float, float]]) -> bool:
        """True if a polyline keeps half the clearance from every real zone edge (the test a
        smoothed route must pass)."""
        line = shapely.linestrings(np.asarray(points, dtype=float))
        if self._guard_in is not None and not shapely.covers(self._guard_in, line):
            return False
        return self._guard_out is None or not shapely.intersects(self._guard_out, line)

    def _build_graph(self) -> np.ndarray:
        """The reduced visibility graph as its weight matrix: corner-to-corner lengths, inf
        where two corners are not joined, 0 on the diagonal."""
        nodes = self.nodes
        n = len(nodes.xy)
        weights = np.full((n, n), np.inf)
        np.fill_diagonal(weights, 0.0)
        if n < 2:
            return weights
        i, j = np.triu_indices(n, k=1)
        keep = _tangent(nodes, i, nodes.xy[j]) & _tangent(nodes, j, nodes.xy[i])
        i, j = i[keep], j[keep]
        lines = shapely.linestrings(np.stack([nodes.xy[i], nodes.xy[j]], axis=1))
        ok = self.clear(lines)
        i, j = i[ok], j[ok]
        weights[i, j] = weights[j, i] = np.hypot(*(nodes.xy[i] - nodes.xy[j]).T)
        return weights

    @property
    def edge_count(self) -> int:
        """Edges of the visibility graph."""
        return int(np.isfinite(self.weights).sum() - len(self.weights)) // 2

    def _candidates(self, p: np.ndarray) -> list:
        """Graph nodes a point might see along a segment tangent at the node: their indices,
        distances and a visibility memo (-1 unknown, 0 hidden, 1 seen), kept per point."""
        key = (float(p[0]), float(p[1]))  # exact: matrix legs share the very same points
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        cand = np.flatnonzero(_tangent(self.nodes, np.arange(len(self.nodes.xy)), p))
        entry = [cand, np.hypot(*(self.nodes.xy[cand] - p).T), np.full(len(cand), -1, np.int8)]
        self._remember_candidates(key, entry)
        return entry

    def _remember_candidates(self, key: tuple[float, float], entry: list) -> None:
        if len(self._cache) >= self.cache_size:
            self._cache.pop(next(iter(self._cache)))
        self._cache[key] = entry

    def _sees(self, p: np.ndarray, entry: list, rows: np.ndarray) -> np.ndarray:
        """Visibility of the candidate nodes ``rows`` from p, tested once and remembered."""
        cand, _, seen = entry
        todo = rows[seen[rows] < 0]
        if len(todo):
            ends = self.nodes.xy[cand[todo]]
            lines = shapely.linestrings(np.stack([np.broadcast_to(p, ends.shape), ends], axis=1))
            seen[todo] = self.clear(lines)
        return seen[rows] == 1

    def _best_pair(self, sa: np.ndarray, ea: np.ndarray) -> tuple[int, int] | None:
        """The visible (entry node, exit node) pair of least total length. Every candidate's
        visibility is tested in one vectorised call per end point (and remembered per point):
        cheaper than testing lazily in Python for graphs of a few hundred corners."""
        su, sv = self._candidates(sa), self._candidates(ea)
        if not len(su[0]) or not len(sv[0]):
            return None
        ru = np.flatnonzero(self._sees(sa, su, np.arange(len(su[0]))))
        cv = np.flatnonzero(self._sees(ea, sv, np.arange(len(sv[0]))))
        if not len(ru) or not len(cv):
            return None
        total = su[1][ru][:, None] + self.dist[np.ix_(su[0][ru], sv[0][cv])] + sv[1][cv][None, :]
        k = int(np.argmin(total))
        if not math.isfinite(total.flat[k]):
            return None
        a, b = divmod(k, total.shape[1])
        return int(su[0][ru[a]]), int(sv[0][cv[b]])

    # -- points -------------------------------------------------------------------------------
    def forbidden(self, x: float, y: float) -> str | None:
        """Why a point may not be flown through (inside a keep-out, outside the keep-ins)."""
        pt = shapely.points(x, y)
        if self.blocked is not None and shapely.contains_properly(self.blocked, pt):
            return "inside a keep-out zone"
        if self.allowed is not None and not shapely.covers(self.allowed, pt):
            return "outside the keep-in zones"
        return None

    def _entry(self, x: float, y: float) -> tuple[str | None, tuple[float, float]]:
        """Why the point is forbidden (or None), and the point itself or, if it lies in the
        clearance band along a zone edge, the nearest point of the planning free space.
        Remembered per point: the legs of a cost matrix share their ends."""
        key = (x, y)
        hit = self._points.get(key)
        if hit is not None:
            return hit
        pt = shapely.points(x, y)
        found: tuple[str | None, tuple[float, float]] = (None, (x, y))
        if not self._plain(np.array([pt]))[0]:
            why = self.forbidden(x, y)
            if self.bounded and self._free.is_empty:
                found = (why or "in a region with no free space", (x, y))
            else:
                room = self._free if self.bounded else self._plan_blocked.boundary
                q = shapely.ops.nearest_points(room, pt)[0]
                found = (why, (q.x, q.y))
        self._remember_point(key, found)
        return found

    def _remember_point(self, key: tuple[float, float], found: tuple) -> None:
        if len(self._points) >= self.cache_size:
            self._points.pop(next(iter(self._points)))
        self._points[key] = found

    def _plain(self, pts: np.ndarray) -> np.ndarray:
        """For each shapely Point, True if it is in the planning free space itself: flown as
        it is, neither forbidden nor in a zone's clearance band (where _entry projects it)."""
        if self.bounded:
            if self._free.is_empty:
                return np.zeros(len(pts), dtype=bool)
            return self.clear(pts)
        if self._plan_blocked is not None:
            return ~shapely.intersects(self._test, pts)
        return np.ones(len(pts), dtype=bool)

    def entries(self, points: list[tuple[float, float]]) -> list[tuple[str | None, tuple]]:
        """:meth:`_entry` of many points: those not remembered take the free-space test in one
        vectorised call, and only the few that fail it (in a zone's clearance band, or
        forbidden) go through :meth:`_entry` one by one. A matrix has hundreds of points."""
        fresh = [p for p in dict.fromkeys(points) if p not in self._points]
        if fresh:
            plain = self._plain(shapely.points(np.array(fresh, dtype=float)))
            for p, ok in zip(fresh, plain.tolist(), strict=True):
                if ok:
                    self._remember_point(p, (None, p))
        return [self._entry(x, y) for x, y in points]

    # -- legs ---------------------------------------------------------------------------------
    def route(self, start: tuple[float, float], end: tuple[float, float]) -> Route | NoRoute:
        """Shortest path from start to end, or why there is none (remembered per leg)."""
        key = (*start, *end)
        hit = self._legs.get(key)
        if hit is None:
            hit = self._route(start, end)
            if len(self._legs) >= self.cache_size:
                self._legs.pop(next(iter(self._legs)))
            self._legs[key] = hit
        return hit

    def _route(self, start: tuple[float, float], end: tuple[float, float]) -> Route | NoRoute:
        (why_s, s), (why_e, e) = self._entry(*start), self._entry(*end)
        for what, why in (("start", why_s), ("end", why_e)):
            if why:
                return NoRoute(f"{what} point is {why}")
        sa, ea = np.array(s), np.array(e)
        line = shapely.linestrings([[s, e]])
        if self.clear(line)[0]:
            middle: list[tuple[float, float]] = []
        else:
            pair = self._best_pair(sa, ea)
            if pair is None:
                return NoRoute("start and end are not connected in the operating region")
            middle = [tuple(self.nodes.xy[v]) for v in self._node_path(*pair)]
        pts = _dedupe([tuple(start), s, *middle, e, tuple(end)])
        return Route(pts, path_length(pts))

    def routes(
        self, legs: Sequence[tuple[tuple[float, float], tuple[float, float]]]
    ) -> list[Route | NoRoute]:
        """Many legs at once: the same answers as :meth:`route`, with the straight-line test of
        every leg done in one vectorised call (most legs of a cost matrix are straight). The
        memos grow to hold a whole request, so its legs never evict each other's points."""
        self.cache_size = max(self.cache_size, 2 * len(legs))
        out: list[Route | NoRoute | None] = [None] * len(legs)
        direct_idx, lines = [], []
        ends = self.entries([tuple(p) for leg in legs for p in leg])
        for k, (start, end) in enumerate(legs):
            (why_s, s), (why_e, e) = ends[2 * k], ends[2 * k + 1]
            if why_s or why_e:
                out[k] = self.route(start, end)
            else:
                direct_idx.append(k)
                lines.append((s, e))
        if lines:
            clear = self.clear(shapely.linestrings(np.array(lines, dtype=float)))
            for k, (s, e), ok in zip(direct_idx, lines, clear, strict=True):
                if ok:
                    start, end = legs[k]
                    pts = _dedupe([tuple(start), s, e, tuple(end)])
                    out[k] = Route(pts, path_length(pts))
                else:
                    out[k] = self.route(*legs[k])
        return out

    def length(self, start: tuple[float, float], end: tuple[float, float]) -> float:
        """Route length in metres, or -1 when there is none."""
        r = self.route(start, end)
        return r.length if isinstance(r, Route) else -1.0

    def _node_path(self, u: int, v: int) -> list[int]:
        path = [u]
        while u != v and len(path) <= len(self.nodes.xy):
            nbrs, w = self._adj[u]
            u = int(nbrs[int(np.argmin(w + self.dist[nbrs, v]))])
            path.append(u)
        return path


def _tangent(nodes: _Nodes, idx: np.ndarray, other: np.ndarray) -> np.ndarray:
    """True where the segment node→other leaves both ring neighbours of the node on one side."""
    d = other - nodes.xy[idx]
    ca = _cross(d, nodes.to_prev[idx])
    cb = _cross(d, nodes.to_next[idx])
    scale = (d[..., 0] ** 2 + d[..., 1] ** 2) * nodes.arm[idx]
    return ca * cb >= -1e-12 * scale


def _dedupe(pts: list[tuple[float, float]]) -> list[tuple[float, float]]:
    out: list[tuple[float, float]] = []
    for p in pts:
        if not out or math.dist(out[-1], p) > 1e-6:
            out.append((float(p[0]), float(p[1])))
    if len(out) == 1:
        out.append(out[0])
    return out


def path_length(pts: Sequence[tuple[float, float]]) -> float:
    """Length of a polyline in metres."""
    return sum(math.dist(a, b) for a, b in zip(pts, pts[1:], strict=False))
