"""Benchmark of the simulated aircraft; prints measured figures (no assertions):
  1. one aircraft, MAVLink telemetry on, unpaced: sim seconds per wall second;
  2. ten aircraft in one process, unpaced: real-time factor of each;
  3. straight-leg cross-track error of a square mission after settling (mean, max);
  4. the airspeed range the default airframe holds in level flight.
Run: tools/run python tools/bench/sim.py [--quick]"""

from __future__ import annotations

import argparse
import math
import socket
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

# Run as a script, this file's folder comes first on sys.path and "sim" would be this file.
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]
sys.path.insert(0, str(_HERE.parent.parent))

import vehicles  # noqa: E402
from sim import items as it  # noqa: E402
from sim.modes import FlightMode  # noqa: E402
from sim.runner import SimRunner  # noqa: E402
from sim.vehicle import SimVehicle  # noqa: E402


def _sink() -> socket.socket:
    """A bound UDP socket standing in for the ground station (never read: telemetry is sent)."""
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    return s


def _spec(i: int, lat: float = 25.1855, lon: float = -80.861) -> vehicles.VehicleSpec:
    init = vehicles.InitialState(lat_deg=lat + 0.02 * i, lon_deg=lon, alt_m=300.0)
    return replace(vehicles.default_spec(i + 1), initial=init)


def _square(v: SimVehicle, side: float) -> list[it.Item]:
    out = [v.home_item()] if v.dialect.home_at_zero else []  # ArduPilot: item 0 is home
    for seq, (n, e) in enumerate([(side, 0), (side, side), (0, side), (0, 0)] * 3, len(out)):
        lat, lon = v.frame.to_latlon(n, e)
        out.append(
            it.Item(
                seq, 6, 16, 0, 1, 0, 30, 0, math.nan, round(lat * 1e7), round(lon * 1e7), 0.0, 0
            )
        )
    return out


def speed(n_aircraft: int, sim_seconds: float) -> float:
    """Real-time factor per aircraft with n aircraft in one process, unpaced, flying squares."""
    sink = _sink()
    runner = SimRunner(
        [_spec(i) for i in range(n_aircraft)], gcs_port=sink.getsockname()[1], speedup=0.0
    )
    for v in runner.vehicles:
        v.autopilot.set_mission(_square(v, 2000))
        v.autopilot.set_mode(FlightMode.AUTO)
    runner.run_until(duration=sim_seconds)
    factor = runner.sim_time / runner.wall_time
    sent = sum(v.link.stats.tx_messages for v in runner.vehicles)
    runner.close()
    sink.close()
    print(
        f"  {n_aircraft:2d} aircraft: {factor:7.1f}x real time each "
        f"({runner.sim_time:.0f} sim-s in {runner.wall_time:.2f} wall-s, {sent} msgs sent)"
    )
    return factor


def crosstrack(sim_seconds: float) -> tuple[float, float]:
    """Mean and max |cross-track| on straight legs, > 40 s after each corner."""
    sink = _sink()
    v = SimVehicle(_spec(0), gcs_port=sink.getsockname()[1])
    v.autopilot.set_mission(_square(v, 2000))
    v.autopilot.set_mode(FlightMode.AUTO)
    errors: list[float] = []
    seq, since = -1, 0.0
    while v.sim_time < sim_seconds:
        v.step()
        ap = v.autopilot
        if ap.current != seq:
            seq, since = ap.current, v.sim_time
        if seq >= 1 and v.sim_time - since > 40.0 and not ap.complete:
            errors.append(abs(ap.guidance.crosstrack))
    v.close()
    sink.close()
    mean, worst = statistics.fmean(errors), max(errors)
    print(
        f"  cross-track after settling: mean {mean:.2f} m, max {worst:.2f} m "
        f"({len(errors)} samples at 30 Hz)"
    )
    return mean, worst


def speed_range(commands: list[float]) -> None:
    """Level flight at each airspeed command: does the airframe hold it?"""
    sink = _sink()
    print("  cmd m/s   mean m/s  alt err m  throttle  pitch deg  holds")
    for cmd in commands:
        base = _spec(0)
        spec = replace(base, min_speed_mps=10.0, max_speed_mps=40.0)
        v = SimVehicle(spec, gcs_port=sink.getsockname()[1])
        v.autopilot.change_speed(cmd)
        speeds, alts, thr, pitch = [], [], [], []
        while v.sim_time < 150.0:
            v.step()
            s = v.fdm.state
            if v.sim_time > 90.0:
                speeds.append(s.airspeed)
                alts.append(abs(s.alt_m - 300.0))
                thr.append(s.throttle)
                pitch.append(math.degrees(s.pitch))
        v.close()
        ok = abs(statistics.fmean(speeds) - cmd) < 0.5 and max(alts) < 3.0 and max(thr) < 0.99
        print(
            f"  {cmd:7.1f}  {statistics.fmean(speeds):9.2f}  {max(alts):9.2f}  "
            f"{statistics.fmean(thr):8.2f}  {statistics.fmean(pitch):9.2f}  {'yes' if ok else 'NO'}"
        )
    sink.close()


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="shorter runs")
    args = p.parse_args()
    t = 120.0 if args.quick else 600.0
    print("1. one aircraft, telemetry on, unpaced (goal >= 100x):")
    speed(1, t)
    print("2. ten aircraft in one process, unpaced (goal >= 20x each):")
    speed(10, t / 4)
    print("3. straight legs of a 2 km square at 22 m/s (goal mean < 5 m, max < 20 m):")
    crosstrack(900.0 if not args.quick else 400.0)
    print("4. airspeed range of the default airframe (level, 20 deg max bank):")
    speed_range([17.0, 18.0, 19.0, 22.0, 26.0, 30.0, 34.0, 36.0, 38.0, 40.0])
    t0 = time.process_time()
    print(f"(cpu {t0:.1f} s)")


if __name__ == "__main__":
    main()
