"""Flight benchmark: 05_AssignTasks flown by two simulated aircraft through the whole gcs.

    tools/run python tools/bench/fly.py [--speedups 100,150,200,300] [--timeout S]

For each speed-up, in one run: wall seconds until every task is complete (or that it did not
complete), the sim-time/wall-time ratio achieved, and the telemetry → EntityState latency on the
bus (scenario ms between a sample's own time and the moment its AirVehicleState is published),
and the MAVLink messages per wall second the gcs read from each vehicle (the station paces the
streams at a speed-up, see gcs.stream_pacing).
The highest speed-up that still completes is reported last. Nothing here is asserted by tests.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from gcs.fly_command import fly_scenario  # noqa: E402
from gcs.station import Station  # noqa: E402
from services.scenario import load_scenario  # noqa: E402

ASSIGN = ROOT.parent / "shared/scenarios/openuxas/05_AssignTasks/AssignTasks_cfg.xml"


def fly_assign(speedup: float, timeout_s: float, **options) -> tuple[Station, bool, float]:
    """Fly 05 once, quietly, with more fly_scenario ``options``: (station, all done, wall s)."""
    t0 = time.perf_counter()
    station, ok = fly_scenario(
        load_scenario(ASSIGN), speedup=speedup, timeout_s=timeout_s, quiet=True, **options
    )
    return station, ok, time.perf_counter() - t0


def one(
    speedup: float, timeout_s: float, signing_key: bytes | None = None
) -> tuple[bool, float, float, list[int], float]:
    """Fly 05 once: (all tasks done, wall s, sim s, sorted telemetry latencies in ms, messages
    read per wall second per vehicle)."""
    station, ok, wall = fly_assign(speedup, timeout_s, signing_key=signing_key)
    sim_s = station.clock.now_ms() / 1000.0
    latency = sorted(x for rec in station.vehicles.values() for x in rec.latency_ms[10:])
    links = list(station.fleet.vehicles.values()) if station.fleet else []
    rate = sum(v.messages for v in links) / wall / max(len(links), 1)
    return ok, wall, sim_s, latency, rate


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speedups", default="100,150,200,300")
    ap.add_argument("--timeout", type=float, default=400.0, help="wall seconds per flight")
    args = ap.parse_args(argv)
    best = None
    print(
        f"{'speed-up':>8} {'done':>5} {'wall s':>7} {'sim s':>7} {'sim/wall':>8} "
        f"{'lat mean':>8} {'lat p95':>8} {'lat max':>8} {'msg/s':>6}  (latency: scenario ms)"
    )
    for x in (float(v) for v in args.speedups.split(",")):
        ok, wall, sim_s, lat, rate = one(x, args.timeout)
        mean = statistics.fmean(lat) if lat else float("nan")
        p95 = lat[int(0.95 * (len(lat) - 1))] if lat else float("nan")
        print(
            f"{x:>8g} {'yes' if ok else 'NO':>5} {wall:>7.1f} {sim_s:>7.0f} {sim_s / wall:>8.1f} "
            f"{mean:>8.0f} {p95:>8.0f} {max(lat, default=0):>8} {rate:>6.0f}",
            flush=True,
        )
        if ok:
            best = (x, wall, sim_s / wall)
    if best:
        print(
            f"highest speed-up that completes: {best[0]:g}x — all tasks in {best[1]:.1f} s wall, "
            f"sim/wall {best[2]:.1f}"
        )
    else:
        print("no speed-up completed the scenario")
    return 0


if __name__ == "__main__":
    sys.exit(main())
