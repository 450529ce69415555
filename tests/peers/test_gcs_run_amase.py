"""`gcs run` of the real OpenUxAS WaterwaySearch cfg, unchanged, against a server in AMASE's role
(tests/peers/amase_role.py) and a plain TCP viewer on the cfg's 9999 server bridge.

The AMASE role starts after `gcs run`, so the client bridge must reconnect and deliver what it
queued; it sends what AMASE sends (SessionStatus at 2 Hz, the vehicles' AirVehicleState each
tick, their configurations) plus garbage and bad frames, and checks what comes back: the
missions of the cfg's WaypointPlanManagers, the line search task, and never an echo of its
states or SessionStatus; every frame must read in AMASE's way and by length, below 8 KiB.
"""

import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from gcs.network.envelope import WireMessage
from gcs.network.sentinel import OPENUXAS_TCP_CHUNK, SentinelReader
from services.messages import cmasi
from services.messages.lmcp_binary import to_binary
from services.scenario import load_scenario
from tests.peers.amase_role import AmaseRole, amase_frame, sentinel_frame

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / ".." / "shared" / "scenarios" / "openuxas" / "02_Example_WaterwaySearch"
CFG = EXAMPLE / "cfg_WaterwaySearch.xml"
AMASE_SCENARIO = EXAMPLE / "Scenario_WaterwaySearch.xml"
PORTS = (5555, 9999, 5560, 5561)  # the cfg's, unchanged: AMASE, viewer server, PUB, PULL
LINE_SEARCH_TASK = 1000
DURATION_S = 25


def port_taken(port: int) -> bool:
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as the listeners do
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return True
    return False


class Viewer:
    """A plain TCP client of the 9999 server bridge, reading frames by length."""

    def __init__(self, port: int, within_s: float) -> None:
        deadline = time.monotonic() + within_s
        while True:
            try:
                self.sock = socket.create_connection(("127.0.0.1", port), timeout=1.0)
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.05)
        self.sock.settimeout(None)
        self.frames = SentinelReader()
        self.got: list[tuple[float, WireMessage]] = []
        self.thread = threading.Thread(target=self._read, daemon=True)
        self.thread.start()

    def _read(self) -> None:
        while True:
            try:
                chunk = self.sock.recv(65536)
            except OSError:
                return
            if not chunk:
                return
            now = time.monotonic()
            self.got.extend((now, WireMessage.decode(p)) for p in self.frames.feed(chunk))

    def first(self, descriptor: str) -> tuple[float, WireMessage] | None:
        return next(((t, w) for t, w in self.got if w.descriptor == descriptor), None)

    def close(self) -> None:
        self.sock.close()


def bad_inputs() -> list[bytes]:
    """Garbage and frames AMASE itself would never send, each of which must be dropped alone."""
    good = amase_frame(cmasi.KeyValuePair(Key="k", Value="v"))
    lmcp = bytearray(to_binary(cmasi.KeyValuePair(Key="k", Value="v")))
    lmcp[-1] ^= 0xFF  # a wrong LMCP checksum
    envelope = b"afrl.cmasi.KeyValuePair$lmcp|afrl.cmasi.KeyValuePair||0|0$"
    return [
        b"junk#@+=?^?^?^?^ no frame here \x00\xff",
        good[:-12] + b"1" + good[-12:],  # the frame checksum one digit off
        sentinel_frame(b"no envelope in this payload"),
        sentinel_frame(envelope + bytes(lmcp)),
    ]


def marker() -> cmasi.SessionStatus:
    return cmasi.SessionStatus(Parameters=[cmasi.KeyValuePair(Key="marker", Value="after-bad")])


def test_waterway_search_cfg_against_amase_role(tmp_path):
    taken = [p for p in PORTS if port_taken(p)]
    if taken:
        pytest.skip(f"the cfg's ports {taken} are taken on 127.0.0.1; it is run unchanged")
    amase = load_scenario(AMASE_SCENARIO)
    configurations = amase.objects(cmasi.AirVehicleConfiguration)
    states = amase.objects(cmasi.AirVehicleState)
    assert sorted(c.ID for c in configurations) == [400, 500]
    cmd = [sys.executable, "-m", "gcs.cli", "run", str(CFG), "--duration", str(DURATION_S)]
    cmd += ["--bind-address", "127.0.0.1"]
    proc = subprocess.Popen(
        cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    role = viewer = None
    try:
        viewer = Viewer(9999, within_s=15.0)  # gcs run is up: its bridges have started
        time.sleep(1.5)  # ...and AMASE is not: the client bridge queues and retries
        role = AmaseRole("127.0.0.1", 5555, configurations, states).start()
        time.sleep(1.5)
        for data in bad_inputs():
            role.send_all(data)
        role.send_all(amase_frame(marker()))
        out, err = proc.communicate(timeout=DURATION_S + 15)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
        if role is not None:
            role.stop()
        if viewer is not None:
            viewer.close()
    assert proc.returncode == 0, err
    assert "Traceback" not in err and "stopped" in err

    # reconnect: refused first, then connected and the queue delivered
    assert "127.0.0.1:5555 not reachable" in err
    assert "connected to 127.0.0.1:5555, delivering" in err

    # what AMASE got: the line search task and the WPMs' missions, nothing echoed
    assert role.errors == []
    kinds = {type(o).__name__ for o in role.objects()}
    assert kinds <= {"MissionCommand", "LineSearchTask", "VehicleActionCommand"}, kinds
    assert [t.TaskID for t in role.objects(cmasi.LineSearchTask)] == [LINE_SEARCH_TASK]
    response = viewer.first("afrl.cmasi.AutomationResponse")
    assert response is not None, "the viewer saw no AutomationResponse"
    planned = sorted(m.VehicleID for m in response[1].object().MissionCommandList)
    assert planned and set(planned) <= {400, 500}
    missions = role.objects(cmasi.MissionCommand)
    assert sorted({m.VehicleID for m in missions}) == planned
    for m in missions:
        tagged = [w for w in m.WaypointList if LINE_SEARCH_TASK in w.AssociatedTasks]
        assert tagged, f"MissionCommand {m.CommandID} for {m.VehicleID} carries no task waypoint"

    # every frame AMASE got reads by length too, nothing in between, each below 8 KiB
    raw = role.raw()
    by_length = SentinelReader()
    payloads = by_length.feed(raw)
    assert (by_length.dropped, by_length.skipped_bytes, by_length.buffered) == (0, 0, 0)
    assert len(payloads) == len(role.received)
    sizes = [len(p) + 32 + len(str(len(p))) + len(str(sum(p))) for p in payloads]
    assert sum(sizes) == len(raw) and max(sizes) < OPENUXAS_TCP_CHUNK
    wpm = [WireMessage.decode(p) for p in payloads if b"MissionCommand|" in p]
    assert {(w.address, w.group, w.entity_id) for w in wpm} == {
        ("afrl.cmasi.MissionCommand", "", 100)
    }

    # the viewer sees the bus: AMASE's imports re-stamped by the client bridge, even after bad input
    imported = [w for _, w in viewer.got if w.group == "TcpBridge"]
    assert {w.entity_id for w in imported} == {100} and len({w.service_id for w in imported}) == 1
    marks = [
        w for w in imported if w.descriptor == "afrl.cmasi.SessionStatus" and w.object().Parameters
    ]
    assert [w.object().Parameters[0].Value for w in marks] == ["after-bad"]
    assert viewer.first("afrl.cmasi.AutomationRequest") is not None
    summary = {line.split(" (sid")[0]: line for line in out.splitlines() if "(sid" in line}
    client = summary["LmcpObjectNetworkTcpBridge"]
    assert "dropped 3" in client, client  # bad checksum, no envelope, bad LMCP (garbage skipped)
    request_t = viewer.first("afrl.cmasi.AutomationRequest")[0]
    first_mission_t = min(t for t, o in role.received if isinstance(o, cmasi.MissionCommand))
    print(
        f"\nWaterwaySearch: AMASE role got {len(role.received)} LMCP objects; AutomationRequest "
        f"-> first MissionCommand at AMASE: {(first_mission_t - request_t) * 1000:.0f} ms"
    )
    for line in summary.values():
        print(line)


def run_gcs(*args, cwd) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "gcs.cli", "run", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=60,
    )


def one_line_exit_2(done: subprocess.CompletedProcess) -> str:
    assert done.returncode == 2, done.stderr
    lines = [ln for ln in done.stderr.splitlines() if not ln.startswith("gcs run: warning")]
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    return lines[0]


def cfg_with_bridge(tmp_path: Path, bridge: str) -> Path:
    cfg = tmp_path / "cfg.xml"
    cfg.write_text(f'<UxAS EntityID="100">{bridge}<Service Type="TaskManagerService"/></UxAS>')
    return cfg


def test_gcs_run_cli_errors_are_one_line(tmp_path):
    line = one_line_exit_2(run_gcs(str(tmp_path / "nothing.xml"), cwd=tmp_path))
    assert "nothing.xml" in line
    cfg = cfg_with_bridge(tmp_path, '<Bridge Type="LmcpObjectNetworkTcpBridge" Server="FALSE"/>')
    assert "TcpAddress is required" in one_line_exit_2(run_gcs(str(cfg), cwd=tmp_path))
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        cfg = cfg_with_bridge(
            tmp_path,
            f'<Bridge Type="LmcpObjectNetworkTcpBridge" TcpAddress="tcp://127.0.0.1:{port}"/>',
        )
        line = one_line_exit_2(run_gcs(str(cfg), "--duration", "5", cwd=tmp_path))
    assert f"cannot listen on 127.0.0.1:{port}" in line
    help_text = run_gcs("--help", cwd=tmp_path)
    assert help_text.returncode == 0 and "--bind-address" in help_text.stdout


def test_gcs_run_stops_on_sigterm_with_a_summary(tmp_path):
    cfg = cfg_with_bridge(
        tmp_path, '<Bridge Type="LmcpObjectNetworkTcpBridge" TcpAddress="tcp://*:0" Server="TRUE"/>'
    )
    proc = subprocess.Popen(
        [sys.executable, "-m", "gcs.cli", "run", str(cfg), "--bind-address", "127.0.0.1"],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 20
        seen = ""
        while "listening on 127.0.0.1:" not in seen and time.monotonic() < deadline:
            seen += proc.stderr.readline()
        proc.terminate()
        out, err = proc.communicate(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, seen + err
    assert (
        "stopped" in err and "LmcpObjectNetworkTcpBridge (sid 12): frames in 0" in out
    )  # TaskManager 10, SendMessages 11
