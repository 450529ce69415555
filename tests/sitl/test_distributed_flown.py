"""Distributed cooperation flown: the two `gcs run` nodes of tests/scenarios/distributed (entities
1000 and 2000, cooperating over ZRE on loopback) point their TcpBridges at one `gcs fly
--lmcp-server` standing where AMASE stands, which flies both aircraft as JSBSim over MAVLink
(IDs 1000 and 2000, MAVLink sysids 250 and 1 by vehicles.sysid_map). Both nodes plan alike, each
node's WaypointPlanManager serves only its own vehicle, and each aircraft flies the segments its
own node served.
"""

import json
import re
import shutil
import socket
import subprocess
import sys

from tests.scenarios.distributed.test_distributed_cooperation import (
    ENTITIES,
    SCENARIO,
    free_udp_port,
    of_type,
    plans,
)

FLY_TIMEOUT_S = 34  # counted from the aircraft being up
RUN_DURATION_S = 28


def free_tcp_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_two_nodes_fly_their_own_vehicles_through_one_lmcp_server(tmp_path):
    shutil.copytree(SCENARIO, tmp_path / "nodes", ignore=shutil.ignore_patterns("*.py", "__*"))
    fleet = tmp_path / "fleet"  # what the AMASE side holds: the two aircraft only
    fleet.mkdir()
    for f in (tmp_path / "nodes" / "MessagesToSend").glob("AirVehicle*_V*.xml"):
        shutil.copy(f, fleet)
    port, beacon_port = free_tcp_port(), free_udp_port()
    for e in ENTITIES:
        cfg = tmp_path / "nodes" / f"cfg_{e}.xml"
        text = re.sub(r"tcp://127\.0\.0\.1:9[89]00", f"tcp://127.0.0.1:{port}", cfg.read_text())
        text = text.replace(
            'NetworkDevice="eth0"', f'NetworkDevice="eth0" BeaconPort="{beacon_port}"'
        )
        cfg.write_text(text)

    gcs = [sys.executable, "-m", "gcs.cli"]
    fly = subprocess.Popen(
        [*gcs, "fly", str(fleet), "--lmcp-server", f"127.0.0.1:{port}", "--speedup", "10"]
        + ["--json", "--timeout", str(FLY_TIMEOUT_S)],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    nodes = {
        e: subprocess.Popen(
            [*gcs, "run", str(tmp_path / "nodes" / f"cfg_{e}.xml"), "--network-device", "lo"]
            + ["--duration", str(RUN_DURATION_S), "--log", str(tmp_path / f"bus_{e}.jsonl")],
            cwd=tmp_path,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for e in ENTITIES
    }
    try:
        ran = {e: p.communicate(timeout=RUN_DURATION_S + 30) for e, p in nodes.items()}
        out, err = fly.communicate(timeout=FLY_TIMEOUT_S + 60)
    finally:
        for p in [fly, *nodes.values()]:
            if p.poll() is None:
                p.kill()
                p.wait()
    for e, p in nodes.items():
        assert p.returncode == 0, ran[e][1][-3000:]
        assert "Traceback" not in ran[e][1]
    assert fly.returncode == 0, err[-3000:]
    assert "Traceback" not in err

    buses = {
        e: [json.loads(line) for line in (tmp_path / f"bus_{e}.jsonl").open()] for e in ENTITIES
    }
    p1000, p2000 = plans(buses[1000]), plans(buses[2000])
    assert len(p1000) == 1 and p1000 == p2000, "the two nodes planned differently"
    for e in ENTITIES:
        served = [
            m["msg"]
            for m in of_type(buses[e], "afrl.cmasi.MissionCommand")
            if m["from"].startswith("WaypointPlanManager")
        ]
        assert served and {m["VehicleID"] for m in served} == {e}
        numbers = {w["Number"] for m in served for w in m["WaypointList"]}
        flown = [
            s["msg"]["CurrentWaypoint"]
            for s in of_type(buses[e], "afrl.cmasi.AirVehicleState")
            if "TcpBridge" in s["from"] and s["msg"]["ID"] == e and s["msg"]["CurrentCommand"]
        ]
        assert flown and set(flown) <= numbers, f"vehicle {e} flies waypoints its node never served"
        assert len(set(flown)) >= 2, f"vehicle {e} did not get along its node's waypoints"

    flight = json.loads(out)
    for v in flight["Vehicles"]:
        assert v["Uploads"] >= 2 and v["WaypointsReached"] >= 2, v["ID"]
    commanders = {}
    for e in flight["Events"]:
        m = re.match(r"lmcp client (\S+): MissionCommand \d+ for vehicle (\d+)", e["text"])
        if m:
            commanders.setdefault(int(m.group(2)), set()).add(m.group(1))
    assert sorted(commanders) == [1000, 2000]
    assert all(len(c) == 1 for c in commanders.values())  # each vehicle: one node commands it
    assert commanders[1000] != commanders[2000]
