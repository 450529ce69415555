"""Benchmark: 2, 5, 10 and 20 aircraft flown by one `gcs fly` on this machine (issue #17). For
each fleet a seeded scenario (tools.fleet_scenario: twice as many point searches as aircraft) is
flown at rising speed-ups; per flight it prints whether every task completed, the pace the sims
kept (vehicle seconds per wall second over the speed-up, from the samples the station got: 1.00
= the speed-up held), telemetry -> EntityState latency (mean, p95, in scenario ms: the station's
clock may lead the newest sample by 0.5 wall s, gcs.vehicle_pace, so a lagging sim shows here),
and CPU per aircraft (the flight's processes' user + system time / aircraft / wall, from
os.wait4). Then, per fleet, the highest speed-up with every task complete and the pace held.
No assertions. Run: tools/run python tools/bench/fleet.py [--quick] [--seed S]"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

_ROOT = Path(__file__).resolve().parent.parent.parent
sys.path[:0] = [str(_ROOT)]

FLEETS = (2, 5, 10, 20)
SPEEDUPS = (5, 10, 20, 40, 80)
HELD_PACE = 0.9  # the sims' clock kept at least this share of the station's


def _percentile(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(q * len(xs)))]


def fly_one(cfg: str, speedup: float, timeout_s: float) -> dict:
    """Fly one scenario in this process (the worker's side); the figures as a dict."""
    from gcs.fly_command import fly_scenario
    from gcs.station import Station
    from services.scenario import load_scenario

    samples: list[tuple[float, int]] = []  # (wall s, vehicle ms): how fast the sims' clocks ran
    seen = Station._state

    def spy(self, state) -> None:
        samples.append((time.monotonic(), state.Time))
        seen(self, state)

    Station._state = spy  # a bench's instrument: the station itself keeps no wall times
    station, ok = fly_scenario(load_scenario(cfg), speedup=speedup, timeout_s=timeout_s, quiet=True)
    (w0, t0), (w1, t1) = samples[len(samples) // 20], samples[-1]  # past the first samples
    latencies = [x for rec in station.vehicles.values() for x in rec.latency_ms]
    sim_ms = [
        link.last_state.Time
        for link in station.fleet.vehicles.values()
        if getattr(link, "last_state", None) is not None
    ]
    p = station.progress
    return {
        "ok": ok,
        "assigned": len(p.assigned),
        "done": sum(1 for t in p.assigned if p.done(t)),
        "station_ms": station.clock.now_ms(),
        "sim_ms": max(sim_ms, default=0),
        "pace": (t1 - t0) / 1000.0 / (w1 - w0) / speedup if w1 > w0 else 0.0,
        "latency_mean": sum(latencies) / len(latencies) if latencies else None,
        "latency_p95": _percentile(latencies, 0.95) if latencies else None,
    }


def _flight(cfg: Path, aircraft: int, speedup: float) -> dict:
    """One flight in a worker process; its wall time and CPU (with the sims' child) added."""
    timeout_s = 30.0 + 1500.0 / speedup
    cmd = [sys.executable, __file__, "--one", str(cfg), str(speedup), str(timeout_s)]
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, cwd=_ROOT, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    out = proc.stdout.read()
    _, status, usage = os.wait4(proc.pid, 0)  # the worker and the sim child it waited for
    proc.returncode = os.waitstatus_to_exitcode(status)
    wall = time.monotonic() - t0
    row = json.loads(out.decode().strip().splitlines()[-1])
    row["wall_s"] = wall
    row["cpu_per_aircraft"] = (usage.ru_utime + usage.ru_stime) / aircraft / wall
    return row


def _ms(x: float | None) -> str:
    return "-" if x is None else f"{x:.0f}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="2 and 10 aircraft at 20x and 40x")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--one", nargs=3, metavar=("CFG", "SPEEDUP", "TIMEOUT"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one:
        cfg, speedup, timeout_s = args.one
        print(json.dumps(fly_one(cfg, float(speedup), float(timeout_s))), flush=True)
        return 0
    from tools.fleet_scenario import write_fleet_scenario

    fleets, speedups = ((2, 10), (20, 40)) if args.quick else (FLEETS, SPEEDUPS)
    print(f"{os.cpu_count()} cores; seed {args.seed}; tasks = 2 x aircraft")
    print(
        f"{'aircraft':>8} {'speedup':>7} {'tasks':>7} {'ended':>6} {'pace':>5} {'wall s':>7} "
        f"{'lat mean':>8} {'lat p95':>8} {'cpu/aircraft':>12}"
    )
    best: dict[int, float | None] = {}
    with tempfile.TemporaryDirectory(prefix="bench-fleet-") as tmp:
        for n in fleets:
            cfg = write_fleet_scenario(Path(tmp), n, 2 * n, args.seed)
            best[n] = None
            for x in speedups:
                r = _flight(cfg, n, x)
                held = r["ok"] and r["done"] == r["assigned"] and r["pace"] >= HELD_PACE
                print(
                    f"{n:>8} {x:>6g}x {r['done']:>3}/{r['assigned']:<3} "
                    f"{'self' if r['ok'] else 'TIME':>6} {r['pace']:>5.2f} {r['wall_s']:>7.1f} "
                    f"{_ms(r['latency_mean']):>8} {_ms(r['latency_p95']):>8} "
                    f"{100 * r['cpu_per_aircraft']:>11.1f}%",
                    flush=True,
                )
                if not held:
                    break  # a higher speed-up holds no better
                best[n] = x
    print("highest speed-up held (every task complete, sims' pace >= 0.9):")
    for n, x in best.items():
        print(f"  {n:>2} aircraft: " + (f"{x:g}x" if x else f"below {speedups[0]}x"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
