"""gcs.autopilot_dialect and the home-at-0 mission without a network: every ArduPlane and PX4 mode
by name, the mode commands per autopilot, ArduPilot's home item shifting the seq map (so
MISSION_CURRENT / MISSION_ITEM_REACHED still land on the right waypoints and tasks), altitude
frames per item, the download comparison, and the flight record's autopilot and mode."""

from __future__ import annotations

import asyncio
import math
from dataclasses import replace
from types import SimpleNamespace

import pytest
from pymavlink.dialects.v20 import common as mav

from gcs.autopilot_dialect import (
    ARDUPLANE_MODES,
    INTENTS,
    MAV_AUTOPILOT_ARDUPILOTMEGA,
    MAV_AUTOPILOT_GENERIC,
    MAV_AUTOPILOT_PX4,
    custom_mode_for,
    home_at_zero,
    mode_name,
    navigation_mode,
    px4_custom_mode,
)
from gcs.cli import make_parser
from gcs.flight_record import VehicleRecord, note_mode, report_differences
from gcs.mission_items import home_item, mission_differences, mission_items, route_only
from gcs.telemetry import TelemetryAssembler
from gcs.telemetry import navigation_mode as telemetry_navigation_mode
from gcs.vehicle_link import LinkError, UploadReport, VehicleLink
from services.messages import cmasi

AP, PX4, GENERIC = MAV_AUTOPILOT_ARDUPILOTMEGA, MAV_AUTOPILOT_PX4, MAV_AUTOPILOT_GENERIC
CUSTOM = 1  # MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
HOME = (453_000_000, -1_210_000_000, 712.5)

# ArduPlane/mode.h: every number and the name ArduPlane gives it
PLANE = {0: "MANUAL", 1: "CIRCLE", 2: "STABILIZE", 3: "TRAINING", 4: "ACRO", 5: "FBWA",
         6: "FBWB", 7: "CRUISE", 8: "AUTOTUNE", 10: "AUTO", 11: "RTL", 12: "LOITER",
         13: "TAKEOFF", 14: "AVOID_ADSB", 15: "GUIDED", 16: "INITIALISING", 17: "QSTABILIZE",
         18: "QHOVER", 19: "QLOITER", 20: "QLAND", 21: "QRTL", 22: "QAUTOTUNE", 23: "QACRO",
         24: "THERMAL", 25: "LOITER_ALT_QLAND", 26: "AUTOLAND"}  # fmt: skip


@pytest.mark.parametrize(("number", "name"), sorted(PLANE.items()))
def test_every_arduplane_mode_number_has_its_name(number, name):
    assert mode_name(AP, number, 129) == name


def test_arduplane_has_no_mode_9_and_other_vehicles_are_not_read_as_a_plane():
    assert set(ARDUPLANE_MODES) == set(PLANE)
    assert mode_name(AP, 9, 129) == "MODE 9"
    assert mode_name(AP, 10, 129, vehicle_type=2) == "MODE 10"  # a quadrotor: Copter's numbers
    assert mode_name(AP, 17, 129, vehicle_type=20) == "QSTABILIZE"  # a QuadPlane VTOL type


@pytest.mark.parametrize(
    ("main", "sub", "name"),
    [
        (1, 0, "MANUAL"),
        (2, 0, "ALTCTL"),
        (3, 0, "POSCTL"),
        (3, 1, "POSCTL.ORBIT"),
        (4, 1, "AUTO.READY"),
        (4, 2, "AUTO.TAKEOFF"),
        (4, 3, "AUTO.LOITER"),
        (4, 4, "AUTO.MISSION"),
        (4, 5, "AUTO.RTL"),
        (4, 6, "AUTO.LAND"),
        (4, 8, "AUTO.FOLLOW_TARGET"),
        (4, 9, "AUTO.PRECLAND"),
        (5, 0, "ACRO"),
        (6, 0, "OFFBOARD"),
        (7, 0, "STABILIZED"),
        (10, 0, "TERMINATION"),
    ],
)
def test_px4_modes_from_main_and_sub(main, sub, name):
    assert mode_name(PX4, px4_custom_mode(main, sub), 129) == name


def test_px4_packing_unknown_numbers_and_a_vehicle_without_custom_modes():
    assert px4_custom_mode(4, 4) == 0x04040000  # AUTO.MISSION
    assert mode_name(PX4, px4_custom_mode(42), 129) == "MODE 0x2a0000"
    assert mode_name(PX4, px4_custom_mode(4, 77), 129) == "AUTO.77"
    assert mode_name(GENERIC, px4_custom_mode(4, 4), 129) == "AUTO.MISSION"  # read as PX4
    assert mode_name(GENERIC, 0, 4 | 16) == "AUTO"  # no custom mode: base_mode flags
    assert mode_name(GENERIC, 0, 0) == "NONE"


@pytest.mark.parametrize("autopilot", [AP, PX4, GENERIC])
@pytest.mark.parametrize("intent", INTENTS)
def test_custom_mode_for_round_trips_through_the_heartbeat(autopilot, intent):
    expected = {
        AP: {"AUTO": "AUTO", "LOITER": "LOITER", "RTL": "RTL", "GUIDED": "GUIDED",
             "TAKEOFF": "TAKEOFF"},
        PX4: {"AUTO": "AUTO.MISSION", "LOITER": "AUTO.LOITER", "RTL": "AUTO.RTL",
              "GUIDED": "AUTO.LOITER", "TAKEOFF": "AUTO.TAKEOFF", "LAND": "AUTO.LAND"},
    }[AP if autopilot == AP else PX4]  # fmt: skip
    if intent not in expected:
        with pytest.raises(ValueError, match="ArduPlane has no LAND mode"):
            custom_mode_for(autopilot, intent)
        return
    cmd = custom_mode_for(autopilot, intent)
    assert mode_name(autopilot, cmd.custom_mode, CUSTOM) == expected[intent]
    p1, p2, p3 = cmd.params
    assert p1 == CUSTOM
    if autopilot == AP:  # DO_SET_MODE param2 = the mode number
        assert (p2, p3) == (cmd.custom_mode, 0.0)
    else:  # param2 = main mode, param3 = sub mode
        assert px4_custom_mode(int(p2), int(p3)) == cmd.custom_mode
    mission = navigation_mode(autopilot, CUSTOM, cmd.custom_mode) == cmasi.NavigationMode.Waypoint
    assert mission == (intent == "AUTO")


def test_bad_intent_is_one_line_and_navigation_mode_still_found_in_telemetry():
    with pytest.raises(ValueError, match="unknown mode 'CRUISE'"):
        custom_mode_for(AP, "CRUISE")
    assert telemetry_navigation_mode is navigation_mode
    assert home_at_zero(AP) and not home_at_zero(PX4) and not home_at_zero(GENERIC)


def _wp(n: int, tasks: list[int], speed: float = 20.0, alt_type=cmasi.AltitudeType.AGL):
    return cmasi.Waypoint(
        Number=n,
        NextWaypoint=n + 1 if n < 3 else n,
        Latitude=45.3 + n * 1e-3,
        Longitude=-121.0,
        Altitude=100.0 + n,
        AltitudeType=alt_type,
        Speed=speed,
        AssociatedTasks=tasks,
    )


def command() -> cmasi.MissionCommand:
    """DO_CHANGE_SPEED first (the item ArduPilot would lose at seq 0), then three waypoints."""
    wps = [_wp(1, []), _wp(2, [7]), _wp(3, [7, 8], speed=25.0)]
    return cmasi.MissionCommand(CommandID=4, VehicleID=2, WaypointList=wps, FirstWaypoint=1)


def test_home_at_zero_keeps_the_speed_change_and_shifts_the_seq_map():
    plan = mission_items(command())
    assert [i.command for i in plan.items] == [178, 16, 16, 178, 16]
    m = plan.with_home(home_item(*HOME))
    assert m.home and m.first_seq == 1 and not plan.home
    assert [i.seq for i in m.items] == [0, 1, 2, 3, 4, 5]
    assert [i.command for i in m.items] == [16, 178, 16, 16, 178, 16]
    assert m.items[1].param2 == 20.0  # the DO_CHANGE_SPEED lands at seq 1, not overwritten
    home = m.items[0]
    assert (home.x, home.y, home.z, home.frame) == (*HOME, mav.MAV_FRAME_GLOBAL_INT)
    assert [i.current for i in m.items] == [0, 1, 0, 0, 0, 0]
    assert m.waypoint_of_seq == {0: 1, 1: 1, 2: 1, 3: 2, 4: 3, 5: 3}
    assert m.tasks_at(0) == [] and m.tasks_at(3) == [7] and m.tasks_at(5) == [7, 8]
    assert m.plan_items == [replace(i, seq=i.seq + 1, current=i.current) for i in plan.items]
    with pytest.raises(ValueError, match="already has a home item"):
        m.with_home(home_item(*HOME))


def test_mission_current_and_item_reached_map_through_the_home_shift():
    t = TelemetryAssembler(2)
    t.feed("HEARTBEAT", {"autopilot": AP, "base_mode": 129, "custom_mode": 10, "type": 1})
    t.feed("GLOBAL_POSITION_INT", {"lat": 453_000_000, "lon": -1_210_000_000, "time_boot_ms": 1})
    m = mission_items(command()).with_home(home_item(*HOME))
    t.set_mission(m)

    def at(seq: int) -> tuple[int, list[int]]:
        s = t.feed("MISSION_CURRENT", {"seq": seq, "total": len(m.items), "mission_state": 3})
        s = s or t.feed("GLOBAL_POSITION_INT", {"time_boot_ms": 2})
        return s.CurrentWaypoint, list(s.AssociatedTasks)

    assert at(0) == (1, [])  # before AUTO moves on: heading for the first waypoint, no task
    assert at(1) == (1, [])  # the speed change, then
    assert at(2) == (1, [])  # waypoint 1
    assert at(3) == (2, [7])
    assert at(5) == (3, [7, 8])
    for seq in (2, 3, 5):
        t.feed("MISSION_ITEM_REACHED", {"seq": seq})
    assert t.progress.waypoints_reached == [1, 2, 3]
    assert t.progress.total == 6 and not t.progress.finished
    assert at(6) == (3, []) and t.progress.finished
    assert t.mode_name == "AUTO" and t.autopilot_name == "ArduPilot"


def test_mission_current_total_without_home_is_our_mission_and_its_last_seq_not_the_end():
    """MAVLink MISSION_CURRENT.total leaves out a home kept in the mission: "on last item,
    sequence == total"; that last item is still to be flown."""
    t = TelemetryAssembler(2)
    t.feed("HEARTBEAT", {"autopilot": AP, "base_mode": 129, "custom_mode": 10, "type": 1})
    t.feed("GLOBAL_POSITION_INT", {"lat": 453_000_000, "lon": -1_210_000_000, "time_boot_ms": 1})
    m = mission_items(command()).with_home(home_item(*HOME))
    t.set_mission(m)
    s = t.feed("MISSION_CURRENT", {"seq": 5, "total": 5, "mission_state": 3})
    assert (s.CurrentWaypoint, s.AssociatedTasks) == (3, [7, 8]) and not t.progress.finished
    s = t.feed("MISSION_CURRENT", {"seq": 5, "total": 5, "mission_state": 5})  # COMPLETE
    assert (s.CurrentWaypoint, s.AssociatedTasks) == (3, []) and t.progress.finished
    other = TelemetryAssembler(2)
    other.set_mission(m)
    other.feed("MISSION_CURRENT", {"seq": 1, "total": 4, "mission_state": 3})
    assert other.progress.current == 0  # 4 items: not the list we uploaded


def test_route_only_keeps_home_at_zero():
    cmd = command()
    cmd.WaypointList[1].VehicleActionList.append(cmasi.GimbalAngleAction(Elevation=-20))
    m = mission_items(cmd).with_home(home_item(*HOME))
    r, dropped = route_only(m)
    assert dropped == [mav.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW]
    assert r.home and r.items[0].command == 16 and r.items[0].x == HOME[0]
    assert [i.seq for i in r.items] == list(range(len(r.items)))
    assert [i.current for i in r.items] == [0, 1] + [0] * (len(r.items) - 2)
    assert r.waypoint_of_seq[0] == 1 and r.tasks_at(0) == []


def test_altitude_frames_of_waypoints_loiters_roi_and_home():
    agl, msl = cmasi.AltitudeType.AGL, cmasi.AltitudeType.MSL
    w1, w2 = _wp(1, [], alt_type=msl), _wp(2, [], alt_type=agl)
    w1.VehicleActionList.append(
        cmasi.LoiterAction(
            Location=cmasi.Location3D(
                Latitude=45.31, Longitude=-121.0, Altitude=90, AltitudeType=agl
            ),
            Radius=150,
            Duration=30_000,
        )
    )
    w2.VehicleActionList.append(
        cmasi.GimbalStareAction(
            Starepoint=cmasi.Location3D(
                Latitude=45.32, Longitude=-121.0, Altitude=650, AltitudeType=msl
            )
        )
    )
    w2.VehicleActionList.append(
        cmasi.LoiterAction(
            Location=cmasi.Location3D(
                Latitude=45.33, Longitude=-121.0, Altitude=640, AltitudeType=msl
            ),
            Radius=100,
        )
    )
    w2.NextWaypoint = 2
    cmd = cmasi.MissionCommand(CommandID=5, VehicleID=2, WaypointList=[w1, w2], FirstWaypoint=1)
    m = mission_items(cmd).with_home(home_item(*HOME))
    frames = {(i.command, i.z): i.frame for i in m.items if i.command != 178}
    assert frames == {
        (16, HOME[2]): mav.MAV_FRAME_GLOBAL_INT,  # home: MSL
        (16, 101.0): mav.MAV_FRAME_GLOBAL_INT,  # w1 MSL
        (19, 90.0): mav.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,  # loiter at an AGL location
        (16, 102.0): mav.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,  # w2 AGL
        (195, 650.0): mav.MAV_FRAME_GLOBAL_INT,  # DO_SET_ROI_LOCATION at an MSL starepoint
        (17, 640.0): mav.MAV_FRAME_GLOBAL_INT,  # LOITER_UNLIM at an MSL location
    }


def test_download_comparison_skips_home_and_finds_drops_reorders_and_changes():
    m = mission_items(command()).with_home(home_item(*HOME))
    back = [replace(i) for i in m.items]
    back[0] = replace(back[0], x=1, y=2, z=3.0)  # home overwritten by the vehicle: no difference
    back[2] = replace(back[2], param4=math.nan, z=back[2].z + 1e-6)  # float32 noise, NaN == NaN
    assert mission_differences(m, back) == []
    dropped = back[:1] + back[2:]
    diffs = mission_differences(m, dropped)
    assert diffs[0] == "5 items on the vehicle, 6 uploaded" and "item 1: command 16" in diffs[1]
    swapped = back[:2] + [back[3], back[2]] + back[4:]
    assert any(d.startswith("item 2: ") and "x " in d for d in mission_differences(m, swapped))
    assert mission_differences(m, [replace(back[0], x=HOME[0])] + back[1:]) == []
    px4 = mission_items(command())  # no home: item 0 is compared like the others
    got = [replace(px4.items[0], param2=21.0)] + px4.items[1:]
    assert mission_differences(px4, got) == ["item 0: param2 21.0 (uploaded 20.0)"]


def _link(autopilot: int, fields: dict | None = None) -> VehicleLink:
    link = VehicleLink.__new__(VehicleLink)  # no mavsdk system: only the pure parts
    link.sysid, link.entity_id = 2, 2
    link.assembler = TelemetryAssembler(2)
    link.assembler.feed("HEARTBEAT", {"autopilot": autopilot, "base_mode": 1, "custom_mode": 0})
    if fields:
        for name, f in fields.items():
            link.assembler.feed(name, f)
    return link


def test_the_home_item_is_home_position_else_the_position_and_only_on_ardupilot():
    plan = mission_items(command())
    pos = {"lat": 453_100_000, "lon": -1_210_100_000, "alt": 700_000, "time_boot_ms": 5}
    home = {"latitude": HOME[0], "longitude": HOME[1], "altitude": int(HOME[2] * 1000)}
    assert _link(PX4, {"GLOBAL_POSITION_INT": pos}).for_autopilot(plan) is plan
    assert _link(GENERIC, {"GLOBAL_POSITION_INT": pos}).for_autopilot(plan) is plan
    m = _link(AP, {"GLOBAL_POSITION_INT": pos}).for_autopilot(plan)
    assert m.home and (m.items[0].x, m.items[0].y, m.items[0].z) == (
        453_100_000,
        -1_210_100_000,
        700.0,
    )
    m = _link(AP, {"GLOBAL_POSITION_INT": pos, "HOME_POSITION": home}).for_autopilot(plan)
    assert (m.items[0].x, m.items[0].y, m.items[0].z) == HOME
    assert _link(AP).for_autopilot(m) is m  # already has its home
    with pytest.raises(LinkError, match="no HOME_POSITION or position heard"):
        _link(AP).for_autopilot(plan)


def test_verify_downloads_and_compares():
    link = _link(AP, {"GLOBAL_POSITION_INT": {"lat": 1, "lon": 2, "alt": 3, "time_boot_ms": 1}})
    m = link.for_autopilot(mission_items(command()))
    link.assembler.set_mission(m)
    on_vehicle = [SimpleNamespace(**vars(i)) for i in m.items]
    on_vehicle[0].x = 99  # home, rewritten
    on_vehicle[3].z = 5.0

    async def download():
        return on_vehicle

    link._in_flight = {}
    link.retries = 0
    link._mission_raw = SimpleNamespace(
        download_mission=download, cancel_mission_download=lambda: None
    )
    diffs = asyncio.run(link.verify())
    assert diffs == ["item 3: z 5.0 (uploaded 102.0)"]


def test_the_flight_record_keeps_autopilot_and_mode_and_reports_changes():
    rec, events = VehicleRecord(2), []
    link = _link(PX4)

    def say(text, level="INFO", vehicle=None):
        events.append((text, vehicle))

    note_mode(rec, SimpleNamespace(assembler=SimpleNamespace(mission_lost=False)), say)
    note_mode(rec, None, say)
    assert events == [] and rec.dialect_json() == {"Autopilot": "", "Mode": ""}
    link.assembler.feed("HEARTBEAT", {"autopilot": PX4, "base_mode": 1, "custom_mode": 0x03040000})
    note_mode(rec, link, say)
    link.assembler.feed("HEARTBEAT", {"autopilot": PX4, "base_mode": 1, "custom_mode": 0x04040000})
    note_mode(rec, link, say)
    note_mode(rec, link, say)
    assert events == [
        ("vehicle 2: autopilot PX4, mode AUTO.LOITER", 2),
        ("vehicle 2: mode AUTO.LOITER -> AUTO.MISSION", 2),
    ]
    assert rec.dialect_json() == {"Autopilot": "PX4", "Mode": "AUTO.MISSION"}
    generic, said = VehicleRecord(3), []
    note_mode(generic, _link(GENERIC), lambda text, **_: said.append(text))
    assert said == ["vehicle 3: autopilot Generic, modes read as PX4's, mode MODE 0x0"]


def test_verify_upload_option_and_its_warnings():
    assert make_parser().parse_args(["fly", "s.xml", "--verify-upload"]).verify_upload
    assert not make_parser().parse_args(["connect", "udpin://:14550", "s.xml"]).verify_upload
    events = []
    ok = UploadReport(2, 2, 7, 6, 0, 0.1, False)
    bad = replace(ok, differences=["item 3: z 5.0 (uploaded 102.0)"])
    report_differences(ok, lambda *a, **k: events.append((a, k)))
    assert events == []
    report_differences(bad, lambda *a, **k: events.append((a, k)))
    assert events == [
        (
            (
                "mission 7 on vehicle 2 reads back otherwise: item 3: z 5.0 (uploaded 102.0)",
                "WARNING",
                2,
            ),
            {},
        )
    ]
