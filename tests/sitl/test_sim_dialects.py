"""The sim as ArduPlane and as PX4 over UDP: a pymavlink client's mission on each (ArduPilot's
item 0 replaced by home and never flown; PX4's item 0 flown first), and mavsdk's own encodings
(start_mission, hold, return_to_launch, arm) accepted on both."""

from __future__ import annotations

import math
import time
from dataclasses import replace

import pytest
from test_sim_client import Gcs, free_port, mavlink

import vehicles
from sim.dialects.px4 import pack, unpack
from sim.geo import LocalFrame
from sim.modes import FlightMode
from sim.runner import SimRunner

INIT = vehicles.InitialState(lat_deg=25.1855, lon_deg=-80.861, alt_m=300.0, heading_deg=0.0)
LEG = 900.0
DUMMY = (-6000.0, 0.0)  # item 0's original position on ArduPilot: 6 km south of home


def _spec(autopilot: str, vid: int = 8) -> vehicles.VehicleSpec:
    return replace(vehicles.default_spec(vid), initial=INIT, autopilot=autopilot)


def _items(with_dummy: bool) -> list[tuple]:
    f = LocalFrame(INIT.lat_deg, INIT.lon_deg)
    nan = float("nan")
    pts = [(LEG, 0.0), (LEG, LEG), (0.0, LEG)]
    up = INIT.alt_m - INIT.ground_alt_m  # level: relative altitudes count from home's ground
    out = [(6, 16, 0, 30.0, 0, nan, *f.to_latlon(n, e), up) for n, e in pts]
    if with_dummy:
        out.insert(0, (6, 16, 0, 30.0, 0, nan, *f.to_latlon(*DUMMY), 50.0))
    return out


def _fly_until_reached(gcs: Gcs, last: int, seconds: float):
    """MISSION_ITEM_REACHED seqs and the track (north, east) until seq last is reached."""
    f = LocalFrame(INIT.lat_deg, INIT.lon_deg)
    reached: list[int] = []
    track: list[tuple[float, float]] = []
    end = time.monotonic() + seconds
    while time.monotonic() < end and last not in reached:
        for m in gcs.recv(0.2):
            if m.get_type() == "MISSION_ITEM_REACHED":
                reached.append(m.seq)
            elif m.get_type() == "GLOBAL_POSITION_INT":
                track.append(f.to_ne(m.lat * 1e-7, m.lon * 1e-7))
    return reached, track


@pytest.mark.timeout(120)
def test_ardupilot_home_replaces_item_0_which_is_never_flown():
    gcs = Gcs()
    runner = SimRunner(
        [_spec("ardupilot")], gcs_port=gcs.port, speedup=60.0, ardupilot_home_at_zero=True
    )
    runner.start()
    try:
        gcs.connect()
        hb = gcs.wait("HEARTBEAT")
        assert hb.autopilot == mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA
        assert gcs.upload(_items(with_dummy=True)) == mavlink.MAV_MISSION_ACCEPTED
        got = gcs.download()
        assert [m.seq for m in got] == [0, 1, 2, 3]
        home = got[0]
        assert (home.x, home.y) == (round(INIT.lat_deg * 1e7), round(INIT.lon_deg * 1e7))
        # MSL, as ArduPilot; home is the ground under an aircraft started in the air
        assert home.z == pytest.approx(INIT.ground_alt_m) and home.frame == 0
        cur = gcs.wait("MISSION_CURRENT", 3.0)
        assert cur.total == 3  # home is left out of the count
        assert gcs.command(176, 1, 10) == mavlink.MAV_RESULT_ACCEPTED  # DO_SET_MODE AUTO
        cur = gcs.wait("MISSION_CURRENT", 3.0, lambda m: m.mission_state == 3)
        assert cur.seq == 1  # AUTO starts at 1
        reached, track = _fly_until_reached(gcs, 3, 60.0)
        assert reached == [1, 2, 3]
        # never toward the dummy: the aircraft stays north of its start circle
        assert track and min(n for n, _ in track) > -400.0
        hb = gcs.wait("HEARTBEAT", 5.0, lambda m: m.custom_mode == 11)
        assert hb is not None  # ArduPlane's end of mission: RTL
        # MISSION_SET_CURRENT 0 restarts the mission at 1
        gcs.send(gcs.mav.mission_set_current_encode(gcs.target, 1, 0))
        assert gcs.wait("MISSION_CURRENT", 3.0, lambda m: m.seq == 1) is not None
    finally:
        runner.stop()
        gcs.close()


@pytest.mark.timeout(120)
def test_px4_flies_item_0_first_and_reports_packed_modes():
    gcs = Gcs()
    runner = SimRunner([_spec("px4")], gcs_port=gcs.port, speedup=60.0)
    runner.start()
    try:
        gcs.connect()
        hb = gcs.wait("HEARTBEAT")
        assert hb.autopilot == mavlink.MAV_AUTOPILOT_PX4
        assert unpack(hb.custom_mode) == (4, 3)  # AUTO.LOITER
        assert gcs.upload(_items(with_dummy=False)) == mavlink.MAV_MISSION_ACCEPTED
        assert [m.seq for m in gcs.download()] == [0, 1, 2]
        # PX4's DO_SET_MODE: param1 base mode, param2 main mode AUTO, param3 sub mode MISSION
        assert gcs.command(176, 1 | 128, 4, 4) == mavlink.MAV_RESULT_ACCEPTED
        hb = gcs.wait("HEARTBEAT", 3.0, lambda m: m.custom_mode == pack(4, 4))
        assert hb is not None and hb.custom_mode == 0x04040000
        reached, _ = _fly_until_reached(gcs, 2, 60.0)
        assert reached == [0, 1, 2]
        cur = gcs.wait("MISSION_CURRENT", 3.0, lambda m: m.mission_state == 5)
        assert (cur.seq, cur.total) == (3, 3)  # complete: seq = total
        hb = gcs.wait("HEARTBEAT")
        assert hb.custom_mode == 0x04040000  # finished: loitering, still in AUTO.MISSION
        # SET_MODE (#11) with the packed custom_mode: AUTO.RTL
        gcs.send(gcs.mav.set_mode_encode(gcs.target, 1, pack(4, 5)))
        assert gcs.wait("HEARTBEAT", 3.0, lambda m: m.custom_mode == pack(4, 5)) is not None
    finally:
        runner.stop()
        gcs.close()


mavsdk = pytest.importorskip("mavsdk")
from mavsdk import ComponentType, Configuration, Mavsdk, log_subscribe  # noqa: E402
from mavsdk.plugins.action import Action  # noqa: E402
from mavsdk.plugins.mission_raw import MissionItem, MissionRaw  # noqa: E402
from mavsdk.plugins.telemetry import FlightMode as MavsdkMode  # noqa: E402
from mavsdk.plugins.telemetry import Telemetry  # noqa: E402


def _mavsdk_items(home_first: bool) -> list[MissionItem]:
    out = []
    for seq, (frame, cmd, p1, p2, p3, p4, lat, lon, z) in enumerate(_items(home_first)):
        out.append(
            MissionItem(
                seq=seq, frame=frame, command=cmd, current=int(seq == 0), autocontinue=1,
                param1=p1, param2=p2, param3=p3, param4=p4, x=int(lat * 1e7),
                y=int(lon * 1e7), z=z, mission_type=0,
            )
        )  # fmt: skip
    return out


def _until(check, seconds: float = 5.0) -> bool:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if check():
            return True
        time.sleep(0.05)
    return check()


@pytest.mark.timeout(90)
@pytest.mark.parametrize("autopilot", ["px4", "ardupilot"])
def test_mavsdk_start_hold_and_return_are_accepted(autopilot):
    log_subscribe(lambda level, msg, f, line: level < 3)
    port = free_port()
    runner = SimRunner(
        [_spec(autopilot, 9)], gcs_port=port, speedup=20.0, ardupilot_home_at_zero=True
    )
    v = runner.vehicles[0]
    with Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION)) as m:
        m.add_any_connection(f"udpin://127.0.0.1:{port}")
        runner.start()
        try:
            system = m.first_autopilot(10.0)
            assert system is not None and system.get_system_id() == 9
            mr, act, tel = MissionRaw(system), Action(system), Telemetry(system)
            mr.upload_mission(_mavsdk_items(home_first=autopilot == "ardupilot"))
            act.arm()
            mr.start_mission()  # mavsdk's own DO_SET_MODE encoding for this autopilot
            assert _until(lambda: v.autopilot.mode is FlightMode.AUTO)
            assert v.dialect.custom_mode(v.autopilot.mode) == (
                0x04040000 if autopilot == "px4" else 10
            )
            assert _until(lambda: tel.flight_mode() == MavsdkMode.MISSION)
            assert v.autopilot.current == (0 if autopilot == "px4" else 1)
            mr.pause_mission()  # FlightMode::Hold
            assert _until(lambda: v.autopilot.mode is FlightMode.LOITER)
            assert _until(lambda: tel.flight_mode() == MavsdkMode.HOLD)
            act.return_to_launch()
            assert _until(lambda: v.autopilot.mode is FlightMode.RTL)
            assert _until(lambda: tel.flight_mode() == MavsdkMode.RETURN_TO_LAUNCH)
            assert math.hypot(*v.autopilot.orbit.centre) == 0.0  # home
        finally:
            runner.stop()
