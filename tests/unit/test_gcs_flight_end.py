"""Ground start and end of flight (gcs.flight_end, gcs.scenario_vehicles): the take-off item and
its seq map, the landing mission per autopilot, the ground rule, and the end-policy decisions."""

import asyncio
import math
from dataclasses import replace
from types import SimpleNamespace

import pytest
from pymavlink.dialects.v20 import common as mav

import vehicles
from gcs import flight_end as fe
from gcs.cli import make_parser
from gcs.mission_items import home_item, mission_items
from gcs.scenario_vehicles import (
    _on_ground,
    ground_start_ids,
    launch_points,
    sim_specs,
    state_on_ground,
)
from gcs.task_progress import Progress
from services.geometry.frame import LocalFrame
from services.messages import cmasi
from services.scenario import load_scenario
from tests.conftest import SCENARIOS

AGL, MSL = cmasi.AltitudeType.AGL, cmasi.AltitudeType.MSL
ARDUPILOT, PX4 = 3, 12
ASSIGN = SCENARIOS / "openuxas/05_AssignTasks/AssignTasks_cfg.xml"
LAUNCH = fe.Launch(25.18, -80.86, 1.5, 90.0)  # facing east, 1.5 m MSL on the ground


def wp(n, nxt, north_m, alt=120.0, alt_type=MSL, speed=22.0, tasks=()):
    lat, lon = LocalFrame(LAUNCH.lat, LAUNCH.lon).to_latlon(north_m, 0.0)
    return cmasi.Waypoint(
        Number=n,
        NextWaypoint=nxt,
        Latitude=lat,
        Longitude=lon,
        Altitude=alt,
        AltitudeType=alt_type,
        Speed=speed,
        AssociatedTasks=list(tasks),
    )


def command(alt_type=MSL):
    # listed out of order: the take-off must map to the first waypoint *flown* (FirstWaypoint)
    return cmasi.MissionCommand(
        VehicleID=7,
        CommandID=42,
        FirstWaypoint=1,
        WaypointList=[
            wp(2, 3, 2000.0, tasks=[5]),
            wp(1, 2, 1000.0, alt=150.0, alt_type=alt_type, tasks=[5]),
            wp(3, 3, 3000.0, tasks=[5]),
        ],
    )


def ne(lat, lon):
    return LocalFrame(LAUNCH.lat, LAUNCH.lon).to_ne(lat, lon)


# -- take-off ------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("alt_type", "frame"),
    [(MSL, mav.MAV_FRAME_GLOBAL_INT), (AGL, mav.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT)],
)
def test_takeoff_goes_first_to_the_first_waypoint_altitude_in_its_frame(alt_type, frame):
    cmd = command(alt_type)
    plain = mission_items(cmd)
    plain_commands = [i.command for i in plain.items]
    plain_map = dict(plain.waypoint_of_seq)
    item = fe.takeoff_item(cmd.WaypointList[1], LAUNCH, ARDUPILOT)
    m = fe.with_takeoff(plain, cmd, item)
    assert [i.command for i in m.items] == [mav.MAV_CMD_NAV_TAKEOFF, *plain_commands]
    assert [i.seq for i in m.items] == list(range(len(m.items)))
    assert [i.current for i in m.items] == [1] + [0] * len(plain_commands)
    t = m.items[0]
    assert (t.frame, t.z, t.param1) == (frame, 150.0, fe.TAKEOFF_PITCH_DEG)
    north, east = ne(t.lat, t.lon)  # climb-out point ahead on the runway (east)
    assert abs(north) < 1.0 and east == pytest.approx(fe.CLIMB_OUT_M, abs=1.0)
    # the seq map moves one on; the take-off shows waypoint 1 but not its task
    assert m.waypoint_of_seq[0] == 1 and m.tasks_at(0) == [] and m.tasks_at(1) == [5]
    assert {s + 1: n for s, n in plain_map.items()} == {
        s: n for s, n in m.waypoint_of_seq.items() if s
    }
    last = len(m.items) - 1
    assert m.waypoint_of_seq[last] == 3 and m.tasks_at(last) == [5]


def test_takeoff_on_px4_leaves_the_pitch_to_the_autopilot():
    cmd = command()
    item = fe.takeoff_item(cmd.WaypointList[1], LAUNCH, PX4)
    assert math.isnan(item.param1) and math.isnan(item.param4)
    assert item.command == mav.MAV_CMD_NAV_TAKEOFF and item.z == 150.0


def test_takeoff_after_ardupilot_home_is_item_1():
    cmd = command()
    m = fe.with_takeoff(
        mission_items(cmd), cmd, fe.takeoff_item(cmd.WaypointList[1], LAUNCH, ARDUPILOT)
    )
    h = m.with_home(home_item(251800000, -808600000, 1.5))
    assert [i.command for i in h.items[:2]] == [mav.MAV_CMD_NAV_WAYPOINT, mav.MAV_CMD_NAV_TAKEOFF]
    assert h.first_seq == 1 and h.waypoint_of_seq[1] == 1 and h.tasks_at(1) == []
    assert h.tasks_at(2) == [5]


# -- landing -------------------------------------------------------------------------------
@pytest.mark.parametrize("autopilot", [ARDUPILOT, PX4])
def test_landing_mission_approaches_along_the_launch_heading(autopilot):
    m = fe.landing_mission(7, 99, LAUNCH, autopilot)
    assert [i.command for i in m.items] == [
        mav.MAV_CMD_DO_LAND_START,
        mav.MAV_CMD_NAV_WAYPOINT,
        mav.MAV_CMD_NAV_LAND,
    ]
    assert [i.seq for i in m.items] == [0, 1, 2] and m.items[0].current == 1
    assert all(i.frame == mav.MAV_FRAME_GLOBAL_INT for i in m.items)  # MSL: home-independent
    start, approach, land = m.items
    assert ne(start.lat, start.lon) == pytest.approx((0.0, 0.0), abs=0.05)
    assert ne(land.lat, land.lon) == pytest.approx((0.0, 0.0), abs=0.05)
    assert land.z == LAUNCH.alt_m
    north, east = ne(approach.lat, approach.lon)  # behind the launch point: west of it
    assert abs(north) < 1.0 and east == pytest.approx(-fe.APPROACH_DISTANCE_M, abs=1.0)
    assert approach.z == LAUNCH.alt_m + fe.APPROACH_HEIGHT_M
    assert (m.vehicle_id, m.command_id) == (7, 99)
    assert all(m.waypoint_of_seq[s] == 0 and m.tasks_at(s) == [] for s in range(3))
    if autopilot == PX4:
        assert math.isnan(land.param4)
    else:
        assert land.param4 == 0.0
        h = m.with_home(home_item(251800000, -808600000, 1.5))
        assert [i.command for i in h.items[1:]] == [i.command for i in m.items]


def test_launch_point_offsets_follow_the_heading():
    lat, lon, alt = fe.Launch(0.0, 0.0, 10.0, 180.0).point(-100.0, 5.0)  # behind a south heading
    north, east = LocalFrame(0.0, 0.0).to_ne(lat, lon)
    assert (north, east, alt) == pytest.approx((100.0, 0.0, 15.0), abs=1e-6)


# -- the ground rule ---------------------------------------------------------------------------
def state(alt, alt_type=MSL, airspeed=0.0, groundspeed=0.0):
    return cmasi.AirVehicleState(
        ID=1,
        Airspeed=airspeed,
        Groundspeed=groundspeed,
        Location=cmasi.Location3D(Latitude=1.0, Longitude=2.0, Altitude=alt, AltitudeType=alt_type),
    )


def test_ground_rule():
    assert state_on_ground(state(0.0), 19.0)
    assert state_on_ground(state(1.5, AGL), 19.0)
    assert state_on_ground(state(0.0, groundspeed=5.0), 19.0)  # taxiing
    # OpenUxAS's example states: Airspeed 0 at 100 m MSL is an aircraft in the air
    assert not state_on_ground(state(100.0), 19.0)
    assert not state_on_ground(state(0.0, airspeed=22.0), 19.0)  # flying low, fast
    assert not state_on_ground(state(30.0, AGL), 19.0)


def test_scenario_vehicles_on_the_ground(tmp_path):
    scenario = load_scenario(ASSIGN)
    assert ground_start_ids(scenario) == []
    assert not any(s.on_ground for s in sim_specs(scenario))
    for s in scenario.objects(cmasi.EntityState):
        if s.ID == 2:
            s.Location.Altitude = 0.0
    assert ground_start_ids(scenario) == [2]
    specs = {s.id: s for s in sim_specs(scenario)}
    assert not specs[1].on_ground and specs[1].initial.alt_m == 100.0
    two = specs[2]
    assert two.on_ground and (two.initial.alt_m, two.initial.ground_alt_m) == (0.0, 0.0)
    lat, _lon, alt, _heading = launch_points(scenario)[2]
    assert alt == 0.0 and lat == two.initial.lat_deg


def test_toml_on_ground_starts_it_on_the_ground_under_its_state():
    base = replace(vehicles.default_spec(3), on_ground=True)
    spec = _on_ground(base, state(100.0))
    assert spec.on_ground and spec.initial.alt_m == 0.0 and spec.initial.airspeed_mps is None
    assert spec.initial.lat_deg == base.initial.lat_deg


# -- end-policy decisions --------------------------------------------------------------------
def test_needs_takeoff():
    assert fe.needs_takeoff(fe.ON_GROUND, False, 3)  # the vehicle's word wins
    assert fe.needs_takeoff(fe.TAKEOFF, False, 1)  # still rolling: a new plan keeps the take-off
    assert not fe.needs_takeoff(fe.IN_AIR, True, 0)
    assert not fe.needs_takeoff(fe.LANDING, True, 0)
    assert fe.needs_takeoff(fe.LANDED_UNDEFINED, True, 0)  # nothing heard: the scenario's
    assert not fe.needs_takeoff(fe.LANDED_UNDEFINED, True, 1)
    assert not fe.needs_takeoff(fe.LANDED_UNDEFINED, False, 0)


def test_plan_finished_per_vehicle_and_for_idle_ones():
    assigned = {10: 1, 11: 1, 12: 2}
    done = {10, 11}.__contains__
    assert fe.plan_finished(1, assigned, done)
    assert not fe.plan_finished(2, assigned, done)
    assert not fe.plan_finished(3, assigned, done)  # no tasks: waits for the whole flight
    assert fe.plan_finished(3, assigned, {10, 11, 12}.__contains__)
    assert not fe.plan_finished(3, {}, done)  # no plan yet


def test_on_ground_disarmed():
    assert fe.on_ground_disarmed(fe.ON_GROUND, 0, 0.0)
    assert not fe.on_ground_disarmed(fe.ON_GROUND, fe.MAV_MODE_FLAG_SAFETY_ARMED, 0.0)
    assert not fe.on_ground_disarmed(fe.LANDING, 0, 0.0)
    assert fe.on_ground_disarmed(fe.LANDED_UNDEFINED, 0, 0.2)
    assert not fe.on_ground_disarmed(fe.LANDED_UNDEFINED, 0, 20.0)


def test_policy_is_checked_and_is_a_cli_option():
    with pytest.raises(ValueError, match="not one of loiter, rtl, land"):
        fe.check_policy("crash")
    p = make_parser()
    assert p.parse_args(["fly", "x.xml"]).end == "loiter"
    assert p.parse_args(["connect", "udpin://127.0.0.1:1", "x.xml", "--end", "land"]).end == "land"
    with pytest.raises(SystemExit) as exc:
        p.parse_args(["fly", "x.xml", "--end", "crash"])
    assert exc.value.code == 2


class FakeFleet:
    def __init__(self, links):
        self.links, self.commands = links, []

    async def fly(self, cmd, fence=None):  # Fleet.fly: the plain translation
        self.commands.append(cmd)
        return await self.links[cmd.VehicleID].fly(mission_items(cmd), fence)


class FakeLink:
    def __init__(self, vid, autopilot=ARDUPILOT):
        self.assembler = SimpleNamespace(
            landed_state=fe.LANDED_UNDEFINED, base_mode=128, autopilot=autopilot
        )
        self.last_state = None
        self.vid = vid
        self.flown, self.commands = [], []

    async def fly(self, mission, fence=None, respect_autopilot=True):
        self.flown.append(mission)
        return SimpleNamespace(items=len(mission.items), dropped=[])

    async def command_long(self, command, *params):
        self.commands.append(command)


def flying(vid, landed_state, armed=True, groundspeed=22.0, airspeed=22.0):
    return cmasi.AirVehicleState(
        ID=vid,
        Airspeed=airspeed,
        Groundspeed=groundspeed,
        Heading=90.0,
        Location=cmasi.Location3D(Latitude=LAUNCH.lat, Longitude=LAUNCH.lon, Altitude=1.0),
    )


def make_end(policy, links, ground_ids=()):
    events = []
    end = fe.FlightEnd(
        policy,
        ground_ids=ground_ids,
        launches={v: LAUNCH for v in links},
        link_of=links.get,
        event=lambda text, level="INFO", vehicle=None: events.append((vehicle, level, text)),
        next_command=iter(range(1000, 2000)).__next__,
        uploading={},
        pending={},
    )
    return end, events


def see(end, link, landed_state, armed, groundspeed=22.0):
    link.assembler.landed_state = landed_state
    link.assembler.base_mode = 128 if armed else 0
    end.see_state(flying(link.vid, landed_state, groundspeed=groundspeed))


def progress(assigned, done):
    p = Progress()
    p.take_plan(assigned)
    for t in done:
        p.completed[t] = 0
    return p


def test_land_ends_the_flight_only_when_every_vehicle_is_down_and_disarmed():
    async def run():
        links = {1: FakeLink(1), 2: FakeLink(2, PX4)}
        end, events = make_end("land", links)
        for link in links.values():
            see(end, link, fe.IN_AIR, armed=True)
        # vehicle 1's tasks are done, vehicle 2's are not: only 1 starts landing
        assert not end.finished([1, 2], progress({10: 1, 20: 2}, {10}))
        await asyncio.sleep(0)
        assert end.holds(1) and not end.holds(2)
        assert [i.command for i in links[1].flown[0].items][-1] == fe.MAV_CMD_NAV_LAND
        assert not links[2].flown
        p = progress({10: 1, 20: 2}, {10, 20})
        assert not end.finished([1, 2], p)
        await asyncio.sleep(0)
        assert links[2].flown and math.isnan(links[2].flown[0].items[-1].param4)  # PX4 form
        see(end, links[1], fe.ON_GROUND, armed=False, groundspeed=0.0)
        assert end.landed(1) and not end.finished([1, 2], p)
        see(end, links[2], fe.LANDING, armed=True)
        assert not end.finished([1, 2], p)
        see(end, links[2], fe.ON_GROUND, armed=False, groundspeed=0.0)
        assert end.finished([1, 2], p)
        assert end.json_of(2) == {"End": "land", "Landed": True}
        texts = [t for _, _, t in events]
        assert texts.count("vehicle 1: landed and disarmed") == 1
        assert "vehicle 2: landing" in texts
        assert any(
            t.startswith("vehicle 2: plan flown, landing at the launch point") for t in texts
        )
        await end.close()

    asyncio.run(run())


def test_rtl_sends_return_to_launch_then_ends_and_loiter_changes_nothing():
    async def run():
        links = {1: FakeLink(1)}
        end, events = make_end("rtl", links)
        see(end, links[1], fe.IN_AIR, armed=True)
        p = progress({10: 1}, {10})
        assert not end.finished([1], p)  # the command has not gone out yet
        await asyncio.sleep(0)
        assert links[1].commands == [fe.MAV_CMD_NAV_RETURN_TO_LAUNCH]
        assert end.finished([1], p) and end.json_of(1) == {"End": "rtl", "Landed": False}
        loiter, _ = make_end("loiter", links)
        assert loiter.finished([1], p) and not loiter.holds(1)
        assert not loiter.finished([1], progress({10: 1}, {}))
        await end.close()

    asyncio.run(run())


def test_take_off_is_added_for_a_vehicle_on_the_ground_only():
    async def run():
        links = {7: FakeLink(7)}
        fleet = FakeFleet(links)
        end, events = make_end("land", links, ground_ids=[7])
        links[7].last_state = flying(7, fe.ON_GROUND, groundspeed=0.0)
        await end.fly(fleet, command(), None)
        first = links[7].flown[-1].items[0]
        assert first.command == mav.MAV_CMD_NAV_TAKEOFF and first.z == 150.0
        assert end.launch[7].heading_deg == 90.0 and end.launch[7].alt_m == 1.0
        assert any("take-off to 150 m (MSL)" in t for _, _, t in events)
        links[7].assembler.landed_state = fe.IN_AIR  # a re-plan in flight: no take-off
        await end.fly(fleet, command(), None)
        assert links[7].flown[-1].items[0].command != mav.MAV_CMD_NAV_TAKEOFF
        air = {8: FakeLink(8)}
        end, _ = make_end("land", air, ground_ids=[])
        await end.fly(FakeFleet(air), command().with_changes(VehicleID=8), None)
        assert air[8].flown[-1].items[0].command != mav.MAV_CMD_NAV_TAKEOFF

    asyncio.run(run())


def test_station_stops_plan_uploads_once_a_vehicle_ends_and_reports_it(tmp_path):
    from gcs.fly_command import flight_json
    from gcs.station import Station
    from tests.unit.test_gcs_vehicle_commands import FakeFleet as StationFleet
    from tests.unit.test_gcs_vehicle_commands import _mission, _scenario

    async def body():
        scenario = load_scenario(_scenario(tmp_path))
        station = Station(scenario, say=lambda _t: None, end="land")
        station.fleet = StationFleet(station.vehicles)
        first = _mission(1, 5, 1, 2)
        station._queue(first)
        await asyncio.gather(*station._uploading.values())
        assert station.fleet.flown == [first]
        ended = asyncio.get_running_loop().create_future()
        ended.set_result(None)
        station.ends._ending[1] = ended  # vehicle 1's end has begun
        station._queue(_mission(1, 6, 1, 2))  # e.g. a WPM's next segment
        await asyncio.gather(*station._uploading.values())
        assert station.fleet.flown == [first]
        rows = {v["ID"]: v for v in flight_json(station)["Vehicles"]}
        assert rows[1]["End"] == "land" and rows[1]["Landed"] is False

    asyncio.run(body())


def test_assembler_keeps_the_landed_state():
    from gcs.telemetry import TelemetryAssembler

    a = TelemetryAssembler(1)
    assert a.landed_state == fe.LANDED_UNDEFINED
    a.feed("EXTENDED_SYS_STATE", {"vtol_state": 0, "landed_state": fe.TAKEOFF})
    assert a.landed_state == fe.TAKEOFF


def test_landing_point_of_an_external_vehicle_is_its_home():
    async def run():
        links = {1: FakeLink(1), 2: FakeLink(2)}
        end, _ = make_end("land", links)
        end.home_is_launch = True  # gcs connect: a real autopilot's home is where it armed
        links[1].assembler.home = {
            "latitude": 251900000,
            "longitude": -808700000,
            "altitude": 312500,
        }
        links[2].assembler.home = {}  # not heard: the scenario's start
        for link in links.values():
            see(end, link, fe.IN_AIR, armed=True)
        assert not end.finished([1, 2], progress({10: 1, 20: 2}, {10, 20}))
        await asyncio.sleep(0)
        land = links[1].flown[0].items[-1]
        assert (land.x, land.y, land.z) == (251900000, -808700000, 312.5)
        land = links[2].flown[0].items[-1]
        assert (land.lat, land.lon, land.z) == pytest.approx((LAUNCH.lat, LAUNCH.lon, LAUNCH.alt_m))
        await end.close()

    asyncio.run(run())
