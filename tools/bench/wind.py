"""Wind benchmark (#14 item 7): 05_AssignTasks flown by its two simulated aircraft through the
whole gcs, in calm air and in a steady wind of 5 and 10 m/s, all in one run.

    tools/run python -m tools.bench.wind [--from-deg 0] [--speeds 0,5,10] [--speedup 150]

For each wind speed: whether every task completed, the scenario time at which the last one did,
and the cross-track error on straight legs (mean and max), with their ratios against calm air;
then, for a ground start at the same wind speeds (tools/bench/takeoff.py), the time from arming
to the first plan waypoint, the take-off roll, the touchdown sink rate and where it stopped.
The cross-track error is measured from the telemetry track the gcs recorded (GLOBAL_POSITION_INT)
against the uploaded waypoints: each leg is followed in flight order (the next one begins once
the track has passed the end of the current one, as the autopilot switches) and only its
straight part counts, from SETTLE_M after its start (the turn onto it and the capture) to END_M
before its end. Nothing here is asserted by tests; tests/sitl/test_wind.py uses the same
measurement with a bound.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from tools.bench.fly import fly_assign  # noqa: E402
from tools.bench.takeoff import ground_start_figures, print_figures  # noqa: E402

#: The straight part of a leg starts this far along it: a 180-degree turn at the 20-degree bank
#: limit has a radius of ~135 m in calm air and ~290 m flying downwind in 10 m/s (radius goes
#: with ground speed squared), and L1 then captures the line within about one L1 distance.
SETTLE_M = 600.0
#: ...and ends this far before its end, where the turn for the next leg may start.
END_M = 150.0
#: The autopilot's acceptance radius (WP_RADIUS): a leg is done once the track is this close to
#: its end along the leg.
ACCEPT_M = 30.0

Vec = tuple[float, float]


@dataclass
class WindRun:
    """One flight's figures."""

    speed: float
    ok: bool
    tasks_done_s: float  # scenario seconds to the last task complete (nan if not all)
    xt_mean: float
    xt_max: float
    samples: int
    wall_s: float


def _dedupe(points: list[Vec]) -> list[Vec]:
    out: list[Vec] = []
    for p in points:
        if not out or math.dist(out[-1], p) > 1.0:
            out.append(p)
    return out


def leg_errors(waypoints: list[Vec], track: list[Vec]) -> list[float]:
    """|cross-track| (m) of every track point on the straight part of a leg, legs followed in
    flight order; nothing until the track first comes within reach of the first waypoint."""
    wps = _dedupe(waypoints)
    errors: list[float] = []
    if len(wps) < 2:
        return errors
    k, started = 0, False
    for p in track:
        if not started:
            started = math.dist(p, wps[0]) < 5 * ACCEPT_M
            continue
        while k + 1 < len(wps):
            a, b = wps[k], wps[k + 1]
            length = math.dist(a, b)
            un, ue = (b[0] - a[0]) / length, (b[1] - a[1]) / length
            rn, re = p[0] - a[0], p[1] - a[1]
            along = un * rn + ue * re
            if along >= length - ACCEPT_M:
                k += 1
                continue
            if SETTLE_M <= along <= length - END_M:
                errors.append(abs(un * re - ue * rn))
            break
    return errors


def station_errors(station) -> list[float]:
    """leg_errors over every vehicle of a flown station, against its last MissionCommand."""
    frame = station.scenario.context.frame
    plans = {}
    for response in station.record.plan_json(station.run)["AutomationResponses"]:
        for cmd in response["MissionCommandList"]:
            plans[cmd["VehicleID"]] = [
                frame.to_ne(w["Latitude"], w["Longitude"]) for w in cmd["WaypointList"]
            ]
    errors: list[float] = []
    for vid, rec in station.vehicles.items():
        track = [frame.to_ne(lat, lon) for _, lat, lon, _ in rec.track]
        errors += leg_errors(plans.get(vid, []), track)
    return errors


def one(speed: float, from_deg: float, speedup: float, timeout_s: float) -> WindRun:
    """Fly 05 once in a steady wind from from_deg at speed m/s."""
    station, ok, wall = fly_assign(speedup, timeout_s, wind=(from_deg, speed))
    errors = station_errors(station)
    done = station.progress.completed
    last = max(done.values()) / 1000.0 if ok and done else math.nan
    return WindRun(
        speed,
        ok,
        last,
        statistics.fmean(errors) if errors else math.nan,
        max(errors) if errors else math.nan,
        len(errors),
        wall,
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--from-deg", type=float, default=0.0, help="wind from (default 0: north)")
    ap.add_argument("--speeds", default="0,5,10", help="wind speeds, m/s (first = reference)")
    ap.add_argument("--speedup", type=float, default=150.0)
    ap.add_argument("--timeout", type=float, default=400.0, help="wall seconds per flight")
    args = ap.parse_args(argv)
    runs = [
        one(float(s), args.from_deg, args.speedup, args.timeout) for s in args.speeds.split(",")
    ]
    ref = runs[0]
    print(
        f"05_AssignTasks, wind from {args.from_deg:g} deg, speed-up {args.speedup:g}; "
        f"straight legs from {SETTLE_M:g} m after their start to {END_M:g} m before their end"
    )
    print(
        f"{'wind m/s':>8} {'done':>5} {'tasks s':>8} {'xt mean m':>9} {'xt max m':>9} "
        f"{'samples':>7} {'x time':>6} {'x mean':>6} {'x max':>6} {'wall s':>6}"
    )
    for r in runs:
        print(
            f"{r.speed:>8g} {'yes' if r.ok else 'NO':>5} {r.tasks_done_s:>8.0f} "
            f"{r.xt_mean:>9.2f} {r.xt_max:>9.2f} {r.samples:>7} "
            f"{r.tasks_done_s / ref.tasks_done_s:>6.2f} {r.xt_mean / ref.xt_mean:>6.2f} "
            f"{r.xt_max / ref.xt_max:>6.2f} {r.wall_s:>6.0f}"
        )
    print(
        f"\nground start (take-off roll, plan, landing at the launch point), wind from "
        f"{args.from_deg:g} deg, both autopilots:"
    )
    print_figures(
        [
            ground_start_figures(autopilot, (args.from_deg, float(s)))
            for autopilot in ("ardupilot", "px4")
            for s in args.speeds.split(",")
        ]
    )
    return 0 if all(r.ok for r in runs) else 1


if __name__ == "__main__":
    sys.exit(main())
