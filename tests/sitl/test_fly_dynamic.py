"""`gcs fly` with what moves in flight: a target no request names cruises along its heading, a
MissionCommand a service broadcasts mid-flight replaces a vehicle's mission, and a
SpeedOverrideAction changes a vehicle's airspeed; the sim flown as a child process over UDP.

The scenario (a message folder built from LMCP objects): vehicle 1 with a PointSearch 4 km
north, vehicle 2 (1.5 km west) named by no request, heading 60°."""

from __future__ import annotations

import asyncio
import copy
import math
from pathlib import Path

import pytest
from shapely.geometry import LineString, Point

from gcs.fly_command import flight_json, free_udp_port, summary_table
from gcs.scenario_vehicles import sim_specs
from gcs.station import Station
from services.geometry.frame import LocalFrame
from services.messages import cmasi, read_xml, uxnative, write_xml
from services.scenario import Scenario, load_scenario
from services.service import Service
from sim.runner import SimProcess
from tests.conftest import ROOT

DEMO_MESSAGES = ROOT / "gcs/demo/MessagesToSend"
SPEEDUP = 100.0
TARGET_HEADING = 60.0
TASK = 10


def _scenario(tmp: Path) -> Path:
    folder = tmp / "scenario"
    folder.mkdir()
    config = read_xml(DEMO_MESSAGES / "AirVehicleConfiguration_V1.xml")
    state = read_xml(DEMO_MESSAGES / "AirVehicleState_V1.xml")
    search = read_xml(DEMO_MESSAGES / "PointSearchTask_10.xml")
    frame = LocalFrame(state.Location.Latitude, state.Location.Longitude)
    target_config = copy.deepcopy(config)
    target_config.ID, target_config.Label = 2, "target"
    target = copy.deepcopy(state)
    target.ID, target.Heading, target.Course = 2, TARGET_HEADING, TARGET_HEADING
    target.Location.Latitude, target.Location.Longitude = frame.to_latlon(0.0, -1500.0)
    search.TaskID = TASK
    lat, lon = frame.to_latlon(4000.0, 0.0)
    search.SearchLocation.Latitude, search.SearchLocation.Longitude = lat, lon
    request = cmasi.AutomationRequest(EntityList=[1], TaskList=[TASK])
    for name, obj in (
        ("AirVehicleConfiguration_V1", config),
        ("AirVehicleConfiguration_V2", target_config),
        ("AirVehicleState_V1", state),
        ("AirVehicleState_V2", target),
        ("PointSearchTask_10", search),
        ("AutomationRequest", request),
    ):
        (folder / f"{name}.xml").write_text(write_xml(obj))
    return folder


class Injector(Service):
    """A test service: records every AirVehicleState, and ``delay_ms`` after vehicle 1 first
    reports a waypoint of its plan, publishes what ``make(state)`` gives."""

    TYPE_NAME = "TestInjector"

    def __init__(self, context, make, delay_ms: int) -> None:
        super().__init__(context)
        self.make = make
        self.delay_ms = delay_ms
        self.states: list[tuple[int, cmasi.AirVehicleState]] = []
        self.published: list[tuple[int, object]] = []

    def start(self) -> None:
        self.on(cmasi.AirVehicleState, self._state)

    def _state(self, state: cmasi.AirVehicleState) -> None:
        self.states.append((self.now_ms(), state))
        if state.ID == 1 and state.CurrentWaypoint and not self.published:
            self.published.append((-1, None))
            self.call_later(self.delay_ms, lambda: self._inject(state))

    def _inject(self, state: cmasi.AirVehicleState) -> None:
        msg = self.make(state)
        self.published[:] = [(self.now_ms(), msg)]
        self.publish(msg)


def _fly(scenario: Scenario, *services: Service, timeout_s: float = 60.0):
    station = Station(scenario, speedup=SPEEDUP)  # events on stderr: shown on failure
    for service in services:
        station.bus.add(service)
    seen = []
    station.bus.observers.append(seen.append)
    port = free_udp_port()
    with SimProcess(sim_specs(scenario), gcs_port=port, speedup=SPEEDUP):
        ok = asyncio.run(station.fly([f"udpin://127.0.0.1:{port}"], timeout_s))
    return station, ok, seen


def _ne(frame, lat: float, lon: float) -> tuple[float, float]:
    return frame.to_ne(lat, lon)


def _check_no_errors(station: Station) -> None:
    out = flight_json(station)
    assert station.errors == [], station.errors
    assert [e for e in out["Events"] if e["level"] == "ERROR"] == []
    errors = [s for s in out["ServiceStatuses"] if s["StatusType"] == "Error"]
    assert errors == []


@pytest.mark.timeout(120)
def test_a_vehicle_no_request_names_flies_its_heading_while_the_other_completes_its_task(
    tmp_path,
):
    scenario = load_scenario(_scenario(tmp_path))
    station, ok, seen = _fly(scenario)
    assert ok, summary_table(station)
    assert station.progress.assigned == {TASK: 1} and TASK in station.progress.completed
    frame = scenario.context.frame
    (cruise,) = [
        e.msg for e in seen if isinstance(e.msg, cmasi.MissionCommand) and e.sender == "gcs"
    ]
    assert cruise.VehicleID == 2
    (edge,) = cruise.WaypointList
    start = scenario.objects(cmasi.AirVehicleState)[1].Location
    s_n, s_e = _ne(frame, start.Latitude, start.Longitude)
    e_n, e_e = _ne(frame, edge.Latitude, edge.Longitude)
    assert math.degrees(math.atan2(e_e - s_e, e_n - s_n)) == pytest.approx(TARGET_HEADING, abs=0.1)
    assert math.dist((s_n, s_e), (e_n, e_e)) > 3500  # the map's edge, 2 km past the scenario
    track = station.vehicles[2].track
    (_, lat0, lon0, _), (_, lat1, lon1, _) = track[0], track[-1]
    n0, e0 = _ne(frame, lat0, lon0)
    n1, e1 = _ne(frame, lat1, lon1)
    flown = math.dist((n0, e0), (n1, e1))
    bearing = math.degrees(math.atan2(e1 - e0, n1 - n0))
    print(f"target flew {flown:.0f} m on a bearing of {bearing:.1f}°")
    assert flown >= 1000
    assert abs((bearing - TARGET_HEADING + 180) % 360 - 180) <= 10
    out = {v["ID"]: v for v in flight_json(station)["Vehicles"]}
    assert (out[2]["Uploads"], out[2]["Replacements"]) == (1, 0)
    assert (out[1]["Uploads"], out[1]["Replacements"]) == (1, 0)
    on_task = flight_json(station)["OnTask"]
    assert [(r["TaskID"], r["VehicleID"]) for r in on_task] == [(TASK, 1)]
    assert on_task[0]["Left_ms"] is not None and on_task[0]["Start_ms"] < on_task[0]["Left_ms"]
    _check_no_errors(station)


def _replacement(frame):
    """From vehicle 1's position: four waypoints 1.2 km to its east, then north, on task."""

    def make(state: cmasi.AirVehicleState) -> cmasi.MissionCommand:
        n, e = _ne(frame, state.Location.Latitude, state.Location.Longitude)
        points = [(n, e + 1200.0), (n + 600.0, e + 1400.0), (n + 1200.0, e + 1400.0)]
        points.append((n + 1800.0, e + 1400.0))
        wps = []
        for k, (pn, pe) in enumerate(points):
            lat, lon = frame.to_latlon(pn, pe)
            number = 9001 + k
            wps.append(
                cmasi.Waypoint(
                    Number=number,
                    NextWaypoint=min(number + 1, 9004),
                    Latitude=lat,
                    Longitude=lon,
                    Altitude=state.Location.Altitude,
                    Speed=22.0,
                    AssociatedTasks=[TASK] if k < 3 else [],
                )
            )
        return cmasi.MissionCommand(
            CommandID=7001, VehicleID=1, WaypointList=wps, FirstWaypoint=9001
        )

    return make


@pytest.mark.timeout(120)
def test_a_mission_broadcast_mid_flight_replaces_the_vehicles_mission_and_is_flown(tmp_path):
    scenario = load_scenario(_scenario(tmp_path))
    frame = scenario.context.frame
    injector = Injector(scenario.context, _replacement(frame), delay_ms=20_000)
    station, ok, _ = _fly(scenario, injector)
    assert ok, summary_table(station)
    ((t_sent, replacement),) = injector.published
    out = {v["ID"]: v for v in flight_json(station)["Vehicles"]}
    assert (out[1]["Uploads"], out[1]["Replacements"]) == (2, 1)
    assert (out[2]["Uploads"], out[2]["Replacements"]) == (1, 0)
    assert station.vehicles[1].uploads[-1].command_id == 7001
    reached = station.fleet.vehicles[1].progress.waypoints_reached
    assert {9001, 9002, 9003} <= set(reached), reached
    flown = LineString(
        [_ne(frame, lat, lon) for t, lat, lon, _ in station.vehicles[1].track if t >= t_sent]
    )
    # reached (MISSION_ITEM_REACHED, above), and flown past within twice the 30 m acceptance
    # radius: the autopilot turns for the next leg before it is over the point
    for wp in replacement.WaypointList[:3]:
        closest = flown.distance(Point(_ne(frame, wp.Latitude, wp.Longitude)))
        print(f"waypoint {wp.Number}: flown within {closest:.1f} m")
        assert closest < 60, (wp.Number, closest)
    assert station.progress.completed[TASK] > t_sent  # completed on the new waypoints
    _check_no_errors(station)


def _speed_override(speed: float):
    def make(state: cmasi.AirVehicleState) -> cmasi.VehicleActionCommand:
        action = uxnative.SpeedOverrideAction(VehicleID=1, Speed=speed)
        return cmasi.VehicleActionCommand(CommandID=1, VehicleID=1, VehicleActionList=[action])

    return make


@pytest.mark.timeout(120)
def test_a_speed_override_changes_the_vehicles_airspeed(tmp_path):
    scenario = load_scenario(_scenario(tmp_path))
    injector = Injector(scenario.context, _speed_override(28.0), delay_ms=5_000)
    station, ok, _ = _fly(scenario, injector)
    assert ok, summary_table(station)
    ((t_sent, _),) = injector.published
    assert station.commands.speeds_sent == {1: [28.0]}
    settled = [s.Airspeed for t, s in injector.states if s.ID == 1 and t >= t_sent + 30_000]
    before = [s.Airspeed for t, s in injector.states if s.ID == 1 and t < t_sent]
    other = [s.Airspeed for t, s in injector.states if s.ID == 2 and t >= t_sent + 30_000]
    print(f"airspeed before {before[-1]:.2f}, settled {min(settled):.2f}..{max(settled):.2f}")
    assert len(settled) > 20
    assert abs(before[-1] - 22.0) < 1.0
    assert all(abs(a - 28.0) < 1.0 for a in settled)
    assert all(abs(a - 22.0) < 1.0 for a in other)  # the other vehicle is untouched
    _check_no_errors(station)
