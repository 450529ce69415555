"""`gcs fly` end to end: the services plan, the gcs uploads over MAVLink UDP, the simulated
aircraft fly, telemetry drives the tasks to Active then Completed; the recording verifies.
05_AssignTasks is flown on ArduPilot-dialect sims with MAVLink 2 signing on both ends and on
PX4-dialect sims, every mission downloaded back and compared item by item; the demo without."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from gcs.fly_command import flight_json, fly_scenario, summary_table
from gcs.station import min_clearance_m
from services.messages import cmasi
from services.scenario import load_scenario
from tests.conftest import ROOT, SCENARIOS
from vehicles.signing import key_from_text

DEMO = ROOT / "gcs/demo/cfg_Demo.xml"
ASSIGN = SCENARIOS / "openuxas/05_AssignTasks/AssignTasks_cfg.xml"


def _rerun() -> str:
    return shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))


def _check_flight(station, ok, rrd: Path | None):
    assert ok, summary_table(station)
    p = station.progress
    assert p.assigned and set(p.assigned) <= set(p.completed)
    for task in p.assigned:  # Active first, then Completed
        assert task in p.active and p.active[task] <= p.completed[task]
    frame = station.scenario.context.frame
    keep_out = list(station.world.keep_out.values())
    for vid, rec in station.vehicles.items():
        assert len(rec.track) > 100 and rec.items_uploaded > 0
        if keep_out:
            clearance = min_clearance_m(rec.track, keep_out, frame)
            print(f"vehicle {vid}: minimum clearance to any keep-out {clearance:.1f} m")
            assert clearance > 0, f"vehicle {vid} flew into a keep-out ({clearance:.1f} m)"
    assert station.errors == [] or all("refused payload" in e for e in station.errors)
    out = flight_json(station)
    assert {
        "AutomationResponses",
        "TaskAssignmentSummaries",
        "ServiceStatuses",
        "Assignment",
        "Vehicles",
        "TasksCompleted",
        "TasksActive",
        "OnTask",
        "Events",
    } <= set(out)
    assert sorted(out["TasksCompleted"]) == sorted(p.completed)
    assert set(out["TasksActive"]) >= set(p.assigned)
    assert {r["TaskID"] for r in out["OnTask"]} >= set(p.assigned)
    assert all(e["level"] in ("INFO", "WARNING", "ERROR") for e in out["Events"])
    for v in out["Vehicles"]:
        assert v["ItemsUploaded"] > 0 and v["WaypointsReached"] > 0
        assert v["Uploads"] >= 1 and 0 <= v["Replacements"] < v["Uploads"]
        t = [s[0] for s in v["Track"]]
        assert t == sorted(t) and len(v["Track"][0]) == 4
    if rrd is not None:
        done = subprocess.run(
            [_rerun(), "rrd", "verify", str(rrd)], capture_output=True, text=True, timeout=120
        )
        assert done.returncode == 0, done.stderr
        printed = subprocess.run(
            [_rerun(), "rrd", "print", str(rrd)], capture_output=True, text=True, timeout=120
        ).stdout
        for vid in station.vehicles:
            for entity in (
                f"world/vehicles/{vid}/track",
                f"world/vehicles/{vid}/position",
                f"world/vehicles/{vid}/route",
                f"telemetry/altitude_m/{vid}",
                f"telemetry/airspeed_mps/{vid}",
                f"telemetry/roll_deg/{vid}",
                f"telemetry/energy_pct/{vid}",
            ):
                assert entity in printed, entity
        assert "world/zones/keep_out" in printed and "events" in printed


@pytest.mark.timeout(300)
def test_demo_flown_to_all_tasks_complete_with_recording(tmp_path):
    rrd = tmp_path / "demo.rrd"
    station, ok = fly_scenario(
        load_scenario(DEMO), speedup=60, timeout_s=200, rrd=str(rrd), quiet=True
    )
    _check_flight(station, ok, rrd)
    assert len(station.vehicles) == 3


@pytest.mark.timeout(400)
def test_assign_tasks_flown_signed_to_all_tasks_complete(tmp_path):
    log = tmp_path / "bus.jsonl"
    station, ok = fly_scenario(
        load_scenario(ASSIGN),
        speedup=150,
        timeout_s=300,
        log_path=str(log),
        rrd=str(tmp_path / "05.rrd"),
        signing_key=key_from_text("05 signing passphrase"),  # events on stderr: shown on failure
        verify_upload=True,
    )
    _check_flight(station, ok, tmp_path / "05.rrd")
    _check_dialect(station, "ArduPilot")
    (bridge,) = station.fleet.bridges
    assert bridge.stats.passed > 1000 and bridge.stats.signed > 100
    assert bridge.stats.rejected == {} and bridge.stats.unsignable == 0
    assert (
        sorted(station.progress.completed) == [1, 2, 3, 4, 6]
        or len(station.progress.completed) == 5
    )
    lines = log.read_text().splitlines()
    assert any('"afrl.cmasi.AirVehicleState"' in ln and '"from":"gcs"' in ln for ln in lines)
    assert any("uxas.messages.task.TaskComplete" in ln for ln in lines)


def _check_dialect(station, autopilot: str) -> None:
    """Every vehicle seen as ``autopilot``, every upload read back identical (the gcs warns of
    any item that differs), and on ArduPilot the vehicle's home at item 0 ahead of the plan."""
    out = flight_json(station)
    assert {v["Autopilot"] for v in out["Vehicles"]} == {autopilot}
    assert not [e for e in out["Events"] if "reads back otherwise" in e["text"]]
    for vid in station.vehicles:
        mission = station.fleet.vehicle(vid).mission
        assert mission.home == (autopilot == "ArduPilot")
        if mission.home:  # the vehicle's home (its launch point, in the sim) in MSL at item 0
            first, track = mission.items[0], station.vehicles[vid].track
            assert (first.command, first.frame) == (16, 5), first
            assert abs(first.x * 1e-7 - track[0][1]) < 0.01, (first, track[0])


@pytest.mark.timeout(400)
def test_assign_tasks_flown_on_px4_dialect_sims_to_all_tasks_complete(tmp_path):
    station, ok = fly_scenario(
        load_scenario(ASSIGN), speedup=150, timeout_s=300, autopilot="px4", verify_upload=True
    )
    _check_flight(station, ok, None)
    _check_dialect(station, "PX4")
    assert len(station.progress.completed) == 5


def _replan_scenario(tmp: Path) -> Path:
    """The demo, with a first request for the two point searches and, 60 s later, a second one
    for the line and area searches."""
    shutil.copytree(DEMO.parent / "MessagesToSend", tmp / "MessagesToSend")
    (tmp / "MessagesToSend" / "AutomationRequest_Second.xml").write_text(
        '<AutomationRequest Series="CMASI"><EntityList><int64>1</int64><int64>2</int64>'
        "<int64>3</int64></EntityList><TaskList><int64>20</int64><int64>30</int64></TaskList>"
        "<OperatingRegion>200</OperatingRegion></AutomationRequest>"
    )
    (tmp / "MessagesToSend" / "AutomationRequest_Demo.xml").write_text(
        '<AutomationRequest Series="CMASI"><EntityList><int64>1</int64><int64>2</int64>'
        "<int64>3</int64></EntityList><TaskList><int64>10</int64><int64>11</int64></TaskList>"
        "<OperatingRegion>200</OperatingRegion></AutomationRequest>"
    )
    cfg = DEMO.read_text().replace(
        '<Message MessageFileName="AutomationRequest_Demo.xml" SendTime_ms="3000"/>',
        '<Message MessageFileName="AutomationRequest_Demo.xml" SendTime_ms="3000"/>\n'
        '        <Message MessageFileName="AutomationRequest_Second.xml" '
        'SendTime_ms="60000"/>',
    )
    path = tmp / "cfg_Replan.xml"
    path.write_text(cfg)
    return path


@pytest.mark.timeout(300)
def test_second_request_mid_flight_replans_every_vehicle_and_its_tasks_complete(tmp_path):
    scenario = load_scenario(_replan_scenario(tmp_path))
    assert len(scenario.objects(cmasi.AutomationRequest)) == 2
    station, ok = fly_scenario(scenario, speedup=60, timeout_s=200, quiet=True)
    assert ok, summary_table(station)
    first, second = station.progress.plans
    assert set(first) == {10, 11} and set(second) == {20, 30}
    assert {20, 30} <= set(station.progress.completed)
    answered = station.record.answered(station.run)
    assert len(answered) == 2
    new_commands = {m.VehicleID for m in answered[1][1].MissionCommandList}
    assert new_commands == set(second.values())
    for vid in new_commands:  # each got its new mission while in flight
        uploads = station.vehicles[vid].uploads
        assert len(uploads) >= 2 if vid in first.values() else len(uploads) >= 1
        assert uploads[-1].replaced or vid not in first.values()
