"""LMCP on the wire benchmark: what the binary codec costs against our JSON codec.

    tools/run python -m tools.bench.lmcp [--repeat N] [--legs N]

Codec section: microseconds to pack and to unpack one message, and its size in bytes, for a
realistic AirVehicleState (Location, a gimbal and a camera with its footprint, a task, an Info
pair) and a RoutePlanResponse holding one RoutePlan of --legs waypoints (1,000 by default). The
binary codec (to_binary / from_binary) and the JSON codec (to_json + json.dumps / json.loads +
from_json) run on the same objects in the same run; the ratio is JSON time / binary time (above
1: binary is faster). Each figure is the best of --repeat timed batches.
Bridge section (tools/bench/lmcp_bridge.py): frames per second through the TCP bridge on
loopback, both ways. Nothing here is asserted by tests.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable

from services.messages import cmasi, from_binary, from_json, route, to_binary, to_json
from services.messages.model import LmcpObject
from tools.bench.lmcp_bridge import FRAMES, bridge_section

BATCH_SECONDS = 0.2  # wall time one timed batch aims for


def air_vehicle_state() -> cmasi.AirVehicleState:
    """A state as AMASE sends it a few times a second per aircraft."""
    here = cmasi.Location3D(Latitude=45.3171, Longitude=-120.9123, Altitude=700.0)
    corners = [
        cmasi.Location3D(Latitude=45.3171 + dy, Longitude=-120.9123 + dx, Altitude=0.0)
        for dy, dx in ((0.001, -0.001), (0.001, 0.001), (-0.001, 0.001), (-0.001, -0.001))
    ]
    payloads = [
        cmasi.GimbalState(PayloadID=2, Azimuth=15.0, Elevation=-45.0, Rotation=0.0),
        cmasi.CameraState(
            PayloadID=3,
            HorizontalFieldOfView=30.0,
            VerticalFieldOfView=22.5,
            Footprint=corners,
            Centerpoint=cmasi.Location3D(Latitude=45.3171, Longitude=-120.9123),
        ),
    ]
    return cmasi.AirVehicleState(
        ID=400,
        u=22.1,
        v=0.3,
        w=-0.1,
        Heading=87.5,
        Pitch=2.0,
        Roll=-5.0,
        Course=88.0,
        Groundspeed=22.4,
        Location=here,
        EnergyAvailable=93.0,
        ActualEnergyRate=0.02,
        PayloadStateList=payloads,
        CurrentWaypoint=12,
        CurrentCommand=7,
        Mode=cmasi.NavigationMode.Waypoint,
        AssociatedTasks=[1001],
        Time=1_234_567,
        Info=[cmasi.KeyValuePair(Key="source", Value="gcs")],
        Airspeed=22.0,
        VerticalSpeed=0.5,
        WindSpeed=3.0,
        WindDirection=270.0,
    )


def route_plan_response(legs: int) -> route.RoutePlanResponse:
    """One RoutePlan of ``legs`` waypoints chained by number, as a route planner answers."""
    waypoints = [
        cmasi.Waypoint(
            Latitude=45.3 + i * 1e-4,
            Longitude=-120.9 - i * 1e-4,
            Altitude=700.0,
            Number=i + 1,
            NextWaypoint=i + 2 if i + 1 < legs else i + 1,
            Speed=22.0,
        )
        for i in range(legs)
    ]
    plan = route.RoutePlan(RouteID=1, Waypoints=waypoints, RouteCost=legs * 1000)
    return route.RoutePlanResponse(ResponseID=7, VehicleID=400, RouteResponses=[plan])


def per_call_us(fn: Callable[[object], object], arg: object, repeat: int) -> float:
    """Best-of-``repeat`` microseconds per call, each batch sized to about BATCH_SECONDS."""
    t0 = time.perf_counter()
    fn(arg)
    once = max(time.perf_counter() - t0, 1e-7)
    n = max(1, int(BATCH_SECONDS / once))
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(n):
            fn(arg)
        best = min(best, (time.perf_counter() - t0) / n)
    return best * 1e6


def _json_pack(obj: LmcpObject) -> str:
    return json.dumps(to_json(obj))


def _json_unpack(text: str) -> LmcpObject:
    return from_json(json.loads(text))


def codec_rows(name: str, obj: LmcpObject, repeat: int) -> list[str]:
    """Table rows for one message: pack, unpack and size, binary vs JSON."""
    obj = from_binary(to_binary(obj))  # real32 fields as float32 holds them, as if received
    data, text = to_binary(obj), _json_pack(obj)
    if from_binary(data) != obj or _json_unpack(text) != obj:
        raise SystemExit(f"bench: {name} does not round-trip")
    pack = per_call_us(to_binary, obj, repeat), per_call_us(_json_pack, obj, repeat)
    unpack = per_call_us(from_binary, data, repeat), per_call_us(_json_unpack, text, repeat)
    size = len(data), len(text.encode())
    return [
        _row(name, "pack µs", *pack, ",.1f"),
        _row("", "unpack µs", *unpack, ",.1f"),
        _row("", "bytes", *size, ","),
    ]


def _row(name: str, what: str, binary: float, text: float, fmt: str) -> str:
    return f"  {name:<28} {what:<10} {binary:>12{fmt}} {text:>12{fmt}} {text / binary:>8.2f}"


def codec_section(repeat: int = 5, legs: int = 1000) -> list[str]:
    """The LMCP binary codec against the JSON codec, per message."""
    lines = [
        "LMCP codec: binary (to_binary/from_binary) vs JSON (to_json+dumps / loads+from_json)",
        f"  {'message':<28} {'':<10} {'binary':>12} {'JSON':>12} {'JSON/bin':>8}",
    ]
    lines += codec_rows("AirVehicleState", air_vehicle_state(), repeat)
    lines += codec_rows(f"RoutePlanResponse {legs:,} wp", route_plan_response(legs), repeat)
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="timed batches per figure (best kept)")
    ap.add_argument("--legs", type=int, default=1000, help="waypoints in the RoutePlanResponse")
    ap.add_argument("--frames", type=int, default=FRAMES, help=f"frames each way ({FRAMES})")
    args = ap.parse_args(argv)
    print("\n".join(codec_section(args.repeat, args.legs)), flush=True)
    print("\n".join(bridge_section(args.frames)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
