"""The services' commands reaching the vehicles, without a network: VehicleActionCommands
translated to MAVLink (gcs.vehicle_commands) with a fake link, and the station's routing of
in-flight MissionCommands and VehicleActionCommands with a fake fleet."""

from __future__ import annotations

import asyncio
from pathlib import Path
from types import SimpleNamespace

import pytest
from pymavlink.dialects.v20 import common as mav

from gcs.fly_command import flight_json
from gcs.mission_items import mission_items
from gcs.station import Station
from gcs.vehicle_commands import (
    LOITER_WAYPOINT,
    VehicleCommands,
    loiter_mission,
    speed_command,
)
from gcs.vehicle_link import LinkError, UploadReport
from services.geometry.frame import LocalFrame
from services.messages import cmasi, impact, uxnative, uxtask, write_xml
from services.scenario import load_scenario

FRAME = LocalFrame(45.0, -120.0)


def _loc(north: float, east: float, alt: float = 250.0) -> cmasi.Location3D:
    lat, lon = FRAME.to_latlon(north, east)
    return cmasi.Location3D(Latitude=lat, Longitude=lon, Altitude=alt)


class FakeLink:
    """A vehicle link that records COMMAND_LONGs; ``gate`` holds each one in flight."""

    def __init__(self, vid: int, fail: bool = False) -> None:
        self.entity_id = vid
        self.sent: list[tuple[int, tuple[float, ...]]] = []
        self.in_flight = 0
        self.most_in_flight = 0
        self.gate: asyncio.Event | None = None
        self.fail = fail
        self.flying = False
        self.assembler = SimpleNamespace(mission_lost=False)
        self.progress = SimpleNamespace(waypoints_reached=[])

    async def command_long(self, command: int, *params: float) -> None:
        self.in_flight += 1
        self.most_in_flight = max(self.most_in_flight, self.in_flight)
        try:
            if self.gate is not None:
                await self.gate.wait()
            if self.fail:
                raise LinkError(f"vehicle {self.entity_id}: command {command}: no answer")
            self.sent.append((command, params))
        finally:
            self.in_flight -= 1


class Rig:
    """VehicleCommands over fake links, recording uploads and events."""

    def __init__(self, *vids: int) -> None:
        self.links = {v: FakeLink(v) for v in vids}
        self.uploads: list[cmasi.MissionCommand] = []
        self.events: list[tuple[str, str, int | None]] = []
        ids = iter(range(900, 1000))
        self.commands = VehicleCommands(
            FRAME,
            self.links.get,
            self.uploads.append,
            lambda text, level, vehicle: self.events.append((text, level, vehicle)),
            lambda: next(ids),
        )

    async def settle(self) -> None:
        for _ in range(20):
            await asyncio.sleep(0)


def _speed(vid: int, speed: float, via: int | None = None) -> cmasi.VehicleActionCommand:
    return cmasi.VehicleActionCommand(
        VehicleID=via if via is not None else vid,
        VehicleActionList=[uxnative.SpeedOverrideAction(VehicleID=vid, Speed=speed)],
    )


def _loiter(vid: int, north: float, east: float, radius: float = 300.0, tasks=(7,)):
    action = cmasi.LoiterAction(
        LoiterType=cmasi.LoiterType.Circular,
        Radius=radius,
        Duration=-1,
        Location=_loc(north, east),
        AssociatedTaskList=list(tasks),
    )
    return cmasi.VehicleActionCommand(VehicleID=vid, VehicleActionList=[action])


# -- speed overrides ------------------------------------------------------------------------------
def test_a_speed_override_is_do_change_speed_in_airspeed_keeping_the_throttle():
    assert speed_command(27.5) == (mav.MAV_CMD_DO_CHANGE_SPEED, (0.0, 27.5, -1.0))
    assert mav.MAV_CMD_DO_CHANGE_SPEED == 178

    async def body():
        rig = Rig(1)
        rig.commands.handle(_speed(1, 27.5))
        await rig.settle()
        return rig

    rig = asyncio.run(body())
    assert rig.links[1].sent == [(178, (0.0, 27.5, -1.0))]
    assert rig.commands.speeds_sent == {1: [27.5]}
    assert [(lvl, v) for _, lvl, v in rig.events] == [("INFO", 1)]


def test_speed_overrides_coalesce_per_vehicle_one_in_flight_the_latest_wins():
    async def body():
        rig = Rig(1, 2)
        gate = asyncio.Event()
        rig.links[1].gate = gate
        rig.commands.handle(_speed(1, 25.0))
        await rig.settle()
        for s in (26.0, 27.0, 28.0):  # while 25 is in flight: only the latest counts
            rig.commands.handle(_speed(1, s))
        rig.commands.handle(_speed(2, 30.0))  # another vehicle is not held up
        await rig.settle()
        assert rig.links[2].sent == [(178, (0.0, 30.0, -1.0))]
        gate.set()
        await rig.settle()
        return rig

    rig = asyncio.run(body())
    assert [p[1] for _, p in rig.links[1].sent] == [25.0, 28.0]
    assert rig.links[1].most_in_flight == 1


def test_a_speed_within_the_tolerance_of_the_last_sent_is_not_sent_again():
    async def body():
        rig = Rig(1)
        for s in (25.0, 25.2, 24.75, 25.31, 25.5):
            rig.commands.handle(_speed(1, s))
            await rig.settle()
        return rig

    rig = asyncio.run(body())
    assert rig.commands.speeds_sent[1] == [25.0, 25.31]


def test_the_override_goes_to_the_actions_vehicle_and_bad_speeds_are_ignored():
    async def body():
        rig = Rig(1, 2)
        rig.commands.handle(_speed(2, 24.0, via=1))
        rig.commands.handle(_speed(1, 0.0))
        rig.commands.handle(_speed(1, -5.0))
        await rig.settle()
        return rig

    rig = asyncio.run(body())
    assert rig.commands.speeds_sent == {2: [24.0]} and rig.links[1].sent == []


def test_a_refused_speed_is_a_warning_and_the_next_override_tries_again():
    async def body():
        rig = Rig(1)
        rig.links[1].fail = True
        rig.commands.handle(_speed(1, 26.0))
        await rig.settle()
        rig.links[1].fail = False
        rig.commands.handle(_speed(1, 26.0))
        await rig.settle()
        return rig

    rig = asyncio.run(body())
    assert rig.links[1].sent == [(178, (0.0, 26.0, -1.0))]
    levels = [lvl for _, lvl, _ in rig.events]
    assert levels == ["WARNING", "INFO"] and "not set" in rig.events[0][0]


# -- loiters --------------------------------------------------------------------------------------
def test_a_loiter_is_a_one_waypoint_mission_on_task_straight_onto_its_circle():
    action = _loiter(3, 1000.0, -500.0, radius=350.0, tasks=(7, 8)).VehicleActionList[0]
    cmd = loiter_mission(3, action, 41)
    assert (cmd.CommandID, cmd.VehicleID, cmd.FirstWaypoint) == (41, 3, LOITER_WAYPOINT)
    (wp,) = cmd.WaypointList
    assert wp.Number == LOITER_WAYPOINT and wp.AssociatedTasks == [7, 8]
    assert FRAME.to_ne(wp.Latitude, wp.Longitude) == pytest.approx((1000.0, -500.0), abs=0.01)
    assert wp.Altitude == 250.0
    mission = mission_items(cmd)
    first = mission.items[0]
    assert first.command == mav.MAV_CMD_NAV_LOITER_UNLIM and first.param3 == 350.0
    assert (first.lat, first.lon) == pytest.approx((wp.Latitude, wp.Longitude), abs=1e-7)
    assert mission.tasks_at(0) == [7, 8]  # MISSION_CURRENT on the loiter maps to the tasks


def test_a_loiter_is_uploaded_again_only_when_it_moved_50_m_or_its_radius_or_tasks_changed():
    rig = Rig(1)
    c = rig.commands
    c.handle(_loiter(1, 0.0, 0.0))
    c.handle(_loiter(1, 30.0, 30.0))  # 42 m
    c.handle(_loiter(1, 0.0, 49.0))
    assert len(rig.uploads) == 1
    c.handle(_loiter(1, 0.0, 51.0))
    assert len(rig.uploads) == 2
    c.handle(_loiter(1, 0.0, 60.0, radius=400.0))
    c.handle(_loiter(1, 0.0, 60.0, radius=400.0, tasks=(9,)))
    c.handle(_loiter(2, 0.0, 60.0, radius=400.0, tasks=(9,)))  # per vehicle
    assert [(u.VehicleID, u.CommandID) for u in rig.uploads] == [
        (1, 900),
        (1, 901),
        (1, 902),
        (1, 903),
        (2, 904),
    ]
    assert rig.uploads[2].VehicleActionList[0].Radius == 400.0
    assert rig.uploads[3].WaypointList[0].AssociatedTasks == [9]


# -- what the aircraft cannot fly -----------------------------------------------------------------
def test_gimbal_actions_are_counted_and_reported_once_per_vehicle_other_actions_warned_once():
    rig = Rig(1, 2)
    gimbal = [
        cmasi.GimbalAngleAction(PayloadID=1, Elevation=-45.0),
        cmasi.GimbalStareAction(PayloadID=1, Starepoint=_loc(0, 0)),
        cmasi.GimbalScanAction(PayloadID=1),
    ]
    rig.commands.handle(cmasi.VehicleActionCommand(VehicleID=1, VehicleActionList=gimbal))
    rig.commands.handle(cmasi.VehicleActionCommand(VehicleID=2, VehicleActionList=gimbal[:1]))
    for _ in range(2):
        rig.commands.handle(
            cmasi.VehicleActionCommand(
                VehicleID=1,
                VehicleActionList=[cmasi.CameraAction(PayloadID=2), cmasi.FlightDirectorAction()],
            )
        )
    warnings = [(t, v) for t, lvl, v in rig.events if lvl == "WARNING"]
    assert len(warnings) == 2
    assert "CameraAction" in warnings[0][0] and "FlightDirectorAction" in warnings[1][0]
    rig.commands.report()
    infos = [(t, v) for t, lvl, v in rig.events if lvl == "INFO"]
    assert [v for _, v in infos] == [1, 2]
    assert infos[0][0].startswith("3 gimbal actions not flown")
    assert infos[1][0].startswith("1 gimbal actions not flown")
    assert rig.uploads == [] and rig.links[1].sent == []


# -- the station's routing, with a fake fleet -----------------------------------------------------
class FakeFleet:
    """Records every MissionCommand flown; ``gate`` holds each upload in flight."""

    def __init__(self, vids) -> None:
        self.vehicles = {v: FakeLink(v) for v in vids}
        self.flown: list[cmasi.MissionCommand] = []
        self.bridges: list = []
        self.gate: asyncio.Event | None = None

    async def fly(self, cmd: cmasi.MissionCommand, fence=None) -> UploadReport:
        if self.gate is not None:
            await self.gate.wait()
        link = self.vehicles[cmd.VehicleID]
        replaced, link.flying = link.flying, True
        self.flown.append(cmd)
        items = len(mission_items(cmd).items)
        return UploadReport(cmd.VehicleID, cmd.VehicleID, cmd.CommandID, items, 0, 0.01, replaced)


def _scenario(tmp: Path, request: bool = True) -> Path:
    """Vehicles 1..3 (3 with a WaypointPlanManager); the request (sent late) names vehicle 1."""
    msgs = tmp / "msgs"
    msgs.mkdir()
    objects = []
    for vid, heading in ((1, 0.0), (2, 90.0), (3, 180.0)):
        objects.append(cmasi.AirVehicleConfiguration(ID=vid, NominalSpeed=22.0))
        state = cmasi.AirVehicleState(
            ID=vid, Location=_loc(vid * 500.0, 0.0), Heading=heading, Airspeed=22.0
        )
        objects.append(state)
    if request:
        objects.append(cmasi.AutomationRequest(EntityList=[1], TaskList=[10]))
    lines = []
    for k, obj in enumerate(objects):
        name = f"{k:02d}_{obj.LMCP_NAME}.xml"
        (msgs / name).write_text(write_xml(obj))
        t = 600_000 if isinstance(obj, cmasi.AutomationRequest) else 100 + k
        lines.append(f'<Message MessageFileName="{name}" SendTime_ms="{t}"/>')
    cfg = tmp / "cfg.xml"
    cfg.write_text(
        '<UxAS EntityID="100" FormatVersion="1.0" EntityType="Aircraft">\n'
        '<Service Type="TaskManagerService"/>\n'
        '<Service Type="AutomationRequestValidatorService"/>\n'
        '<Service Type="WaypointPlanManagerService" VehicleID="3"/>\n'
        '<Service Type="SendMessagesService" PathToMessageFiles="msgs/">\n'
        + "\n".join(lines)
        + "\n</Service>\n</UxAS>\n"
    )
    return cfg


def _mission(vid: int, command_id: int, *numbers: int) -> cmasi.MissionCommand:
    wps = [
        cmasi.Waypoint(
            Number=n,
            NextWaypoint=numbers[min(i + 1, len(numbers) - 1)],
            Speed=22.0,
            **_wp_loc(i * 400.0, 800.0),
        )
        for i, n in enumerate(numbers)
    ]
    return cmasi.MissionCommand(
        CommandID=command_id, VehicleID=vid, WaypointList=wps, FirstWaypoint=numbers[0]
    )


def _wp_loc(north: float, east: float) -> dict:
    loc = _loc(north, east)
    return dict(Latitude=loc.Latitude, Longitude=loc.Longitude, Altitude=loc.Altitude)


def _station(tmp_path: Path, request: bool = True) -> Station:
    station = Station(load_scenario(_scenario(tmp_path, request)), say=lambda _t: None)
    station.fleet = FakeFleet(station.vehicles)
    return station


async def _uploads_done(station: Station) -> None:
    for _ in range(50):
        await asyncio.sleep(0)
    await asyncio.gather(*station._uploading.values())


def test_targets_cruise_on_the_bus_uploaded_directly_or_served_by_their_wpm(tmp_path):
    station = _station(tmp_path)
    seen = []
    station.bus.observers.append(seen.append)

    async def body():
        station._fly_targets()
        await _uploads_done(station)
        direct = [c.VehicleID for c in station.fleet.flown]
        station.bus.run_until(2500)  # vehicle 3's WPM serves its cruise within a second
        await _uploads_done(station)
        return direct

    direct = asyncio.run(body())
    from_gcs = [
        e.msg for e in seen if isinstance(e.msg, cmasi.MissionCommand) and e.sender == "gcs"
    ]
    assert [c.VehicleID for c in from_gcs] == [2, 3]
    assert direct == [2]  # vehicle 1 is named by the request: it waits for its plan
    assert [c.VehicleID for c in station.fleet.flown] == [2, 3]
    wpm_segment = station.fleet.flown[1]
    assert wpm_segment.CommandID != from_gcs[1].CommandID  # the WPM's own segment
    assert wpm_segment.WaypointList[0].VehicleActionList[0].Duration == -1
    texts = [e["text"] for e in station.events if e["vehicle"] == 2]
    assert any("target" in t for t in texts)


def test_a_task_services_mission_is_uploaded_in_flight_the_latest_wins_and_counts_replacements(
    tmp_path,
):
    station = _station(tmp_path)

    async def body():
        station._fly_targets()
        await _uploads_done(station)
        station.bus.publish(_mission(1, 50, 1, 2), sender="WatchTask-10")
        await _uploads_done(station)
        station.fleet.gate = asyncio.Event()
        for cid in (51, 52, 53):  # 51 goes up, 52 is overtaken by 53 while 51 uploads
            station.bus.publish(_mission(1, cid, 1, 2, 3), sender="EscortTask-11")
            await asyncio.sleep(0)
        station.fleet.gate.set()
        await _uploads_done(station)

    asyncio.run(body())
    flown = [(c.VehicleID, c.CommandID) for c in station.fleet.flown]
    assert flown[0][0] == 2 and flown[1:] == [(1, 50), (1, 51), (1, 53)]
    out = {v["ID"]: v for v in flight_json(station)["Vehicles"]}
    assert (out[1]["Uploads"], out[1]["Replacements"]) == (3, 2)
    assert (out[2]["Uploads"], out[2]["Replacements"]) == (1, 0)
    assert (out[3]["Uploads"], out[3]["Replacements"]) == (0, 0)
    assert all(e["level"] != "ERROR" for e in station.events) and station.errors == []


def test_missions_the_station_does_not_upload_directly(tmp_path):
    station = _station(tmp_path)

    async def body():
        bus = station.bus
        bus.publish(_mission(1, 60, 1), sender="gcs")
        bus.publish(_mission(1, 61, 1), sender="PlanBuilderService")
        bus.send(_mission(1, 62, 1), to="TaskManagerService", sender="WatchTask-10")
        bus.publish(_mission(3, 63, 1), sender="WatchTask-10")  # its WPM re-serves it
        bus.publish(_mission(99, 64, 1), sender="WatchTask-10")  # not a fleet vehicle
        bus.publish(cmasi.MissionCommand(CommandID=65, VehicleID=1), sender="WatchTask-10")
        await _uploads_done(station)
        flown_before_wpm = list(station.fleet.flown)
        bus.publish(_mission(1, 66, 1), sender="WaypointPlanManagerService-1")
        await _uploads_done(station)
        return flown_before_wpm

    assert asyncio.run(body()) == []
    assert [c.CommandID for c in station.fleet.flown] == [66]
    warnings = [e for e in station.events if e["level"] == "WARNING"]
    assert len(warnings) == 1 and "no waypoints" in warnings[0]["text"]
    assert warnings[0]["vehicle"] == 1


def test_vehicle_action_commands_from_the_services_reach_the_fleet_vehicle(tmp_path):
    station = _station(tmp_path)

    async def body():
        bus = station.bus
        bus.publish(_speed(1, 28.0), sender="RendezvousTask-12")
        bus.publish(_speed(2, 30.0), sender="gcs")  # the gcs's own: not for it to fly
        bus.publish(_speed(99, 30.0), sender="RendezvousTask-12")
        bus.publish(_loiter(2, 3000.0, 100.0, tasks=(13,)), sender="MultiVehicleWatchTask-13")
        await _uploads_done(station)
        await station.commands.close()

    asyncio.run(body())
    links = station.fleet.vehicles
    assert links[1].sent == [(178, (0.0, 28.0, -1.0))] and links[2].sent == []
    (loiter,) = station.fleet.flown
    assert loiter.VehicleID == 2 and loiter.WaypointList[0].AssociatedTasks == [13]
    assert loiter.CommandID >= 1_000_000_001  # numbered apart from the plans'


def test_the_flight_json_has_events_tasks_active_and_on_task(tmp_path):
    station = _station(tmp_path)

    async def body():
        station.bus.publish(uxtask.TaskActive(TaskID=10, EntityID=1), sender="PointSearch")
        for t, tasks in ((1000, [10]), (2000, [10]), (3000, [])):
            station._state(cmasi.AirVehicleState(ID=1, Time=t, AssociatedTasks=tasks))
        station._state(cmasi.AirVehicleState(ID=2, Time=3500, AssociatedTasks=[10]))
        station._link(SimpleNamespace(kind="lost", entity_id=2, sysid=2, silent_s=3.5))

    asyncio.run(body())
    out = flight_json(station)
    assert out["TasksActive"] == [10]
    assert out["OnTask"] == [
        {"TaskID": 10, "VehicleID": 1, "Start_ms": 1000, "Left_ms": 3000},
        {"TaskID": 10, "VehicleID": 2, "Start_ms": 3500, "Left_ms": None},
    ]
    events = out["Events"]
    assert {tuple(sorted(e)) for e in events} == {("level", "t_ms", "text", "vehicle")}
    assert all(e["level"] in ("INFO", "WARNING", "ERROR") for e in events)
    active = next(e for e in events if "task 10 active" in e["text"])
    assert active["vehicle"] == 1 and active["level"] == "INFO"
    lost = next(e for e in events if "link lost" in e["text"])
    assert lost["vehicle"] == 2 and lost["level"] == "WARNING" and lost["t_ms"] == 3500
    assert {"TasksCompleted", "Vehicles", "AutomationResponses"} <= set(out)
    # per vehicle, additive: its autopilot and last mode ("" for a link with no HEARTBEAT yet)
    assert all({"Autopilot", "Mode", "ID", "Track"} <= set(v) for v in out["Vehicles"])
    assert {(v["Autopilot"], v["Mode"]) for v in out["Vehicles"]} == {("", "")}


def test_a_standing_task_lets_the_flight_finish_once_active_for_the_standing_time(tmp_path):
    station = Station(
        load_scenario(_scenario(tmp_path, request=False)), say=lambda _t: None, standing_s=60
    )
    bus = station.bus
    bus.publish(impact.WatchTask(TaskID=10, WatchedEntityID=3), sender="bus")
    bus.publish(cmasi.PointSearchTask(TaskID=11), sender="bus")
    summary = uxtask.TaskAssignmentSummary(
        TaskList=[
            uxtask.TaskAssignment(TaskID=10, AssignedVehicle=1),
            uxtask.TaskAssignment(TaskID=11, AssignedVehicle=2),
        ]
    )
    bus.publish(summary, sender="AssignmentTreeBranchBoundService")
    assert any("standing tasks [10]" in e["text"] for e in station.events)
    station.clock.set_now(5000)
    bus.publish(uxtask.TaskActive(TaskID=10, EntityID=1), sender="WatchTask-10")
    bus.publish(uxtask.TaskComplete(TaskID=11, EntitiesInvolved=[2]), sender="PointSearch")
    station.clock.set_now(64_999)
    assert not station.finished()
    station.clock.set_now(65_000)
    assert station.finished()
    held = [e for e in station.events if "standing task 10" in e["text"]]
    assert len(held) == 1 and held[0]["vehicle"] == 1 and held[0]["t_ms"] == 65_000
