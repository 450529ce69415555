"""Ground start → take-off → plan → landing, disarmed at the end (issue #14 items 3 and 6):
`gcs fly --end land` of a small generated scenario whose one aircraft stands on the ground (its
AirVehicleState at 0 m, stopped). The gcs arms it and puts a NAV_TAKEOFF before its plan, the
aircraft rolls, climbs, flies to its point search, and once the task is complete the gcs uploads
the landing at the launch point; the flight ends with the aircraft stopped there, disarmed.
Flown as an ArduPilot and as a PX4 aircraft (each autopilot's take-off and landing items)."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import pytest

from gcs.fly_command import flight_json, fly_scenario, summary_table
from services.geometry.frame import LocalFrame
from services.messages import cmasi, write_xml
from services.scenario import load_scenario
from tests.conftest import SCENARIOS

ASSIGN = SCENARIOS / "openuxas/05_AssignTasks/MessagesToSend"
SPEEDUP = 60.0
TASK = 1
MAV_CMD_NAV_TAKEOFF, MAV_CMD_NAV_LAND = 22, 21
MAV_MODE_FLAG_SAFETY_ARMED = 128
LAND_WITHIN_M = 150.0
CFG = """<UxAS EntityID="100" FormatVersion="1.0" EntityType="Aircraft">
<Service Type="TaskManagerService"/>
<Service Type="AutomationRequestValidatorService" MaxResponseTime_ms="10000"/>
<Service Type="SensorManagerService"/>
<Service Type="RouteAggregatorService"/>
<Service Type="RoutePlannerVisibilityService" MinimumWaypointSeparation_m="50.0"/>
<Service Type="AssignmentTreeBranchBoundService" NumberNodesMaximum="0" CostFunction="MINMAX"/>
<Service Type="PlanBuilderService"/>
<Service Type="WaypointPlanManagerService" VehicleID="1" NumberWaypointsToServe="512"
  NumberWaypointsOverlap="5" param.turnType="FlyOver" GimbalPayloadId="101"/>
<Service Type="SendMessagesService" PathToMessageFiles="msgs/">
{messages}
</Service>
</UxAS>
"""


def ground_scenario(tmp: Path) -> Path:
    """05_AssignTasks' vehicle 1 (cruise 22 m/s, nominal altitude lowered to 120 m AGL so the
    climb is short) standing on the ground at its start, heading north, and one point search
    1.5 km north-east of it; an AutomationRequest for that one task."""
    src = load_scenario(ASSIGN)
    config = copy.deepcopy(next(c for c in src.objects(cmasi.AirVehicleConfiguration) if c.ID == 1))
    config.NominalAltitude, config.NominalAltitudeType = 120.0, cmasi.AltitudeType.AGL
    start = next(s for s in src.objects(cmasi.AirVehicleState) if s.ID == 1)
    state = copy.deepcopy(start)
    state.Location.Altitude, state.Airspeed, state.Groundspeed, state.Heading = 0.0, 0.0, 0.0, 0.0
    task = copy.deepcopy(next(t for t in src.objects(cmasi.PointSearchTask) if t.TaskID == TASK))
    frame = LocalFrame(state.Location.Latitude, state.Location.Longitude)
    lat, lon = frame.to_latlon(
        1500.0 * math.cos(math.radians(45)), 1500.0 * math.sin(math.radians(45))
    )
    task.SearchLocation.Latitude, task.SearchLocation.Longitude = lat, lon
    request = cmasi.AutomationRequest(EntityList=[1], TaskList=[TASK])
    msgs = tmp / "msgs"
    msgs.mkdir()
    lines = []
    for k, (obj, t_ms) in enumerate([(config, 100), (state, 110), (task, 300), (request, 2000)]):
        name = f"{k:02d}_{obj.LMCP_NAME}.xml"
        (msgs / name).write_text(write_xml(obj))
        lines.append(f'<Message MessageFileName="{name}" SendTime_ms="{t_ms}"/>')
    cfg = tmp / "cfg_GroundStart.xml"
    cfg.write_text(CFG.format(messages="\n".join(lines)))
    return cfg


@pytest.fixture(scope="module", params=["ardupilot", "px4"])
def flight(request, tmp_path_factory):
    cfg = ground_scenario(tmp_path_factory.mktemp("ground"))
    scenario = load_scenario(cfg)
    station, ok = fly_scenario(
        scenario, speedup=SPEEDUP, timeout_s=150, end="land", autopilot=request.param
    )
    print(summary_table(station))
    for e in station.events:
        print(f"{e['t_ms'] / 1000:8.1f} {e['vehicle']} {e['level']} {e['text']}")
    return scenario, station, ok


def _ne(scenario, lat, lon):
    s = next(s for s in scenario.objects(cmasi.AirVehicleState) if s.ID == 1)
    return LocalFrame(s.Location.Latitude, s.Location.Longitude).to_ne(lat, lon)


def test_takes_off_flies_the_task_and_lands_disarmed_at_the_launch_point(flight):
    scenario, station, ok = flight
    assert ok, summary_table(station)
    assert station.progress.done(TASK)
    link = station.fleet.vehicles[1]
    assert station.vehicles[1].uploads, "nothing uploaded"
    texts = [e["text"] for e in station.events]
    assert any(t.startswith("vehicle 1: take-off to") for t in texts), texts
    assert "vehicle 1: landed and disarmed" in texts
    # the track: starts on the ground, climbs to the plan's altitude, ends on the ground, stopped
    track = station.vehicles[1].track
    alts = [alt for _, _, _, alt in track]
    assert alts[0] < 5.0 and max(alts) > 100.0 and alts[-1] < 5.0
    _t, lat, lon, _ = track[-1]
    north, east = _ne(scenario, lat, lon)
    print(f"stopped {math.hypot(north, east):.0f} m from the launch point")
    assert math.hypot(north, east) < LAND_WITHIN_M
    state = link.last_state
    assert state.Groundspeed < 1.0
    assert not link.assembler.base_mode & MAV_MODE_FLAG_SAFETY_ARMED  # HEARTBEAT: disarmed


def test_the_task_goes_active_only_after_the_climb(flight):
    """The take-off item shows the first waypoint but none of its tasks: the point search's route
    starts on its first waypoint, so a task there would go Active on the runway."""
    _scenario, station, _ok = flight
    active = station.progress.active[TASK]
    track = station.vehicles[1].track
    _t, _lat, _lon, alt = min(track, key=lambda p: abs(p[0] - active))
    print(f"task {TASK} Active at {active / 1000:.1f} s, {alt:.0f} m up")
    assert alt > 100.0


def test_flight_json_says_land_and_landed(flight):
    _scenario, station, _ok = flight
    (v,) = flight_json(station)["Vehicles"]
    assert v["End"] == "land" and v["Landed"] is True


def test_the_landing_sequence_goes_up_whole(flight):
    """DO_LAND_START, the approach and NAV_LAND: both autopilots take DO_LAND_START as a mission
    item (ArduPlane: common-do-land-start.html; PX4: the mission landing marker), so none of it
    may be cut away as a refused payload item."""
    _scenario, station, _ok = flight
    (landing,) = [e["text"] for e in station.events if "landing at the launch point" in e["text"]]
    assert "refused" not in landing, landing
