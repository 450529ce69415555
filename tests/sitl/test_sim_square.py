"""A square mission flown through the MAVLink endpoint by the pymavlink client, on the ArduPilot
dialect as ArduPlane keeps missions (item 0 home, never flown): items reached in order from 1,
track through every acceptance radius, altitude and airspeed held on straight legs, then
ArduPlane's end of mission: RTL, circling home (the square's last corner)."""

from __future__ import annotations

import math
import time

import pytest
from test_sim_client import Gcs, mavlink

import vehicles
from sim.geo import LocalFrame
from sim.runner import SimRunner

SIDE = 1500.0
RADIUS = 30.0
SETTLE_S = 45.0  # sim seconds after a corner before a leg counts as straight


@pytest.mark.timeout(120)
def test_square_mission_flown_through_mavlink():
    gcs = Gcs()
    spec = vehicles.default_spec(5)
    init = vehicles.InitialState(lat_deg=25.1855, lon_deg=-80.861, alt_m=300.0, heading_deg=0.0)
    spec = vehicles.spec.replace(spec, initial=init)
    runner = SimRunner([spec], gcs_port=gcs.port, speedup=100.0, ardupilot_home_at_zero=True)
    runner.start()
    try:
        _fly(gcs, init)
    finally:
        runner.stop()
        gcs.close()


def _fly(gcs: Gcs, init: vehicles.InitialState) -> None:
    gcs.connect()
    f = LocalFrame(init.lat_deg, init.lon_deg)

    def ll(n, e):
        return f.to_latlon(n, e)

    nan = float("nan")
    # Relative (above home: the ground under the start) and absolute frames, a climb, and a
    # speed change on the third leg.
    up = init.alt_m - init.ground_alt_m
    items = [
        (0, 16, 0, 0, 0, 0, *ll(-SIDE, -SIDE), 0.0),  # item 0: home's slot, replaced on upload
        (6, 16, 0, RADIUS, 0, nan, *ll(SIDE, 0), up),
        (6, 16, 0, RADIUS, 0, nan, *ll(SIDE, SIDE), up + 30.0),
        (6, 178, 0, 26.0, -1, 0, 0.0, 0.0, 0.0),
        (5, 16, 0, RADIUS, 0, nan, *ll(0, SIDE), init.alt_m + 30.0),
        (6, 16, 0, RADIUS, 0, nan, *ll(0, 0), up),
    ]
    wps = {1: (SIDE, 0.0), 2: (SIDE, SIDE), 4: (0.0, SIDE), 5: (0.0, 0.0)}
    alt_cmd = {1: 300.0, 2: 330.0, 4: 330.0, 5: 300.0}
    speed_cmd = {1: 22.0, 2: 22.0, 4: 26.0, 5: 26.0}
    assert gcs.upload(items) == mavlink.MAV_MISSION_ACCEPTED
    # Position at 10 Hz sim so the track is dense enough to judge the acceptance radius.
    assert gcs.command(511, 33, 100_000) == mavlink.MAV_RESULT_ACCEPTED
    assert gcs.command(400, 1) == mavlink.MAV_RESULT_ACCEPTED
    assert gcs.command(176, 1, 10) == mavlink.MAV_RESULT_ACCEPTED  # DO_SET_MODE AUTO

    reached: list[int] = []
    reached_at: dict[int, int] = {}
    track: list[tuple[int, float, float, float]] = []
    speeds: list[tuple[int, float]] = []
    last_t = 0
    end = time.monotonic() + 60.0
    while time.monotonic() < end:
        for m in gcs.recv(0.2):
            kind = m.get_type()
            if kind == "MISSION_ITEM_REACHED":
                reached.append(m.seq)
                reached_at[m.seq] = last_t
            elif kind == "GLOBAL_POSITION_INT":
                last_t = m.time_boot_ms
                n, e = f.to_ne(m.lat * 1e-7, m.lon * 1e-7)
                track.append((m.time_boot_ms, n, e, m.alt / 1000.0))
            elif kind == "VFR_HUD" and last_t:
                speeds.append((last_t, m.airspeed))
        if 5 in reached_at and last_t > reached_at[5] + 120_000:
            break
    assert reached == [1, 2, 3, 4, 5]
    hb = gcs.wait("HEARTBEAT")
    assert hb.custom_mode == 11  # ArduPlane: "Mission complete, changing mode to RTL"

    for seq, (wn, we) in wps.items():
        closest = min(math.hypot(n - wn, e - we) for _, n, e, _ in track)
        assert closest <= RADIUS, f"waypoint {seq}: closest approach {closest:.1f} m"

    start = 0
    for seq in (1, 2, 4, 5):
        leg = [p for p in track if start + SETTLE_S * 1000 <= p[0] <= reached_at[seq] - 3000]
        assert len(leg) > 50, f"leg to {seq}: too few straight samples"
        worst_alt = max(abs(a - alt_cmd[seq]) for *_, a in leg)
        assert worst_alt <= 10.0, f"leg to {seq}: altitude off by {worst_alt:.1f} m"
        v = [s for t, s in speeds if start + SETTLE_S * 1000 <= t <= reached_at[seq] - 3000]
        worst_v = max(abs(s - speed_cmd[seq]) / speed_cmd[seq] for s in v)
        assert worst_v <= 0.10, f"leg to {seq}: airspeed off by {100 * worst_v:.1f} %"
        start = reached_at[seq]

    # After the last item: RTL, circling home (the last corner) at the loiter radius.
    late = [p for p in track if p[0] > reached_at[5] + 60_000]
    assert late, "no track after the mission ended"
    dists = [math.hypot(n, e) for _, n, e, _ in late]
    assert max(dists) < 300.0 and min(dists) > 100.0
