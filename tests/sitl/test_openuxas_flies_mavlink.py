"""OpenUxAS's WaterwaySearch example flown end to end over LMCP, with both files unchanged:
`gcs fly Scenario_WaterwaySearch.xml --lmcp-server 127.0.0.1:5555` stands where AMASE stands
(JSBSim aircraft 400 and 500 over MAVLink), and `gcs run cfg_WaterwaySearch.xml` stands where
UxAS stands, its TcpBridge client connecting to 127.0.0.1:5555 as the cfg says.

The node plans the line search from the states our server sends, its WaypointPlanManager serves
mission segments back over the wire as the aircraft flies them, the aircraft fly them over
MAVLink, and the task goes Active in the node from the states of that flight.
"""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.peers.test_gcs_run_amase import PORTS, port_taken

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / ".." / "shared" / "scenarios" / "openuxas" / "02_Example_WaterwaySearch"
LINE_SEARCH_TASK = 1000
FLY_TIMEOUT_S = 34  # counted from the aircraft being up
RUN_DURATION_S = 30


def test_uxas_node_flies_mavlink_aircraft_through_our_lmcp_server(tmp_path):
    taken = [p for p in PORTS if port_taken(p)]
    if taken:
        pytest.skip(f"the example cfg's ports {taken} are in use on this machine")
    fly = subprocess.Popen(
        [sys.executable, "-m", "gcs.cli", "fly", str(EXAMPLE / "Scenario_WaterwaySearch.xml")]
        + ["--lmcp-server", "127.0.0.1:5555", "--speedup", "10", "--json"]
        + ["--timeout", str(FLY_TIMEOUT_S)],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        run = subprocess.run(
            [sys.executable, "-m", "gcs.cli", "run", str(EXAMPLE / "cfg_WaterwaySearch.xml")]
            + ["--duration", str(RUN_DURATION_S), "--bind-address", "127.0.0.1"]
            + ["--log", str(tmp_path / "node.jsonl")],
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=RUN_DURATION_S + 30,
        )
        out, err = fly.communicate(timeout=FLY_TIMEOUT_S + 60)
    finally:
        if fly.poll() is None:
            fly.kill()
            fly.wait()
    assert run.returncode == 0, run.stderr[-3000:]
    assert fly.returncode == 0, err[-3000:]
    assert "Traceback" not in run.stderr + err

    node = [json.loads(line) for line in (tmp_path / "node.jsonl").read_text().splitlines()]
    missions = [
        x["msg"]
        for x in node
        if x["msg"]["LmcpType"] == "afrl.cmasi.MissionCommand" and x["from"].startswith("Waypoint")
    ]
    assert len(missions) >= 2, "the WaypointPlanManager served at most one segment"
    served = {w["Number"] for m in missions for w in m["WaypointList"]}
    tagged = {t for m in missions for w in m["WaypointList"] for t in w["AssociatedTasks"]}
    assert LINE_SEARCH_TASK in tagged

    # the states the node heard came over the wire from our server, from the MAVLink flight
    states = [
        x["msg"]
        for x in node
        if x["msg"]["LmcpType"] == "afrl.cmasi.AirVehicleState" and "Bridge" in x["from"]
    ]
    flying = [s["CurrentWaypoint"] for s in states if s["ID"] == 400 and s["CurrentCommand"]]
    assert flying and set(flying) <= served | {0}, "vehicle 400 flies waypoints nobody served"
    assert len(set(flying)) >= 3, "vehicle 400 did not get along the served waypoints"
    active = [x["msg"] for x in node if x["msg"]["LmcpType"] == "uxas.messages.task.TaskActive"]
    assert any(a["TaskID"] == LINE_SEARCH_TASK and a["EntityID"] == 400 for a in active)

    flight = json.loads(out)
    v400 = next(v for v in flight["Vehicles"] if v["ID"] == 400)
    assert v400["Uploads"] >= 3  # the scenario's own mission, then the node's segments
    assert v400["WaypointsReached"] >= 2
    texts = [e["text"] for e in flight["Events"]]
    assert any("lmcp client" in t and "MissionCommand" in t for t in texts)
