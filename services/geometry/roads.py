"""A road network read from an OpenStreetMap XML file, as a networkx graph in the local frame.

Only ways tagged ``highway`` are roads; ``oneway`` is honoured. Edge weights are flat-earth
lengths in metres, so a shortest path is the shortest drive. Besides drives, the network names the
ways out of a circle (egress nodes), which a cordon closes.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import networkx as nx
import numpy as np

from services.geometry.frame import LocalFrame


class RoadError(ValueError):
    """An OSM file that cannot be read as a road network."""


@dataclass
class RoadPath:
    """A drive: planar points (east, north), including the start and end off the road."""

    points: list[tuple[float, float]]
    length: float


class RoadNetwork:
    """The roads of one OSM file: nodes by OSM id with their local position."""

    def __init__(self, graph: nx.DiGraph, xy: dict[int, tuple[float, float]]):
        self.graph = graph
        self.ids = np.array(sorted(n for n in graph.nodes), dtype=np.int64)
        self.xy = np.array([xy[i] for i in self.ids.tolist()], dtype=float).reshape(-1, 2)
        self.pos = xy

    @classmethod
    def read(cls, path: Path, frame: LocalFrame) -> RoadNetwork:
        """Parse an OSM XML file; RoadError names the file and the problem."""
        try:
            root = ET.parse(path).getroot()
        except (OSError, ET.ParseError) as exc:
            raise RoadError(f"{path}: {exc}") from None
        nodes: dict[int, tuple[float, float]] = {}
        for el in root.iter("node"):
            try:
                north, east = frame.to_ne(float(el.get("lat")), float(el.get("lon")))
                nodes[int(el.get("id"))] = (east, north)
            except (TypeError, ValueError):
                raise RoadError(f"{path}: node {el.get('id')} has no valid lat/lon") from None
        graph = nx.DiGraph()
        used: dict[int, tuple[float, float]] = {}
        for way in root.iter("way"):
            tags = {t.get("k"): t.get("v", "") for t in way.iter("tag")}
            if "highway" not in tags:
                continue
            refs = [int(nd.get("ref")) for nd in way.iter("nd") if nd.get("ref")]
            missing = [r for r in refs if r not in nodes]
            if missing:
                raise RoadError(f"{path}: way {way.get('id')} refers to unknown node {missing[0]}")
            oneway = tags.get("oneway", "no").lower()
            if oneway == "-1":
                refs.reverse()
            for a, b in zip(refs, refs[1:], strict=False):
                w = math.dist(nodes[a], nodes[b])
                graph.add_edge(a, b, weight=w)
                if oneway not in ("yes", "true", "1", "-1"):
                    graph.add_edge(b, a, weight=w)
                used[a], used[b] = nodes[a], nodes[b]
        if graph.number_of_nodes() == 0:
            raise RoadError(f"{path}: no highway ways")
        return cls(graph, used)

    def nearest(self, x: float, y: float) -> tuple[int, float]:
        """The road node closest to a point and its distance."""
        d = np.hypot(self.xy[:, 0] - x, self.xy[:, 1] - y)
        k = int(np.argmin(d))
        return int(self.ids[k]), float(d[k])

    def drive(self, start: tuple[float, float], end: tuple[float, float]) -> RoadPath | None:
        """Snap both ends to the road and take the shortest road path; None if not connected."""
        a, da = self.nearest(*start)
        b, db = self.nearest(*end)
        try:
            length, nodes = nx.single_source_dijkstra(self.graph, a, b, weight="weight")
        except nx.NetworkXNoPath:
            return None
        pts = [tuple(start), *(self.pos[n] for n in nodes), tuple(end)]
        return RoadPath([(float(p[0]), float(p[1])) for p in pts], da + length + db)

    def egress(self, centre: tuple[float, float], radius: float) -> list[tuple[int, float]]:
        """(node id, bearing from the centre) of every road node outside the circle that a road
        leaving the circle reaches first, clockwise from north (ties by id; bearings to 0.001°).

        A road leaves the circle when one of its edges crosses into the outside in its direction
        of travel: from a node inside, or passing through the circle between two nodes outside
        (then both ends are ways out, on a two-way road). A one-way road into the circle is no
        way out."""
        out: dict[int, float] = {}
        for a, b in self.graph.edges():
            pb = self.pos[b]
            if math.dist(pb, centre) < radius or b in out:
                continue
            if _segment_distance(self.pos[a], pb, centre) < radius:
                out[b] = _bearing(centre, pb)
        return sorted(out.items(), key=lambda item: (item[1], item[0]))


def _segment_distance(
    a: tuple[float, float], b: tuple[float, float], p: tuple[float, float]
) -> float:
    """Distance from point p to segment ab (planar (east, north))."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0.0 else ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2
    t = min(1.0, max(0.0, t))
    return math.dist((a[0] + t * dx, a[1] + t * dy), p)


def _bearing(origin: tuple[float, float], p: tuple[float, float]) -> float:
    """Degrees clockwise from north of p seen from origin, to 0.001° in [0, 360), so that a node
    due north is at 0, not 359.99999 (points are (east, north))."""
    bearing = round(math.degrees(math.atan2(p[0] - origin[0], p[1] - origin[1])), 3) % 360.0
    return 0.0 if bearing >= 360.0 else bearing
