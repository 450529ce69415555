"""Seeded random OpenUxAS scenarios for the scale benchmark (tools/bench/scale.py, issue #15).

    tools/run python -m tools.bench.scale_world FAMILY SEED OUT_DIR

A scenario is N camera aircraft, a keep-in square, K keep-out polygons, an OperatingRegion and
point (16 approach headings), line (a 2-4 point polyline) and area (a small polygon) search
tasks, with one AutomationRequest naming every vehicle and task. It is written as a cfg plus
MessagesToSend through the project's own scenario writer (tools/scenario_parts.py), so the files
are exactly what OpenUxAS reads. Positions are local metres (north, east) about the origin of
tools/task_scenario_world.py; the same (family, seed) always gives the same files.
"""

from __future__ import annotations

import math
import random
import sys
from dataclasses import dataclass
from pathlib import Path

from shapely.geometry import LineString, Point
from shapely.geometry import Polygon as ShapelyPolygon
from shapely.ops import unary_union

from services.messages import LmcpObject, cmasi
from tools.scenario_parts import Scenario, render
from tools.task_scenario_world import REGION, aircraft, loc, request

KEEP_IN = 1
TASK_MARGIN_M = 400.0  # tasks (and the offset track a camera flies beside a line) clear keep-outs
VEHICLE_MARGIN_M = 300.0
EDGE_MARGIN_M = 1500.0  # tasks and vehicles stay this far inside the keep-in square


@dataclass(frozen=True)
class Family:
    """One instance family: vehicles, tasks by kind, the square's side and its keep-outs."""

    key: str
    vehicles: int
    points: int
    lines: int
    areas: int
    square_m: float
    keep_outs: int

    @property
    def tasks(self) -> int:
        return self.points + self.lines + self.areas

    def describe(self) -> str:
        kinds = [f"{n} {w}" for n, w in ((self.points, "points"), (self.lines, "lines"))]
        kinds.append(f"{self.areas} areas")
        what = ", ".join(k for k in kinds if not k.startswith("0 "))
        return (
            f"{self.key}: {self.vehicles} vehicles x {self.tasks} tasks ({what}), "
            f"{self.square_m / 1000:g} km square, {self.keep_outs} keep-outs"
        )


FAMILIES: dict[str, Family] = {
    f.key: f
    for f in (
        Family("2x16p", 2, 16, 0, 0, 10_000.0, 3),
        Family("2x32p", 2, 32, 0, 0, 15_000.0, 4),
        Family("2x32l", 2, 0, 32, 0, 15_000.0, 4),
        Family("2x72l", 2, 0, 72, 0, 20_000.0, 4),
        Family("8x16p", 8, 16, 0, 0, 15_000.0, 4),
        Family("4x32m", 4, 19, 8, 5, 20_000.0, 6),
        Family("20x200m", 20, 120, 50, 30, 40_000.0, 10),
    )
}
TINY = Family("2x4p", 2, 4, 0, 0, 8_000.0, 2)  # the unit test's family, not in the benchmark
ALL_FAMILIES: dict[str, Family] = {**FAMILIES, TINY.key: TINY}


def _star(rng: random.Random, n: float, e: float, r_min: float, r_max: float) -> list:
    """A simple polygon: 5-8 corners at increasing bearings about (n, e), random radii."""
    k = rng.randint(5, 8)
    bearings = sorted(rng.uniform(0.0, 2 * math.pi) for _ in range(k))
    return [
        (n + r * math.cos(b), e + r * math.sin(b))
        for b, r in ((b, rng.uniform(r_min, r_max)) for b in bearings)
    ]


def _polygon(corners: list[tuple[float, float]]) -> cmasi.Polygon:
    return cmasi.Polygon(BoundaryPoints=[loc(n, e) for n, e in corners])


class _Layout:
    """Random placement in the square, away from the keep-outs drawn so far; shapes are in
    (north, east) metres."""

    def __init__(self, family: Family, seed: int):
        self.f = family
        self.rng = random.Random(f"{family.key}/{seed}")
        self.half = family.square_m / 2.0
        self.keep_outs: list[list[tuple[float, float]]] = []
        self._blocked = ShapelyPolygon()

    def spot(self, margin: float = 0.0) -> tuple[float, float]:
        lim = self.half - EDGE_MARGIN_M - margin
        return self.rng.uniform(-lim, lim), self.rng.uniform(-lim, lim)

    def clear(self, geom, margin: float) -> bool:
        lim = self.half - EDGE_MARGIN_M
        x0, y0, x1, y1 = geom.bounds
        inside = -lim <= x0 and x1 <= lim and -lim <= y0 and y1 <= lim
        return inside and (self._blocked.is_empty or geom.distance(self._blocked) > margin)

    def draw_keep_outs(self) -> None:
        r_max = self.f.square_m * 0.06
        while len(self.keep_outs) < self.f.keep_outs:
            n, e = self.spot(r_max)
            corners = _star(self.rng, n, e, 0.4 * r_max, r_max)
            shape = ShapelyPolygon(corners)
            if shape.is_valid and self.clear(shape, 2 * TASK_MARGIN_M):
                self.keep_outs.append(corners)
                self._blocked = unary_union([self._blocked, shape])

    def place(self, make, margin: float):
        """The first of ``make()``'s random shapes that is clear of every keep-out by margin."""
        for _ in range(10_000):
            geom, value = make()
            if self.clear(geom, margin):
                return value
        raise RuntimeError(f"{self.f.key}: no clear spot after 10000 tries")

    def point(self, margin: float) -> tuple[float, float]:
        def make():
            p = self.spot()
            return Point(p), p

        return self.place(make, margin)

    def polyline(self) -> list[tuple[float, float]]:
        def make():
            pts = [self.spot()]
            heading = self.rng.uniform(0.0, 2 * math.pi)
            for _ in range(self.rng.randint(1, 3)):
                heading += self.rng.uniform(-1.0, 1.0)
                d = self.rng.uniform(300.0, 1500.0)
                n, e = pts[-1]
                pts.append((n + d * math.cos(heading), e + d * math.sin(heading)))
            return LineString(pts), pts

        return self.place(make, TASK_MARGIN_M)

    def area(self) -> list[tuple[float, float]]:
        def make():
            corners = _star(self.rng, *self.spot(), 200.0, 500.0)
            return ShapelyPolygon(corners), corners

        return self.place(make, TASK_MARGIN_M)


def scenario(family: Family, seed: int) -> Scenario:
    """The scenario of one family and seed: vehicles 1..N, keep-in 1, keep-outs 2.., tasks 1..T
    (points, then lines, then areas), region 100, one AutomationRequest."""
    lay = _Layout(family, seed)
    lay.draw_keep_outs()
    msgs: list[LmcpObject] = []
    for vid in range(1, family.vehicles + 1):
        n, e = lay.point(VEHICLE_MARGIN_M)
        msgs += aircraft(vid, n, e, round(lay.rng.uniform(0.0, 360.0), 1))
    msgs.append(
        cmasi.KeepInZone(
            ZoneID=KEEP_IN,
            Label="square",
            MaxAltitude=2000.0,
            Boundary=cmasi.Rectangle(
                CenterPoint=loc(0, 0), Width=family.square_m, Height=family.square_m
            ),
        )
    )
    zones = list(range(KEEP_IN + 1, KEEP_IN + 1 + family.keep_outs))
    for zid, corners in zip(zones, lay.keep_outs, strict=True):
        msgs.append(
            cmasi.KeepOutZone(
                ZoneID=zid, Label=f"ko{zid}", MaxAltitude=2000.0, Boundary=_polygon(corners)
            )
        )
    msgs.append(cmasi.OperatingRegion(ID=REGION, KeepInAreas=[KEEP_IN], KeepOutAreas=zones))
    tid = 0
    for _ in range(family.points):
        tid += 1
        n, e = lay.point(TASK_MARGIN_M)
        msgs.append(
            cmasi.PointSearchTask(
                TaskID=tid, Label=f"p{tid}", SearchLocation=loc(n, e), StandoffDistance=0.0
            )
        )
    for _ in range(family.lines):
        tid += 1
        pts = lay.polyline()
        msgs.append(
            cmasi.LineSearchTask(TaskID=tid, Label=f"l{tid}", PointList=[loc(a, b) for a, b in pts])
        )
    for _ in range(family.areas):
        tid += 1
        msgs.append(
            cmasi.AreaSearchTask(TaskID=tid, Label=f"a{tid}", SearchArea=_polygon(lay.area()))
        )
    msgs.append(request(list(range(1, family.vehicles + 1)), list(range(1, tid + 1))))
    name = f"scale_{family.key}_s{seed}"
    return Scenario(name, f"Scale benchmark scenario: {family.describe()}, seed {seed}.", msgs)


def write(family: Family, seed: int, out: Path) -> Path:
    """Write the scenario's files below ``out``; returns the cfg's path."""
    s = scenario(family, seed)
    for rel, text in render([s]).items():
        path = out / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return out / s.name / f"cfg_{s.name}.xml"


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 3 or args[0] not in ALL_FAMILIES:
        print(f"usage: scale_world FAMILY SEED OUT_DIR; families: {', '.join(ALL_FAMILIES)}")
        return 2
    print(write(ALL_FAMILIES[args[0]], int(args[1]), Path(args[2])))
    return 0


if __name__ == "__main__":
    sys.exit(main())
