"""Distributed cooperation (OpenUxAS example 03, uxas-tasks-extended §13) with two ``gcs run``
processes: entities 1000 and 2000 find each other over ZRE on loopback, exchange their
vehicles' AirVehicleStates and AssignmentCoordinations, plan the same coordinated request alike,
and each sends only its own vehicle's MissionCommands to its vehicle's AMASE port (a test-made
AMASE-role server per node). Also with a third listed vehicle that never reports: the request
goes out with the two present once MaximumResponseTime has passed.

The committed cfgs name AMASE ports 9800/9900 and NetworkDevice eth0 as the example does; the
test copies the scenario into tmp_path with free ports put in, a BeaconPort of its own (so
concurrent runs never meet) and ``--network-device lo``.
"""

import json
import re
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

from services.messages import cmasi, read_xml, write_xml
from tests.peers.amase_role import AmaseRole
from tools.gen_distributed_scenario import coordinated_request

ROOT = Path(__file__).resolve().parents[3]
SCENARIO = ROOT / "tests" / "scenarios" / "distributed"
ZYRE = "LmcpObjectNetworkZeroMqZyreBridge"
COORDINATOR = "AssignmentCoordinatorTaskService[10000]"
ENTITIES = (1000, 2000)


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Cluster:
    """Two nodes and their AMASE roles, from a copy of the scenario in ``folder``."""

    def __init__(self, folder: Path, duration_s: float, absent_vehicle: bool = False):
        shutil.copytree(SCENARIO, folder, ignore=shutil.ignore_patterns("*.py", "__pycache__"))
        self.folder = folder
        msgs = folder / "MessagesToSend"
        if absent_vehicle:  # 3000 is listed but no node has it; wait 3 s for it
            request = coordinated_request([*ENTITIES, 3000], 3000)
            (msgs / "CoordinatedAutomationRequest.xml").write_text(write_xml(request))
        beacon_port = free_udp_port()
        self.amase: dict[int, AmaseRole] = {}
        self.procs: dict[int, subprocess.Popen] = {}
        for e in ENTITIES:
            state = read_xml((msgs / f"AirVehicleState_V{e}.xml").read_text())
            self.amase[e] = AmaseRole("127.0.0.1", 0, [], [state]).start()
            cfg = folder / f"cfg_{e}.xml"
            text = cfg.read_text()
            text = re.sub(
                r"tcp://127\.0\.0\.1:9[89]00", f"tcp://127.0.0.1:{self.amase[e].port}", text
            )
            text = text.replace(
                'NetworkDevice="eth0"', f'NetworkDevice="eth0" BeaconPort="{beacon_port}"'
            )
            cfg.write_text(text)
        for e in ENTITIES:
            cmd = [sys.executable, "-m", "gcs.cli", "run", str(folder / f"cfg_{e}.xml")]
            cmd += ["--duration", str(duration_s), "--network-device", "lo"]
            cmd += ["--log", str(folder / f"bus_{e}.jsonl")]
            self.procs[e] = subprocess.Popen(
                cmd, cwd=folder, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
            )
        self.out: dict[int, tuple[str, str]] = {}

    def wait(self, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        try:
            for e, proc in self.procs.items():
                self.out[e] = proc.communicate(timeout=max(1.0, deadline - time.monotonic()))
        finally:
            for proc in self.procs.values():
                if proc.poll() is None:
                    proc.kill()
                    proc.wait()
            for role in self.amase.values():
                role.stop()

    def bus(self, e: int) -> list[dict]:
        return [json.loads(line) for line in (self.folder / f"bus_{e}.jsonl").open()]

    def check_exits(self) -> None:
        for e, proc in self.procs.items():
            out, err = self.out[e]
            assert proc.returncode == 0, f"node {e}: {err}"
            assert "Traceback" not in err, err


def of_type(bus: list[dict], name: str) -> list[dict]:
    return [b for b in bus if b["msg"]["LmcpType"] == name]


def plans(bus: list[dict]) -> list[str]:
    """The coordinator's AutomationResponses, as comparable JSON of their MissionCommandLists."""
    responses = [
        b for b in of_type(bus, "afrl.cmasi.AutomationResponse") if b["from"] == COORDINATOR
    ]
    return [json.dumps(r["msg"]["MissionCommandList"], sort_keys=True) for r in responses]


def joined_at(err: str, peer: int) -> float:
    m = re.search(rf"\[\s*([\d.]+) s\] {ZYRE}: entity {peer} \(Aircraft\) joined", err)
    assert m, err
    return float(m.group(1))


def whisper_counts(out: str) -> str:
    line = next(line for line in out.splitlines() if line.startswith(ZYRE))
    return re.search(r"frames in \d+, frames out \d+", line).group(0)


def test_two_nodes_plan_alike_and_each_flies_its_own(tmp_path):
    both = Cluster(tmp_path / "both", duration_s=9)
    absent = Cluster(tmp_path / "absent", duration_s=11, absent_vehicle=True)
    both.wait(40)
    absent.wait(20)
    both.check_exits()
    absent.check_exits()

    buses = {e: both.bus(e) for e in ENTITIES}
    for e, peer in ((1000, 2000), (2000, 1000)):
        bus = buses[e]
        joins = [b for b in of_type(bus, "uxas.messages.uxnative.EntityJoin") if b["from"] == ZYRE]
        assert [j["msg"]["EntityID"] for j in joins] == [peer]
        assert joins[0]["msg"]["Label"] == "Aircraft"
        coordination = of_type(bus, "uxas.messages.task.AssignmentCoordination")
        imported = [c for c in coordination if c["from"] == ZYRE]
        assert [c["msg"]["PlanningState"]["EntityID"] for c in imported] == [peer]
        own = [c for c in coordination if c["from"] == COORDINATOR]
        assert [c["msg"]["PlanningState"]["EntityID"] for c in own] == [e]
        states = [s for s in of_type(bus, "afrl.cmasi.AirVehicleState") if s["from"] == ZYRE]
        assert states and {s["msg"]["ID"] for s in states} <= {peer, e}
        # the TCP bridge imported the AMASE role's states of our own vehicle, re-stamped
        from_amase = [
            s for s in of_type(bus, "afrl.cmasi.AirVehicleState") if "TcpBridge" in s["from"]
        ]
        assert from_amase and {s["msg"]["ID"] for s in from_amase} == {e}

    p1000, p2000 = plans(buses[1000]), plans(buses[2000])
    assert len(p1000) == 1 and p1000 == p2000, "the two nodes planned differently"
    commands = json.loads(p1000[0])
    assert sorted(c["VehicleID"] for c in commands) == [1000, 2000]
    for e in ENTITIES:
        got = both.amase[e].objects(cmasi.MissionCommand)
        assert got, f"AMASE role of {e} got no MissionCommand"
        assert {m.VehicleID for m in got} == {e}
        assert not both.amase[e].errors
        mine = next(c for c in commands if c["VehicleID"] == e)
        first = got[0].WaypointList[0]
        assert first.Number == mine["WaypointList"][0]["Number"]

    # the third vehicle never reports: planned with the two present after the 3 s wait
    for e in ENTITIES:
        requests = of_type(absent.bus(e), "uxas.messages.task.TaskAutomationRequest")
        assert len(requests) == 1
        assert requests[0]["msg"]["OriginalRequest"]["EntityList"] == [1000, 2000]
        assert requests[0]["t_ms"] >= 5000 + 3000 - 50
        assert sorted(s["EntityID"] for s in requests[0]["msg"]["PlanningStates"]) == [1000, 2000]
    a1000, a2000 = plans(absent.bus(1000)), plans(absent.bus(2000))
    assert len(a1000) == 1 and a1000 == a2000
    for e in ENTITIES:
        assert {m.VehicleID for m in absent.amase[e].objects(cmasi.MissionCommand)} == {e}

    for e, peer in ((1000, 2000), (2000, 1000)):
        out, err = both.out[e]
        print(
            f"node {e}: peer {peer} joined at {joined_at(err, peer):.1f} s; {whisper_counts(out)}"
        )
