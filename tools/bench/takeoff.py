"""Ground-start benchmark (#14 items 3 and 7): one simulated aircraft standing on the runway is
armed and flies [NAV_TAKEOFF to 100 m, two waypoints, an approach waypoint 1.5 km behind the
runway at 60 m, NAV_LAND at the launch point], stepped unpaced in-process. Prints, per wind:

- time from arming to the first plan waypoint (sim seconds; the item after NAV_TAKEOFF),
- take-off roll (metres from the brake release to where the wheels left the runway),
- touchdown sink rate (m/s), whether it bounced, and the stop distance from the land point,
- time from arming to the automatic disarm.

    tools/run python -m tools.bench.takeoff [--autopilot px4] [--winds 0/0,120/5,30/8]

Nothing is asserted here; tests/unit/test_sim_takeoff_landing.py and
tests/sitl/test_sim_ground_start.py bound the same figures. ground_start_figures() is the
function the wind benchmark can call."""

from __future__ import annotations

import argparse
import dataclasses
import math
import socket
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import vehicles  # noqa: E402
from sim import items as it  # noqa: E402
from sim.geo import LocalFrame  # noqa: E402
from sim.vehicle import SimVehicle  # noqa: E402

LAT, LON, RUNWAY_MSL, HEADING = 25.1855, -80.861, 5.0, 30.0
MAX_SIM_S = 2400.0


@dataclasses.dataclass
class GroundStart:
    """The figures of one ground-start flight (nan where the phase never happened)."""

    autopilot: str
    wind: tuple[float, float]  # from degrees, m/s
    arm_to_first_wp_s: float
    takeoff_roll_m: float
    touchdown_sink_mps: float
    bounced: bool
    stop_from_land_point_m: float
    arm_to_disarm_s: float
    wall_s: float


def _item(f: LocalFrame, seq: int, cmd: int, along: float, right: float, z: float, p1=0.0):
    h = math.radians(HEADING)
    n = along * math.cos(h) - right * math.sin(h)
    e = along * math.sin(h) + right * math.cos(h)
    lat, lon = f.to_latlon(n, e)
    return it.Item(
        seq, it.FRAME_GLOBAL_RELATIVE_ALT_INT, cmd, 0, 1, p1, 0.0, 0.0, 0.0,
        int(round(lat * 1e7)), int(round(lon * 1e7)), z, it.MISSION,
    )  # fmt: skip


def ground_start_figures(
    autopilot: str = "px4", wind: tuple[float, float] = (0.0, 0.0), turbulence: str = "none"
) -> GroundStart:
    """Fly one ground start (see the module docstring) and measure it."""
    spec = dataclasses.replace(
        vehicles.default_spec(9),
        autopilot=autopilot,
        on_ground=True,
        wind_from_deg=float(wind[0]),
        wind_speed_mps=float(wind[1]),
        turbulence=turbulence,
        initial=vehicles.InitialState(LAT, LON, RUNWAY_MSL, HEADING),
    )
    sink = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sink.bind(("127.0.0.1", 0))
    v = SimVehicle(spec, gcs_port=sink.getsockname()[1])
    try:
        return _fly(v, autopilot, wind)
    finally:
        v.close()
        sink.close()


def _fly(v: SimVehicle, autopilot: str, wind: tuple[float, float]) -> GroundStart:
    f = LocalFrame(LAT, LON)
    first = 1 if v.dialect.home_at_zero else 0
    plan = [
        (it.NAV_TAKEOFF, 0.0, 0.0, 100.0, 12.0),
        (it.NAV_WAYPOINT, 2000.0, 600.0, 100.0, 0.0),
        (it.NAV_WAYPOINT, 1000.0, -1500.0, 100.0, 0.0),
        (it.NAV_WAYPOINT, -1500.0, 0.0, 60.0, 0.0),
        (it.NAV_LAND, 0.0, 0.0, 0.0, 0.0),
    ]
    items = [_item(f, first + i, c, a, r, z, p1) for i, (c, a, r, z, p1) in enumerate(plan)]
    if first:
        items.insert(0, _item(f, 0, it.NAV_WAYPOINT, 0.0, 0.0, 0.0))  # home's slot
    ap = v.autopilot
    ap.set_mission(items)
    ap.armed = True
    if not v.dialect.mission_start(ap, float(first)):
        raise RuntimeError("the sim refused MISSION_START")
    wall0, t0 = time.perf_counter(), v.sim_time
    first_wp = math.nan
    while v.sim_time - t0 < MAX_SIM_S and ap.armed:
        v.step()
        if first + 1 in ap.reached and math.isnan(first_wp):
            first_wp = v.sim_time - t0
        ap.reached.clear()
    disarm = v.sim_time - t0 if not ap.armed else math.nan
    to, la = ap.runway.last_takeoff, ap.runway.last_landing
    roll = math.hypot(*to.airborne_at) if to and to.airborne_at else math.nan
    s = v.fdm.state
    stop = math.hypot(*f.to_ne(s.lat_deg, s.lon_deg)) if not ap.armed else math.nan
    sink = la.touchdown_sink if la and la.touchdown_sink is not None else math.nan
    return GroundStart(
        autopilot,
        wind,
        first_wp,
        roll,
        sink,
        bool(la and la.bounced),
        stop,
        disarm,
        time.perf_counter() - wall0,
    )


def print_figures(runs: list[GroundStart]) -> None:
    """One line per run."""
    print(
        "autopilot  wind       arm->wp1 s  roll m  sink m/s  bounced  stop m  arm->disarm s  wall s"
    )
    for r in runs:
        w = f"{r.wind[0]:.0f}/{r.wind[1]:.0f}"
        print(
            f"{r.autopilot:9}  {w:9}  {r.arm_to_first_wp_s:10.1f}  {r.takeoff_roll_m:6.0f}"
            f"  {r.touchdown_sink_mps:8.2f}  {str(r.bounced):7}  {r.stop_from_land_point_m:6.0f}"
            f"  {r.arm_to_disarm_s:13.1f}  {r.wall_s:6.2f}"
        )


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--autopilot", default="px4", choices=vehicles.spec.AUTOPILOTS)
    p.add_argument("--winds", default="0/0,120/5,30/8", help="FROM/SPEED list, comma separated")
    args = p.parse_args(argv)
    try:
        winds = [vehicles.spec.parse_wind(w) for w in args.winds.split(",")]
    except vehicles.VehicleError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print_figures([ground_start_figures(args.autopilot, w) for w in winds])
    return 0


if __name__ == "__main__":
    sys.exit(main())
