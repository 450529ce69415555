"""gcs.telemetry without a network: MAVLink fields → AirVehicleState units and frames, the mode
decoding for ArduPlane and PX4 encodings, and MISSION_CURRENT through the seq map."""

from __future__ import annotations

import math

import pytest

from gcs.mission_items import mission_items
from gcs.telemetry import TelemetryAssembler, body_velocity, navigation_mode
from gcs.vehicle_link import route_only
from services.messages import cmasi

NM = cmasi.NavigationMode


@pytest.mark.parametrize(
    ("autopilot", "base", "custom", "mode"),
    [
        (3, 157, 10, NM.Waypoint),  # ArduPlane AUTO
        (3, 157, 12, NM.Loiter),  # LOITER
        (3, 157, 11, NM.Loiter),  # RTL
        (3, 157, 1, NM.Loiter),  # CIRCLE
        (3, 157, 0, NM.FlightDirector),  # MANUAL
        (0, 129, (4 << 16) | (4 << 24), NM.Waypoint),  # PX4 AUTO.MISSION
        (12, 129, (4 << 16) | (3 << 24), NM.Loiter),  # PX4 AUTO.LOITER
        (12, 129, 6 << 16, NM.FlightDirector),  # PX4 OFFBOARD
        (0, 0, 0, NM.FlightDirector),
    ],
)
def test_navigation_mode(autopilot, base, custom, mode):
    assert navigation_mode(autopilot, base, custom) == mode


def test_body_velocity_level_and_banked():
    u, v, w = body_velocity(0.0, 20.0, 0.0, 0.0, 0.0, math.radians(90))
    assert (u, v, w) == pytest.approx((20.0, 0.0, 0.0), abs=1e-9)
    u, v, w = body_velocity(10.0, 0.0, 0.0, 0.0, 0.0, math.radians(90))  # wind from the left
    assert (u, v, w) == pytest.approx((0.0, -10.0, 0.0), abs=1e-9)
    u, v, w = body_velocity(0.0, 0.0, 5.0, math.radians(90), 0.0, 0.0)  # sinking, rolled 90°
    assert (u, v, w) == pytest.approx((0.0, 5.0, 0.0), abs=1e-9)


def command() -> cmasi.MissionCommand:
    wps = [
        cmasi.Waypoint(
            Number=n,
            NextWaypoint=n + 1 if n < 13 else n,
            Latitude=45.0 + n * 1e-3,
            Longitude=-121.0,
            Altitude=100.0,
            Speed=20.0,
            AssociatedTasks=t,
        )
        for n, t in ((11, []), (12, [4]), (13, [4, 5]))
    ]
    wps[1].VehicleActionList.append(cmasi.GimbalAngleAction(Elevation=-30))
    return cmasi.MissionCommand(CommandID=9, VehicleID=2, WaypointList=wps, FirstWaypoint=11)


def fed(a: TelemetryAssembler, t_ms: int) -> cmasi.AirVehicleState:
    gpi = dict(
        time_boot_ms=t_ms,
        lat=450123456,
        lon=-1209876543,
        alt=812345,
        relative_alt=112345,
        vx=0,
        vy=2000,
        vz=-150,
        hdg=9000,
    )
    state = a.feed("GLOBAL_POSITION_INT", gpi)
    assert state is not None
    return state


def test_fields_units_and_time():
    a = TelemetryAssembler(2)
    assert a.feed("HEARTBEAT", dict(autopilot=3, base_mode=157, custom_mode=10, type=1)) is None
    a.feed(
        "ATTITUDE",
        dict(
            roll=math.radians(10),
            pitch=math.radians(-2),
            yaw=math.radians(90),
            rollspeed=0.1,
            pitchspeed=0.0,
            yawspeed=-0.2,
        ),
    )
    a.feed("VFR_HUD", dict(airspeed=21.5, groundspeed=20.0, climb=1.5))
    a.feed("SYS_STATUS", dict(battery_remaining=-1))  # unknown: ignored
    a.feed("BATTERY_STATUS", dict(battery_remaining=90))
    s = fed(a, 1000)
    assert s.ID == 2 and s.Time == 1000
    loc = s.Location
    assert (loc.Latitude, loc.Longitude, loc.Altitude) == pytest.approx(
        (45.0123456, -120.9876543, 812.345)
    )
    assert loc.AltitudeType == cmasi.AltitudeType.MSL
    assert s.Heading == 90.0 and s.Course == pytest.approx(90.0)
    assert s.Groundspeed == pytest.approx(20.0) and s.Airspeed == 21.5
    assert s.VerticalSpeed == pytest.approx(1.5)
    assert (s.Roll, s.Pitch) == pytest.approx((10.0, -2.0))
    assert (s.p, s.r) == pytest.approx((math.degrees(0.1), math.degrees(-0.2)))
    pitch = math.radians(-2)  # u = cos(pitch) ve - sin(pitch) vd, heading east, vd = -1.5
    assert s.u == pytest.approx(20.0 * math.cos(pitch) - math.sin(pitch) * -1.5)

    assert s.Mode == NM.Waypoint and s.EnergyAvailable == 90.0 and s.ActualEnergyRate == 0.0
    fed(a, 61_000)
    a.feed("BATTERY_STATUS", dict(battery_remaining=84))
    # 90 % seen before the first position sample (t 0), 84 % at t 61 s
    assert fed(a, 61_250).ActualEnergyRate == pytest.approx(6 / 61.0)


def test_mission_current_through_the_seq_map():
    m = mission_items(command())
    # seq: 0 DO_CHANGE_SPEED(11) 1 WP11 2 WP12 3 GIMBAL(12) 4 WP13
    assert [i.command for i in m.items] == [178, 16, 16, 1000, 16]
    a = TelemetryAssembler(2)
    a.feed("MISSION_CURRENT", dict(seq=0, total=0, mission_state=1))  # before any upload
    assert (fed(a, 0).CurrentWaypoint, fed(a, 0).CurrentCommand) == (0, 0)
    a.set_mission(m)
    a.feed("MISSION_CURRENT", dict(seq=0, total=5, mission_state=3))
    assert (fed(a, 1).CurrentWaypoint, fed(a, 1).AssociatedTasks, fed(a, 1).CurrentCommand) == (
        11,
        [],
        9,
    )
    a.feed("MISSION_CURRENT", dict(seq=2, total=5, mission_state=3))
    assert (fed(a, 2).CurrentWaypoint, fed(a, 2).AssociatedTasks) == (12, [4])
    a.feed("MISSION_ITEM_REACHED", dict(seq=1))
    a.feed("MISSION_CURRENT", dict(seq=4, total=5, mission_state=3))
    assert (fed(a, 3).CurrentWaypoint, fed(a, 3).AssociatedTasks) == (13, [4, 5])
    a.feed("MISSION_CURRENT", dict(seq=5, total=5, mission_state=5))
    assert (fed(a, 4).CurrentWaypoint, fed(a, 4).AssociatedTasks) == (13, [])
    assert a.progress.finished and a.progress.current == 5
    # 11 by its MISSION_ITEM_REACHED; 13 as MISSION_CURRENT moved on from it by one (to the end);
    # 12 was left by a jump of two (seq 2 -> 4, the gimbal item between), so not inferred
    assert a.progress.waypoints_reached == [11, 13]
    # a report about some other list (item count differs) holds the last answer
    a.feed("MISSION_CURRENT", dict(seq=1, total=2, mission_state=3))
    assert fed(a, 5).CurrentWaypoint == 13
    # a vehicle that has no mission (e.g. restarted) shows none
    a.feed("MISSION_CURRENT", dict(seq=0, total=0, mission_state=1))
    assert (fed(a, 6).CurrentWaypoint, fed(a, 6).AssociatedTasks) == (0, [])


def test_a_lost_mission_item_reached_is_made_good_by_mission_current():
    """On a lossy link MISSION_ITEM_REACHED may never arrive (or come after MISSION_CURRENT, on
    another MAVSDK stream): a step of one item counts its waypoint reached, once; a jump does
    not (a set-current, a DO_JUMP), nor the first report after an upload."""
    m = mission_items(command())  # seq: 0 DO_CHANGE_SPEED 1 WP11 2 WP12 3 GIMBAL 4 WP13
    a = TelemetryAssembler(2)
    a.set_mission(m)
    a.feed("MISSION_CURRENT", dict(seq=1, total=5, mission_state=3))
    assert a.progress.waypoints_reached == []
    a.feed("MISSION_CURRENT", dict(seq=2, total=5, mission_state=3))
    a.feed("MISSION_ITEM_REACHED", dict(seq=1))  # late: counted once
    assert a.progress.waypoints_reached == [11]
    a.feed("MISSION_CURRENT", dict(seq=2, total=5, mission_state=3))  # repeated: no step
    a.feed("MISSION_CURRENT", dict(seq=1, total=5, mission_state=3))  # back (a jump)
    a.feed("MISSION_CURRENT", dict(seq=4, total=5, mission_state=3))  # jump of three
    assert a.progress.waypoints_reached == [11]
    a.feed("MISSION_CURRENT", dict(seq=5, total=5, mission_state=5))
    assert a.progress.waypoints_reached == [11, 13] and a.progress.reached == [1]


def test_mission_current_during_an_upload_is_read_through_neither_map():
    """While a replacement goes up the vehicle may already count in the new list (same item
    count as the old one): read through the old map, seq 0 would take it off its task."""
    m = mission_items(command())
    a = TelemetryAssembler(2)
    a.set_mission(m)
    a.feed("MISSION_CURRENT", dict(seq=2, total=5, mission_state=3))
    assert (fed(a, 1).CurrentWaypoint, fed(a, 1).AssociatedTasks) == (12, [4])
    a.uploading = True
    a.feed("MISSION_CURRENT", dict(seq=0, total=5, mission_state=3))
    assert (fed(a, 2).CurrentWaypoint, fed(a, 2).AssociatedTasks) == (12, [4])
    a.set_mission(m)
    a.uploading = False
    a.feed("MISSION_CURRENT", dict(seq=4, total=5, mission_state=3))
    assert (fed(a, 3).CurrentWaypoint, fed(a, 3).AssociatedTasks) == (13, [4, 5])


def test_route_only_renumbers_and_keeps_the_map():
    m = mission_items(command())
    r, dropped = route_only(m)
    assert dropped == [1000]
    assert [(i.seq, i.command, i.current) for i in r.items] == [
        (0, 178, 1),
        (1, 16, 0),
        (2, 16, 0),
        (3, 16, 0),
    ]
    assert r.waypoint_of_seq == {0: 11, 1: 11, 2: 12, 3: 13}
    assert r.tasks_at(3) == [4, 5] and r.command_id == 9
    assert len(m.items) == 5  # the original is untouched


def test_a_new_current_waypoint_gives_a_state_at_once():
    a = TelemetryAssembler(7)
    a.set_mission(mission_items(command()))
    gpi = {"time_boot_ms": 5000, "lat": 450000000, "lon": -1210000000, "alt": 200000}
    assert a.feed("GLOBAL_POSITION_INT", gpi) is not None
    total = len(a.mission.items)
    first = a.feed("MISSION_CURRENT", {"seq": 2, "total": total, "mission_state": 3})
    assert first is not None and first.CurrentWaypoint == a.mission.waypoint_of_seq[2]
    assert a.feed("MISSION_CURRENT", {"seq": 2, "total": total, "mission_state": 3}) is None
    later = a.feed("MISSION_CURRENT", {"seq": 4, "total": total, "mission_state": 3})
    assert later is not None and later.CurrentWaypoint == a.mission.waypoint_of_seq[4]
    assert later.Time == 5000  # the position it carries is the last sample's


def test_a_mission_the_vehicle_no_longer_reports_is_flagged_lost_once_it_was_flown():
    m = mission_items(command())
    a = TelemetryAssembler(2)
    a.set_mission(m)
    a.feed("MISSION_CURRENT", dict(seq=0, total=0, mission_state=1))  # stale, before the upload
    assert not a.mission_lost
    a.feed("MISSION_CURRENT", dict(seq=2, total=5, mission_state=3))
    assert not a.mission_lost
    a.feed("MISSION_CURRENT", dict(seq=0, total=0, mission_state=1))  # restarted: no mission
    assert a.mission_lost and fed(a, 1).CurrentWaypoint == 0
    a.set_mission(m)  # the gcs uploads again
    assert not a.mission_lost
    a.feed("MISSION_CURRENT", dict(seq=5, total=5, mission_state=5))
    a.feed("MISSION_CURRENT", dict(seq=0, total=0, mission_state=1))
    assert not a.mission_lost  # a finished mission is not lost


def test_energy_rate_of_a_slow_burn_has_no_rounding_sawtooth():
    """A fuel tank lasting hours moves the whole-percent energy every few minutes: the rate comes
    from the moments it changed, steady between them, not 0 most of the time with spikes."""
    a = TelemetryAssembler(3)
    true_rate = 0.0037  # percent per second
    rates = []
    for t_s in range(0, 3600, 2):
        a.feed("SYS_STATUS", dict(battery_remaining=int(100.0 - true_rate * t_s)))
        s = a.feed(
            "GLOBAL_POSITION_INT",
            dict(time_boot_ms=t_s * 1000, lat=0, lon=0, alt=0, relative_alt=0, vx=0, vy=0, vz=0),
        )
        if t_s > 900:
            rates.append(s.ActualEnergyRate)
    assert min(rates) == pytest.approx(true_rate, rel=0.05)
    assert max(rates) == pytest.approx(true_rate, rel=0.05)


@pytest.mark.parametrize(
    ("autopilot", "custom_mode", "name"),
    [
        (3, 11, "RTL"),
        (3, 26, "AUTOLAND"),
        (12, 0x05040000, "AUTO.RTL"),
        (12, 0x06040000, "AUTO.LAND"),
    ],
)
def test_an_rtl_or_landing_the_autopilot_chose_holds_the_mission_start(
    autopilot, custom_mode, name
):
    """A failsafe's RTL or landing is the autopilot's decision: the gcs uploads a new mission but
    does not start it over that. ArduPlane's RTL at the end of a complete mission is not one."""
    a = TelemetryAssembler(4)
    hb = dict(autopilot=autopilot, base_mode=1 | 128, type=1)
    a.feed("HEARTBEAT", dict(hb, custom_mode=custom_mode))
    assert a.held_by_autopilot == name  # no mission yet: its own decision
    a.set_mission(mission_items(command()))
    assert a.held_by_autopilot == name  # mid-mission
    a.feed("HEARTBEAT", dict(hb, custom_mode=10 if autopilot == 3 else 0x04040000))
    assert a.held_by_autopilot == ""  # flying the mission
    a.progress.finished = True  # the mission complete, then the autopilot's own end of it
    a.feed("HEARTBEAT", dict(hb, custom_mode=custom_mode))
    assert a.held_by_autopilot == ""
