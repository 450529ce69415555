"""A seeded fleet scenario: N camera aircraft on a ring at an AGL altitude, point search tasks
spread over the disc inside it, a keep-in square and keep-out "hills" between them, one
AutomationRequest for every aircraft and task. The 10-aircraft CI flight (tests/sitl/
test_fleet_ten.py) and the fleet benchmark (tools/bench/fleet.py) fly these.

    python -m tools.fleet_scenario OUT_DIR [--aircraft N] [--tasks T] [--seed S]

Altitudes are AGL over the scenarios' 0 m ground, as the ten-aircraft regression scenario has
them (shared/scenarios/regressions): relative mission items must count from the ground, not from
the altitude an aircraft was started at. Point tasks with no standoff and no start-point lead
give repeated waypoints, the case that once made an aircraft circle a waypoint for ever.
"""

from __future__ import annotations

import argparse
import math
import random
from pathlib import Path

from services.messages import LmcpObject, cmasi
from tools.scenario_parts import Scenario, air_vehicle, render
from tools.task_scenario_world import loc, square

ALTITUDE_AGL = 300.0
SPEED = 22.0
REGION = 10
TASK_SEPARATION_M = 250.0  # no two tasks closer: each is its own leg
HILL_HALF_M = 150.0


def _aircraft(vid: int, n: float, e: float, heading: float) -> list[LmcpObject]:
    config, state = air_vehicle(vid, loc(n, e, ALTITUDE_AGL), heading, speed=SPEED, max_speed=30.0)
    config = config.with_changes(NominalAltitudeType=cmasi.AltitudeType.AGL)
    return [config, state]


def _task_points(rng: random.Random, count: int, radius_m: float, hills) -> list[tuple]:
    points: list[tuple[float, float]] = []
    while len(points) < count:
        r, a = radius_m * math.sqrt(rng.random()), rng.uniform(0.0, 2 * math.pi)
        p = (r * math.cos(a), r * math.sin(a))
        clear_of_hills = all(
            max(abs(p[0] - h[0]), abs(p[1] - h[1])) > HILL_HALF_M + 150.0 for h in hills
        )
        if clear_of_hills and all(math.dist(p, q) >= TASK_SEPARATION_M for q in points):
            points.append(p)
    return points


def fleet_scenario(
    aircraft: int, tasks: int, seed: int = 0, radius_m: float | None = None
) -> Scenario:
    """``aircraft`` on a ring of ``radius_m`` (default grows with the fleet so tasks keep their
    spacing), ``tasks`` point searches inside it, two keep-out hills, all drawn from ``seed``."""
    rng = random.Random(seed)
    radius_m = radius_m or 600.0 + 120.0 * math.sqrt(max(tasks, aircraft))
    messages: list[LmcpObject] = []
    for k in range(aircraft):
        a = 2 * math.pi * k / aircraft
        heading = (math.degrees(a) + 180.0) % 360.0  # towards the centre
        messages += _aircraft(k + 1, radius_m * math.cos(a), radius_m * math.sin(a), heading)
    hills = [(0.35 * radius_m, -0.35 * radius_m), (-0.4 * radius_m, 0.2 * radius_m)]
    keep_in = cmasi.KeepInZone(
        ZoneID=1,
        MaxAltitude=2000.0,
        Boundary=cmasi.Rectangle(
            CenterPoint=loc(0, 0), Width=4 * radius_m + 4000.0, Height=4 * radius_m + 4000.0
        ),
    )
    keep_out = [
        cmasi.KeepOutZone(
            ZoneID=2 + i, MaxAltitude=2000.0, Boundary=square(n, e, HILL_HALF_M, HILL_HALF_M)
        )
        for i, (n, e) in enumerate(hills)
    ]
    region = cmasi.OperatingRegion(
        ID=REGION, KeepInAreas=[1], KeepOutAreas=[z.ZoneID for z in keep_out]
    )
    messages += [keep_in, *keep_out, region]
    task_ids = []
    for i, (n, e) in enumerate(_task_points(rng, tasks, 0.8 * radius_m, hills)):
        task_ids.append(i + 1)
        messages.append(
            cmasi.PointSearchTask(TaskID=i + 1, SearchLocation=loc(n, e), StandoffDistance=0.0)
        )
    messages.append(
        cmasi.AutomationRequest(
            EntityList=list(range(1, aircraft + 1)),
            TaskList=task_ids,
            OperatingRegion=REGION,
            RedoAllTasks=False,
        )
    )
    return Scenario(
        f"fleet_{aircraft}x{tasks}_s{seed}",
        f"{aircraft} aircraft, {tasks} point searches, seed {seed}.",
        messages,
    )


def write_fleet_scenario(out_dir: Path, aircraft: int, tasks: int, seed: int = 0) -> Path:
    """Write the scenario under out_dir; returns its cfg. The start-point lead is 0 m, as in
    the regression scenario."""
    scenario = fleet_scenario(aircraft, tasks, seed)
    cfg = None
    for rel, text in render([scenario]).items():
        path = Path(out_dir) / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.name.startswith("cfg_"):
            text = text.replace(
                'AssignmentStartPointLead_m="50.0"', 'AssignmentStartPointLead_m="0"'
            )
            cfg = path
        path.write_text(text)
    assert cfg is not None
    return cfg


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tools.fleet_scenario", description=__doc__)
    p.add_argument("out", type=Path)
    p.add_argument("--aircraft", type=int, default=10)
    p.add_argument("--tasks", type=int, default=20)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    print(write_fleet_scenario(args.out, args.aircraft, args.tasks, args.seed))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
