"""Every OpenUxAS task type planned in a scenario of ours (tests/scenarios/tasks, written by
tools/gen_task_scenarios.py) through `gcs plan --json`: each request answered, every requested
task assigned, no ServiceStatus error, and each task's waypoints tagged and outside the
keep-outs."""

import io
import json
import math
import sys

import pytest
from shapely.geometry import Point

from gcs.cli import main
from gcs.mission_items import flight_order
from services.geometry.zones import boundary_polygon
from services.messages import from_json
from services.scenario import load_scenario
from tests.conftest import ROOT
from tools import gen_task_scenarios

TASKS = ROOT / "tests/scenarios/tasks"
NAMES = [m().name for m in gen_task_scenarios.SCENARIOS]
# task types each scenario must plan, by TaskID
EXPECTED = {
    "impact_point": {11: "ImpactPointSearchTask", 12: "ImpactPointSearchTask"},
    "impact_line": {21: "ImpactLineSearchTask"},
    "angled_area": {22: "AngledAreaSearchTask"},
    "pattern_search": {23: "PatternSearchTask", 24: "PatternSearchTask", 25: "PatternSearchTask"},
    "watch": {31: "WatchTask", 33: "MultiVehicleWatchTask"},
    "escort": {32: "EscortTask", 34: "EscortTask"},
    "comm_relay": {35: "CommRelayTask"},
    "cordon": {36: "CordonTask"},
    "blockade": {37: "BlockadeTask"},
    "rendezvous": {41: "RendezvousTask"},
    "coordination": {51: "PointSearchTask", 52: "PointSearchTask"},
    "tasked_target": {21: "ImpactLineSearchTask", 31: "WatchTask", 32: "EscortTask"},
    "mixed_flight": {
        21: "ImpactLineSearchTask",
        22: "AngledAreaSearchTask",
        23: "PatternSearchTask",
        31: "WatchTask",
        32: "EscortTask",
        41: "RendezvousTask",
    },
}


def test_task_scenarios_are_what_the_generator_writes():
    assert gen_task_scenarios.main(["--check"]) == 0


def cfg(name: str):
    return TASKS / name / f"cfg_{name}.xml"


@pytest.fixture(scope="module", params=NAMES)
def planned(request, tmp_path_factory):
    """(name, scenario, plan JSON) of `gcs plan --json` run in-process."""
    name = request.param
    capture = pytest.MonkeyPatch()
    out = io.StringIO()
    capture.setattr(sys, "stdout", out)
    capture.chdir(tmp_path_factory.mktemp(name))  # diagrams, if any, land here
    try:
        code = main(["plan", str(cfg(name)), "--json"])
    finally:
        capture.undo()
    assert code == 0
    return name, load_scenario(cfg(name)), json.loads(out.getvalue())


def test_every_request_answered_without_errors(planned):
    name, scenario, plan = planned
    errors = [s for s in plan["ServiceStatuses"] if s["StatusType"] == "Error"]
    assert errors == [], f"{name}: {errors}"
    responses = plan["AutomationResponses"]
    assert responses and all(r["Info"] == [] for r in responses), f"{name}: {responses}"


def test_every_requested_task_is_assigned_and_its_waypoints_tagged(planned):
    name, scenario, plan = planned
    assigned: dict[int, int] = {}  # the first plan of each task (later ones: sandbox batches)
    for s in plan["TaskAssignmentSummaries"]:
        for a in s["TaskList"]:
            assigned.setdefault(a["TaskID"], a["AssignedVehicle"])
    assert set(EXPECTED[name]) <= set(assigned), f"{name}: assigned {assigned}"
    tasks = {
        t.TaskID: t
        for t in scenario.objects()
        if hasattr(t, "TaskID") and type(t).__name__.endswith("Task")
    }
    for tid, kind in EXPECTED[name].items():
        assert type(tasks[tid]).__name__ == kind
    tagged: dict[int, set[int]] = {}
    for r in plan["AutomationResponses"]:
        for m in r["MissionCommandList"]:
            for w in m["WaypointList"]:
                for t in w["AssociatedTasks"]:
                    tagged.setdefault(t, set()).add(m["VehicleID"])
    for tid in EXPECTED[name]:
        assert assigned[tid] in tagged.get(tid, set()), f"{name}: task {tid} has no waypoint"


def test_waypoints_stay_out_of_keep_outs_and_in_keep_ins(planned):
    name, scenario, plan = planned
    frame = scenario.context.frame
    zones = {z.ZoneID: z for z in scenario.objects() if hasattr(z, "ZoneID")}
    keep_out = [
        boundary_polygon(z.Boundary, frame)
        for z in zones.values()
        if type(z).__name__ == "KeepOutZone"
    ]
    keep_in = [
        boundary_polygon(z.Boundary, frame)
        for z in zones.values()
        if type(z).__name__ == "KeepInZone"
    ]
    for r in plan["AutomationResponses"]:
        for m in r["MissionCommandList"]:
            for w in m["WaypointList"]:
                n, e = frame.to_ne(w["Latitude"], w["Longitude"])
                p = Point(e, n)
                assert not any(z.contains(p) for z in keep_out), (
                    f"{name}: {w['Number']} in a keep-out"
                )
                if keep_in:
                    assert any(z.buffer(1.0).contains(p) for z in keep_in), f"{name}: outside"


def test_missions_are_chained_in_flight_order(planned):
    name, scenario, plan = planned
    for r in plan["AutomationResponses"]:
        for m in r["MissionCommandList"]:
            cmd = from_json(m)
            order = flight_order(cmd)
            assert len(order) == len(cmd.WaypointList), f"{name}: vehicle {cmd.VehicleID}"
            numbers = [w.Number for w in order]
            assert numbers == sorted(numbers) and len(set(numbers)) == len(numbers)
            assert all(
                math.isfinite(w.Altitude) and w.Altitude > 0 or name == "cordon" for w in order
            )
