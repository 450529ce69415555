"""Route planning benchmark: graph build, cost-only query rate, optimality, cost matrix on the bus.

Run: tools/run python tools/bench/routing.py [--seed N]
Prints each figure with its target and the ratio measured in this one run (targets from issue 3).
"""

from __future__ import annotations

import argparse
import time

import networkx as nx
import numpy as np
import shapely
from shapely.geometry import Polygon, box

from services.bus import Bus
from services.clock import Clock
from services.context import ScenarioContext
from services.geometry.frame import LocalFrame
from services.geometry.visibility import Route, VisibilityMap
from services.messages import cmasi, uxtask
from services.routing.aggregator import RouteAggregatorService
from services.routing.visibility_planner import RoutePlannerVisibilityService
from services.service import Service

SIZE = 20_000.0  # m, side of the keep-in square
FRAME = LocalFrame(45.0, -120.0)


def keep_outs(rng: np.random.Generator, count: int = 30, sides: int = 10) -> list[Polygon]:
    """``count`` disjoint star-shaped polygons of ``sides`` vertices, 300-900 m across."""
    polys: list[Polygon] = []
    while len(polys) < count:
        c = rng.uniform(1500, SIZE - 1500, 2)
        ang = np.sort(rng.uniform(0, 2 * np.pi, sides))
        r = rng.uniform(150, 450, sides)
        p = Polygon(np.c_[c[0] + r * np.cos(ang), c[1] + r * np.sin(ang)])
        if p.is_valid and all(p.distance(q) > 50 for q in polys):
            polys.append(p)
    return polys


def free_points(rng: np.random.Generator, vmap: VisibilityMap, n: int) -> np.ndarray:
    pts = []
    while len(pts) < n:
        p = rng.uniform(100, SIZE - 100, 2)
        if vmap.forbidden(*p) is None:
            pts.append(p)
    return np.array(pts)


def exact_lengths(keep_in: Polygon, obstacles: list[Polygon], pairs: np.ndarray) -> list[float]:
    """Reference: shortest path on the full visibility graph of every zone vertex (no clearance,
    no pruning), with networkx."""
    free = keep_in.difference(shapely.unary_union(obstacles))
    test = free.buffer(1e-6, join_style="mitre")
    shapely.prepare(test)
    verts = [np.asarray(r.coords)[:-1] for r in (free.exterior, *free.interiors)]
    base = np.concatenate(verts)
    out = []
    g0 = nx.Graph()
    i, j = np.triu_indices(len(base), k=1)
    lines = shapely.linestrings(np.stack([base[i], base[j]], axis=1))
    ok = shapely.covers(test, lines)
    w = np.hypot(*(base[i] - base[j]).T)
    g0.add_weighted_edges_from(zip(i[ok].tolist(), j[ok].tolist(), w[ok].tolist(), strict=True))
    for s, e in pairs:
        g = g0.copy()
        pts = np.vstack([base, s, e])
        si, ei = len(base), len(base) + 1
        for k, p in ((si, s), (ei, e)):
            others = np.arange(len(pts))
            others = others[others != k]
            segs = shapely.linestrings(
                np.stack([np.broadcast_to(p, (len(others), 2)), pts[others]], 1)
            )
            vis = shapely.covers(test, segs)
            d = np.hypot(*(pts[others] - p).T)
            g.add_weighted_edges_from(
                (k, int(o), float(dd)) for o, dd, v in zip(others, d, vis, strict=True) if v
            )
        out.append(nx.shortest_path_length(g, si, ei, weight="weight"))
    return out


def loc(x: float, y: float) -> cmasi.Location3D:
    lat, lon = FRAME.to_latlon(y, x)
    return cmasi.Location3D(Latitude=lat, Longitude=lon, Altitude=500.0)


def polygon_zone(cls, zid: int, poly: Polygon):
    pts = [loc(x, y) for x, y in list(poly.exterior.coords)[:-1]]
    return cls(ZoneID=zid, Boundary=cmasi.Polygon(BoundaryPoints=pts))


def matrix_on_bus(
    rng: np.random.Generator, obstacles: list[Polygon], vmap: VisibilityMap
) -> tuple[float, int, int]:
    """Seconds from UniqueAutomationRequest to AssignmentCostMatrix, 4 vehicles x 12 tasks x 2."""
    bus = Bus(Clock())
    ctx = ScenarioContext(frame=FRAME)
    bus.add(RouteAggregatorService(ctx))
    planner = RoutePlannerVisibilityService(ctx)
    planner.configure()
    bus.add(planner)
    got: list[uxtask.AssignmentCostMatrix] = []

    class Sink(Service):
        TYPE_NAME = "Sink"

        def start(self) -> None:
            self.on(uxtask.AssignmentCostMatrix, got.append)

    bus.add(Sink(ctx))
    msgs = [polygon_zone(cmasi.KeepInZone, 1, box(0, 0, SIZE, SIZE))]
    msgs += [polygon_zone(cmasi.KeepOutZone, 10 + k, p) for k, p in enumerate(obstacles)]
    msgs.append(
        cmasi.OperatingRegion(
            ID=5, KeepInAreas=[1], KeepOutAreas=[10 + k for k in range(len(obstacles))]
        )
    )
    starts = free_points(rng, vmap, 4)
    for v in range(4):
        msgs.append(
            cmasi.AirVehicleConfiguration(
                ID=v + 1,
                NominalSpeed=22.0,
                NominalFlightProfile=cmasi.FlightProfile(MaxBankAngle=20.0),
            )
        )
        msgs.append(cmasi.AirVehicleState(ID=v + 1, Location=loc(*starts[v])))
    for m in msgs:
        bus.publish(m, sender="bench")
    bus.run_until_idle()
    ends = free_points(rng, vmap, 24)
    options = []
    for t in range(12):
        opts = [
            uxtask.TaskOption(
                TaskID=t + 1,
                OptionID=10 + o,
                StartLocation=loc(*ends[2 * t + o]),
                EndLocation=loc(*ends[2 * t + 1 - o]),
            )
            for o in range(2)
        ]
        options.append(
            uxtask.TaskPlanOptions(CorrespondingAutomationRequestID=1, TaskID=t + 1, Options=opts)
        )
    request = uxtask.UniqueAutomationRequest(
        RequestID=1,
        OriginalRequest=cmasi.AutomationRequest(
            EntityList=[1, 2, 3, 4], TaskList=list(range(1, 13)), OperatingRegion=5
        ),
    )
    t0 = time.perf_counter()
    bus.publish(request, sender="bench")
    for o in options:
        bus.publish(o, sender="bench")
    bus.run_until_idle()
    dt = time.perf_counter() - t0
    assert len(got) == 1 and bus.faults == [], "the cost matrix did not arrive"
    matrix = got[0]
    return dt, len(matrix.CostMatrix), sum(c.TimeToGo < 0 for c in matrix.CostMatrix)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=7)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    obstacles = keep_outs(rng)
    keep_in = box(0, 0, SIZE, SIZE)
    nverts = sum(len(p.exterior.coords) - 1 for p in obstacles)
    VisibilityMap([keep_in], obstacles[:2])  # warm up imports and shapely
    t0 = time.perf_counter()
    vmap = VisibilityMap([keep_in], obstacles, clearance=1.0)
    build = time.perf_counter() - t0
    print(
        f"graph build: {len(obstacles)} keep-outs, {nverts} vertices -> "
        f"{len(vmap.nodes.xy)} nodes, {vmap.edge_count} edges: "
        f"{build:.3f} s (target < 0.2 s, ratio {build / 0.2:.2f})"
    )

    pairs = free_points(rng, vmap, 4000).reshape(2000, 2, 2)
    times = []
    for _ in range(5):  # fresh caches each round; the best round is the machine's figure
        vmap = VisibilityMap([keep_in], obstacles, clearance=1.0)
        t0 = time.perf_counter()
        lengths = [vmap.length(tuple(a), tuple(b)) for a, b in pairs]
        times.append(time.perf_counter() - t0)
    q, med = min(times), sorted(times)[len(times) // 2]
    print(
        f"2000 cost-only queries: best of 5 {q:.3f} s ({2000 / q:.0f} queries/s), median "
        f"{med:.3f} s, {sum(x < 0 for x in lengths)} unreachable "
        f"(target < 0.5 s, ratio {q / 0.5:.2f})"
    )

    sample = pairs[:60]
    ours = [vmap.route(tuple(a), tuple(b)) for a, b in sample]
    exact = exact_lengths(keep_in, obstacles, sample)
    ratios = [
        r.length / e for r, e in zip(ours, exact, strict=True) if isinstance(r, Route) and e > 0
    ]
    print(
        f"path length vs exact full visibility graph ({len(ratios)} legs): "
        f"max ratio {max(ratios):.5f}, mean {np.mean(ratios):.5f} (target <= 1.01)"
    )

    dt, n, bad = matrix_on_bus(rng, obstacles, vmap)
    print(
        f"cost matrix 4 vehicles x 12 tasks x 2 options on the bus: {n} legs, {bad} unreachable, "
        f"{dt:.3f} s from request to matrix (target < 0.5 s, ratio {dt / 0.5:.2f})"
    )


if __name__ == "__main__":
    main()
