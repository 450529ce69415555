"""`gcs fly` of our task scenarios (tests/scenarios/tasks): the IMPACT searches, Watch and
Escort of a moving target, a Rendezvous and a Blockade flown by simulated aircraft over MAVLink.

mixed_flight: vehicles 1 and 2 search (ImpactLineSearch 21, AngledAreaSearch 22, PatternSearch
23), vehicle 3 watches and vehicle 4 escorts the target 10 (no request names it: it cruises
north-east across the map), vehicles 5 and 6 rendezvous (task 41) from 8 km and 4.7 km away."""

from __future__ import annotations

import bisect
import json
import math

import pytest

from gcs.fly_command import flight_json, fly_scenario, summary_table
from gcs.station import min_clearance_m
from services.messages import uxtask
from services.scenario import load_scenario
from tests.conftest import ROOT

TASKS = ROOT / "tests/scenarios/tasks"
STATIC, DYNAMIC, RENDEZVOUS = {21, 22, 23}, {31, 32}, 41
REPLANNERS = ("OverwatchTaskService", "EscortTaskService")


def _cfg(name: str):
    return load_scenario(TASKS / name / f"cfg_{name}.xml")


def _task_services(station, type_name: str):
    return [s for s in station.bus.services.values() if s.TYPE_NAME == type_name]


def _ne(station, vid: int) -> list[tuple[int, float, float]]:
    frame = station.scenario.context.frame
    return [(t, *frame.to_ne(lat, lon)) for t, lat, lon, _ in station.vehicles[vid].track]


def _arrival_ms(station, vid: int, where) -> int:
    """When the vehicle came nearest the point (north, east)."""
    return min(_ne(station, vid), key=lambda s: math.dist(s[1:], where))[0]


@pytest.fixture(scope="module")
def mixed(tmp_path_factory):
    log = tmp_path_factory.mktemp("mixed") / "bus.jsonl"
    station, ok = fly_scenario(
        _cfg("mixed_flight"), speedup=60, timeout_s=240, standing_s=120, log_path=str(log)
    )
    print(summary_table(station))
    out = flight_json(station)
    out["bus"] = [json.loads(line) for line in log.read_text().splitlines()]
    return station, ok, out


def test_static_tasks_complete_and_dynamic_ones_hold(mixed):
    station, ok, out = mixed
    assert ok, summary_table(station)
    assert STATIC | {RENDEZVOUS} <= set(out["TasksCompleted"])
    assert DYNAMIC <= set(out["TasksActive"]) and not DYNAMIC & set(out["TasksCompleted"])
    assert station.errors == []
    keep_out = list(station.world.keep_out.values())
    frame = station.scenario.context.frame
    for vid, rec in station.vehicles.items():
        assert min_clearance_m(rec.track, keep_out, frame) > 0, f"vehicle {vid} in a keep-out"


def test_watch_and_escort_replans_reach_only_their_vehicles(mixed):
    station, ok, out = mixed
    uploads = {v["ID"]: (v["Uploads"], v["Replacements"]) for v in out["Vehicles"]}
    for type_name, vid in zip(REPLANNERS, (3, 4), strict=True):
        (service,) = _task_services(station, type_name)
        print(f"{type_name}: {service.replans} re-plans, vehicle {vid} uploads {uploads[vid]}")
        assert service.replans >= 3
        assert uploads[vid][1] >= 3  # each re-plan a MAVLink mission update in flight
    for vid in (1, 2, 5, 6, 10):  # the others flew their one mission untouched
        assert uploads[vid] == (1, 0), f"vehicle {vid}: {uploads[vid]}"


def test_watcher_stays_near_the_moving_target_and_the_escort_ahead_of_it(mixed):
    station, ok, out = mixed
    target = _ne(station, 10)
    assert math.dist(target[0][1:], target[-1][1:]) > 8000  # the target really moved
    end = target[-1][0]
    watcher = [s for s in _ne(station, 3) if s[0] >= end - 120_000]
    escort = [s for s in _ne(station, 4) if s[0] >= end - 120_000]
    times = [t for t, _, _ in target]

    def target_at(t_ms: int) -> tuple[float, float]:
        k = min(bisect.bisect_left(times, t_ms), len(times) - 1)
        return target[k][1:]

    def gap(samples):
        return max(math.dist(s[1:], target_at(s[0])) for s in samples)

    print(f"last 120 s: watcher within {gap(watcher):.0f} m, escort within {gap(escort):.0f} m")
    assert gap(watcher) < 1500 and gap(escort) < 1500
    # each escort re-plan sends the escort to a point 500 m ahead of the target along its course
    frame = station.scenario.context.frame
    heading, last, ahead = math.radians(45.0), None, []
    cruising = False  # the target on its straight 45° cruise (not yet circling at the map edge)
    for line in out["bus"]:
        msg = line["msg"]
        if msg["LmcpType"] == "afrl.cmasi.AirVehicleState" and msg["ID"] == 10:
            last = frame.to_ne(msg["Location"]["Latitude"], msg["Location"]["Longitude"])
            cruising = abs((msg["Course"] - 45.0 + 180.0) % 360.0 - 180.0) < 10.0
        elif (
            msg["LmcpType"] == "afrl.cmasi.MissionCommand"
            and line["from"].startswith("EscortTaskService")
            and cruising
        ):
            end = msg["WaypointList"][-1]
            n, e = frame.to_ne(end["Latitude"], end["Longitude"])
            ahead.append((n - last[0]) * math.cos(heading) + (e - last[1]) * math.sin(heading))
    print(f"escort re-plans: points {min(ahead):.0f}..{max(ahead):.0f} m ahead of the target")
    assert len(ahead) >= 3 and all(400 < a < 520 for a in ahead)


def test_rendezvous_vehicles_arrive_within_10_s_of_each_other(mixed):
    station, ok, out = mixed
    task = next(
        t for t in station.scenario.objects(uxtask.RendezvousTask) if t.TaskID == RENDEZVOUS
    )
    frame = station.scenario.context.frame
    points = {
        s.EntityID: frame.to_ne(s.PlanningPosition.Latitude, s.PlanningPosition.Longitude)
        for s in task.RendezvousStates
    }
    left = {o["VehicleID"]: o["Left_ms"] for o in out["OnTask"] if o["TaskID"] == RENDEZVOUS}
    nearest = {vid: _arrival_ms(station, vid, points[vid]) for vid in (5, 6)}
    print(f"rendezvous: left the task at {left}, nearest the points at {nearest}")
    assert None not in left.values()
    assert abs(left[5] - left[6]) <= 10_000
    assert abs(nearest[5] - nearest[6]) <= 10_000


@pytest.mark.timeout(300)
def test_blockade_vehicles_stand_between_target_and_protected_location():
    scenario = _cfg("blockade")
    station, ok = fly_scenario(scenario, speedup=60, timeout_s=200, standing_s=150)
    assert ok, summary_table(station)
    out = flight_json(station)
    assert 37 in out["TasksActive"] and 37 not in out["TasksCompleted"]
    uploads = {v["ID"]: v["Replacements"] for v in out["Vehicles"]}
    assert uploads[1] >= 1 and uploads[2] >= 1  # the blockade's own missions, in flight
    frame = scenario.context.frame
    (task,) = [t for t in scenario.objects() if getattr(t, "TaskID", None) == 37]
    protected = frame.to_ne(task.ProtectedLocation.Latitude, task.ProtectedLocation.Longitude)
    target = _ne(station, 10)[-1]
    for vid in (1, 2):
        n, e = _ne(station, vid)[-1][1:]
        # nearer the target's side than the protected location itself, within the corridor
        to_target, to_protected = math.dist((n, e), target[1:]), math.dist((n, e), protected)
        span = math.dist(target[1:], protected)
        print(f"blocker {vid}: {to_target:.0f} m to target, {to_protected:.0f} m to protected")
        assert to_target + to_protected < span + 1500


@pytest.mark.timeout(300)
def test_watch_and_escort_follow_a_vehicle_that_flies_its_own_search():
    """tasked_target: vehicle 10 flies an ImpactLineSearch; 3 watches it and 4 escorts it along
    its own mission (the AutomationResponse's MissionCommand is the path)."""
    station, ok = fly_scenario(_cfg("tasked_target"), speedup=60, timeout_s=200, standing_s=60)
    assert ok, summary_table(station)
    out = flight_json(station)
    assert 21 in out["TasksCompleted"] and {31, 32} <= set(out["TasksActive"])
    replans = {t: s.replans for t in REPLANNERS for s in _task_services(station, t)}
    uploads = {v["ID"]: (v["Uploads"], v["Replacements"]) for v in out["Vehicles"]}
    print(f"re-plans {replans}, uploads {uploads}")
    assert all(n >= 3 for n in replans.values()) and uploads[10] == (1, 0)
    assert uploads[3][1] >= 3 and uploads[4][1] >= 3
    end = _ne(station, 10)[-1][1:]
    for vid in (3, 4):
        assert math.dist(_ne(station, vid)[-1][1:], end) < 1500
