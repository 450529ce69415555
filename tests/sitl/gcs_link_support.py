"""Helpers shared by the gcs link tests: free loopback ports, simulated aircraft, hand-made
MissionCommands, and a bounded asyncio runner."""

from __future__ import annotations

import asyncio
import socket
import time
from collections.abc import Iterator
from contextlib import contextmanager

import vehicles
from services.messages import cmasi
from sim.geo import LocalFrame
from sim.runner import SimRunner

HOME = (45.3, -121.0)  # the area the test aircraft start in
ALT_MSL = 700.0
SPEED = 22.0


def free_port() -> int:
    """A UDP port on 127.0.0.1 that nothing holds right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def aircraft(entity_id: int, north_m: float = 0.0, heading_deg: float = 90.0):
    """A scenario-style simulated aircraft north_m north of HOME at ALT_MSL."""
    lat, lon = LocalFrame(*HOME).to_latlon(north_m, 0.0)
    return vehicles.from_scenario_values(
        entity_id, lat, lon, ALT_MSL, heading_deg=heading_deg, nominal_speed_mps=SPEED
    )


@contextmanager
def flying(
    specs, port: int, speedup: float, signing_key: bytes | None = None
) -> Iterator[SimRunner]:
    """Aircraft stepped in a background thread of this process, stopped on exit."""
    runner = SimRunner(specs, gcs_port=port, speedup=speedup, signing_key=signing_key)
    runner.start()
    try:
        yield runner
    finally:
        runner.stop()


def mission_command(
    vehicle_id: int,
    points_ne: list[tuple[float, float]],
    tasks: list[list[int]],
    *,
    command_id: int = 1,
    first_number: int = 1,
    north0_m: float = 0.0,
) -> cmasi.MissionCommand:
    """Waypoints Number first_number.. at the given north/east offsets (m) from HOME + north0_m,
    AGL altitude 50 m above the launch altitude, each with its AssociatedTasks."""
    frame = LocalFrame(*HOME)
    wps = []
    for i, ((n, e), t) in enumerate(zip(points_ne, tasks, strict=True)):
        lat, lon = frame.to_latlon(n + north0_m, e)
        number = first_number + i
        last = i == len(points_ne) - 1
        wps.append(
            cmasi.Waypoint(
                Number=number,
                NextWaypoint=number if last else number + 1,
                Latitude=lat,
                Longitude=lon,
                Altitude=50.0,
                AltitudeType=cmasi.AltitudeType.AGL,
                Speed=SPEED,
                AssociatedTasks=list(t),
            )
        )
    return cmasi.MissionCommand(
        CommandID=command_id, VehicleID=vehicle_id, WaypointList=wps, FirstWaypoint=first_number
    )


def run(coro, timeout_s: float):
    """Run a test coroutine with a hard wall-clock bound."""

    async def bounded():
        return await asyncio.wait_for(coro, timeout_s)

    return asyncio.run(bounded())


async def until(predicate, timeout_s: float, what: str, period_s: float = 0.02) -> float:
    """Wait (on the loop) until predicate() is true; return the wall seconds it took."""
    t0 = time.monotonic()
    while not predicate():
        if time.monotonic() - t0 > timeout_s:
            raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")
        await asyncio.sleep(period_s)
    return time.monotonic() - t0
