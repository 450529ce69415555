"""A ground start through the MAVLink endpoint (pymavlink client): a vehicle with on_ground = true
stands disarmed on the runway, takes the mission [NAV_TAKEOFF, two waypoints, NAV_LAND at the
launch point] (after home at item 0 on ArduPilot), is armed and started, rolls, climbs, flies the
waypoints, lands back at the launch point and disarms itself. EXTENDED_SYS_STATE.landed_state
runs ON_GROUND -> TAKEOFF -> IN_AIR -> LANDING -> ON_GROUND."""

from __future__ import annotations

import dataclasses
import math
import time

import pytest
from test_sim_client import Gcs, mavlink

import vehicles
from sim.geo import LocalFrame
from sim.runner import SimRunner

LAT, LON, RUNWAY_MSL, HEADING = 25.1855, -80.861, 5.0, 30.0
REL = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
ARMED = mavlink.MAV_MODE_FLAG_SAFETY_ARMED


def _mission(home_at_zero: bool) -> list[tuple]:
    f = LocalFrame(LAT, LON)
    h = math.radians(HEADING)

    def at(along: float, right: float) -> tuple[float, float]:
        return f.to_latlon(
            along * math.cos(h) - right * math.sin(h), along * math.sin(h) + right * math.cos(h)
        )

    items = [
        (REL, 22, 12.0, 0, 0, 0, *at(0, 0), 80.0),  # NAV_TAKEOFF: 12 deg min pitch, 80 m
        (REL, 16, 0, 30.0, 0, 0, *at(1800, 600), 80.0),
        (REL, 16, 0, 30.0, 0, 0, *at(-1500, 0), 60.0),  # lined up behind the runway
        (REL, 21, 0, 0, 0, 0, *at(0, 0), 0.0),  # NAV_LAND at the launch point
    ]
    if home_at_zero:  # ArduPilot: item 0 is home (replaced on upload)
        items.insert(0, (mavlink.MAV_FRAME_GLOBAL_INT, 16, 0, 0, 0, 0, LAT, LON, 0.0))
    return items


@pytest.mark.timeout(120)
@pytest.mark.parametrize("autopilot", ["ardupilot", "px4"])
def test_ground_start_take_off_plan_and_landing(autopilot):
    spec = dataclasses.replace(
        vehicles.default_spec(6),
        autopilot=autopilot,
        on_ground=True,
        initial=vehicles.InitialState(LAT, LON, RUNWAY_MSL, HEADING),
    )
    gcs = Gcs()
    runner = SimRunner([spec], gcs_port=gcs.port, speedup=0.0, ardupilot_home_at_zero=True)
    runner.start()
    try:
        _fly(gcs, autopilot == "ardupilot")
    finally:
        runner.stop()
        gcs.close()


def _fly(gcs: Gcs, home_at_zero: bool) -> None:
    gcs.connect()
    hb = gcs.wait("HEARTBEAT", 5.0)
    assert hb is not None and not hb.base_mode & ARMED, "a ground start begins disarmed"
    assert gcs.command(511, 245, 200_000) == mavlink.MAV_RESULT_ACCEPTED  # EXTENDED_SYS_STATE
    assert gcs.command(511, 33, 250_000) == mavlink.MAV_RESULT_ACCEPTED
    ext = gcs.wait("EXTENDED_SYS_STATE", 5.0)
    assert ext is not None and ext.landed_state == mavlink.MAV_LANDED_STATE_ON_GROUND
    # Parked: it does not move while disarmed.
    p0 = gcs.wait("GLOBAL_POSITION_INT", 5.0)
    items = _mission(home_at_zero)
    assert gcs.upload(items) == mavlink.MAV_MISSION_ACCEPTED
    p1 = gcs.wait("GLOBAL_POSITION_INT", 5.0)
    f = LocalFrame(LAT, LON)
    moved = math.dist(f.to_ne(p0.lat * 1e-7, p0.lon * 1e-7), f.to_ne(p1.lat * 1e-7, p1.lon * 1e-7))
    assert moved < 0.5
    assert gcs.command(400, 1) == mavlink.MAV_RESULT_ACCEPTED
    assert gcs.command(300, 0, 0) == mavlink.MAV_RESULT_ACCEPTED  # MISSION_START

    first_wp = len(items) - 3
    states: list[int] = [mavlink.MAV_LANDED_STATE_ON_GROUND]
    reached: list[int] = []
    max_alt = 0.0
    last = None
    disarmed = False
    end = time.monotonic() + 90.0
    while time.monotonic() < end and not disarmed:
        for m in gcs.recv(0.2):
            kind = m.get_type()
            if kind == "EXTENDED_SYS_STATE" and m.landed_state != states[-1]:
                states.append(m.landed_state)
            elif kind == "MISSION_ITEM_REACHED" and m.seq not in reached:
                reached.append(m.seq)
            elif kind == "GLOBAL_POSITION_INT":
                last = m
                max_alt = max(max_alt, m.relative_alt / 1000.0)
            elif kind == "HEARTBEAT" and states[-1] == 1 and len(states) > 1:
                disarmed = not m.base_mode & ARMED
    assert disarmed, f"not disarmed after landing (landed states {states}, reached {reached})"
    assert states == [1, 3, 2, 4, 1], f"landed states {states}"
    assert reached[:3] == [first_wp - 1, first_wp, first_wp + 1]
    assert max_alt > 75.0
    stop = math.hypot(*f.to_ne(last.lat * 1e-7, last.lon * 1e-7))
    assert stop < 150.0, f"stopped {stop:.0f} m from the launch point"
    assert abs(last.relative_alt / 1000.0) < 3.0 and math.hypot(last.vx, last.vy) < 10  # cm/s
