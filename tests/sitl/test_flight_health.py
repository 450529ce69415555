"""Flight health provoked for real: `gcs connect --json` flies two simulated aircraft (ArduPilot
dialect) that the test starts itself, so that it can also act on them as a second GCS would.

- Vehicle 1 flies into a 26 m/s headwind (its cruise is 22 m/s) with 2.4 % fuel and the
  autopilot's low-energy failsafe off: its first waypoint is never reached (no progress), its
  energy is low and short of the route, the engine stops for want of fuel and the glide ends on
  the ground: crashed, its task lost, and `gcs connect` exits 1 once nothing else is left.
- Vehicle 2 has its mission altitudes raised 150 m by a second GCS (pymavlink on its port, a
  full mission upload as any GCS may make), then put back; then the second GCS switches it to
  RTL and back to AUTO, and it completes its task.

Every finding must be in the flight JSON's Events and on stderr while flying (--json keeps
stdout for the JSON alone)."""

from __future__ import annotations

import json
import queue
import re
import subprocess
import sys
import threading
import time
from dataclasses import replace

import pytest
from test_sim_client import Gcs, free_port

from gcs.scenario_vehicles import sim_specs
from services.messages import cmasi
from services.scenario import load_scenario
from sim.runner import SimProcess
from tests.conftest import ROOT
from tools.scenario_parts import Scenario, render
from tools.task_scenario_world import REGION, aircraft, loc, request
from vehicles.spec import with_wind

SPEEDUP = 40.0
STUCK, ALOFT = 1, 2
HEADWIND = (90.0, 26.0)  # from the east, where vehicle 1's task is
FUEL_PCT = 2.4  # two whole-percent steps (the measured burn) before the engine stops
RAISE_M = 150.0
NAV_WAYPOINT, DO_SET_MODE = 16, 176
PLANE_AUTO, PLANE_RTL = 10, 11
GCS_BIN = str(ROOT / ".venv/bin/gcs")


def _scenario(folder) -> str:
    msgs = [*aircraft(STUCK, 0, 0, 90.0), *aircraft(ALOFT, 3000, 0, 90.0)]
    msgs.append(cmasi.OperatingRegion(ID=REGION))
    for task, vid, (n, e) in ((11, STUCK, (0, 3000)), (12, ALOFT, (3000, 6000))):
        msgs.append(cmasi.PointSearchTask(TaskID=task, SearchLocation=loc(n, e),
                                          DesiredWavelengthBands=[cmasi.WavelengthBand.EO],
                                          EligibleEntities=[vid]))  # fmt: skip
    msgs.append(request([STUCK, ALOFT], [11, 12]))
    for name, text in render([Scenario("health", "Flight health (test)", msgs)]).items():
        path = folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return str(folder / "health" / "cfg_health.xml")


def _specs(cfg: str) -> dict:
    specs = {s.id: s for s in sim_specs(load_scenario(cfg))}
    stuck = specs[STUCK]
    specs[STUCK] = with_wind(
        replace(stuck, low_energy_pct=0.0, initial=replace(stuck.initial, energy_pct=FUEL_PCT)),
        HEADWIND,
    )
    return specs


class _SecondGcs:
    """pymavlink on a vehicle's own port: it becomes one more peer of the vehicle."""

    def __init__(self, port: int, sysid: int) -> None:
        self.g = Gcs()
        self.g.vehicle, self.g.target = ("127.0.0.1", port), sysid
        self.g.send(self.g.mav.heartbeat_encode(6, 8, 0, 0, 4))
        assert self.g.wait("HEARTBEAT", 5.0) is not None

    def mission(self) -> list:
        items = self.g.download()
        assert items, "no mission downloaded"
        return items

    def upload(self, items: list, z_offset: float) -> None:
        """The list again, nav waypoints ``z_offset`` higher, flown on from the current item."""
        g = self.g
        current = None
        end = time.monotonic() + 1.5  # the newest one: the socket holds older ones
        while time.monotonic() < end or current is None:
            current = g.wait("MISSION_CURRENT", 3.0) or current
            assert current is not None
        g.send(g.mav.mission_count_encode(g.target, 1, len(items), 0))
        end = time.monotonic() + 10.0
        while time.monotonic() < end:
            m = g.wait({"MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"}, 1.0,
                       lambda m: m.target_system == g.mav.srcSystem)  # fmt: skip
            if m is None:
                continue
            if m.get_type() == "MISSION_ACK":
                assert m.type == 0, m
                return
            i = items[m.seq]
            z = i.z + (z_offset if i.command == NAV_WAYPOINT and i.seq > 0 else 0.0)
            g.send(g.mav.mission_item_int_encode(
                g.target, 1, i.seq, i.frame, i.command, int(i.seq == current.seq), 1,
                i.param1, i.param2, i.param3, i.param4, i.x, i.y, z, 0))  # fmt: skip
        raise AssertionError("mission upload not acknowledged")

    def mode(self, custom_mode: int) -> None:
        assert self.g.command(DO_SET_MODE, 1, custom_mode) == 0

    def close(self) -> None:
        self.g.close()


def _reader(stream, lines: queue.Queue, kept: list) -> None:
    for line in stream:
        kept.append(line.rstrip("\n"))
        lines.put(kept[-1])


def _wait_line(lines: queue.Queue, pattern: str, timeout_s: float) -> str:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        try:
            line = lines.get(timeout=0.2)
        except queue.Empty:
            continue
        if re.search(pattern, line):
            return line
    raise AssertionError(f"no stderr line matching {pattern!r} within {timeout_s:g} s")


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    cfg = _scenario(tmp_path_factory.mktemp("health"))
    specs = _specs(cfg)
    port = free_port()
    # the gcs listens first: the sims' clocks start with them, and vehicle 1 drifts downwind
    # until its mission starts
    proc = subprocess.Popen(
        [GCS_BIN, "connect", f"udpin://127.0.0.1:{port}", cfg, "--json", "--timeout", "150"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
    )  # fmt: skip
    time.sleep(2.0)
    sims = [SimProcess([spec], gcs_port=port, speedup=SPEEDUP) for spec in specs.values()]
    aloft_port = sims[1].ports[specs[ALOFT].sysid]
    stderr: list[str] = []
    lines: queue.Queue = queue.Queue()
    reader = threading.Thread(target=_reader, args=(proc.stderr, lines, stderr), daemon=True)
    reader.start()
    other = None
    try:
        _wait_line(lines, rf"mission \d+ uploaded on vehicle {ALOFT}", 60)
        other = _SecondGcs(aloft_port, specs[ALOFT].sysid)
        planned = other.mission()
        other.upload(planned, RAISE_M)
        _wait_line(lines, rf"vehicle {ALOFT} off plan: altitude", 60)
        other.upload(planned, 0.0)
        _wait_line(lines, rf"vehicle {ALOFT} cleared \(off plan\)", 60)
        other.mode(PLANE_RTL)
        _wait_line(lines, rf"vehicle {ALOFT}: mode AUTO -> RTL, not asked for", 30)
        time.sleep(1.0)
        other.mode(PLANE_AUTO)
        out = proc.stdout.read()  # stderr is the reader's: all of it, in order
        proc.wait(timeout=30)
        reader.join(timeout=10)
    finally:
        if other is not None:
            other.close()
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        for sim in sims:
            sim.stop()
    sys.stderr.write("\n".join(stderr) + "\n")
    return proc.returncode, json.loads(out), stderr


def _events(flight, vid: int, pattern: str) -> list[dict]:
    _code, out, _stderr = flight
    return [e for e in out["Events"] if e["vehicle"] == vid and re.search(pattern, e["text"])]


def _on_stderr(flight, event: dict) -> bool:
    return any(line.endswith("] " + event["text"]) for line in flight[2])


@pytest.mark.timeout(240)
@pytest.mark.parametrize(
    ("vid", "pattern", "level"),
    [
        (STUCK, r"no progress: waypoint \d+ not reached", "WARNING"),
        (STUCK, r"low energy: \d+ % left", "WARNING"),
        (STUCK, r"energy short: ", "WARNING"),
        (STUCK, r"crashed: ground impact", "ERROR"),
        (STUCK, r"^task 11 lost: vehicle 1 crashed$", "ERROR"),
        (ALOFT, r"off plan: altitude \d+ m MSL, \d+ m above the 300 m \(MSL\)", "WARNING"),
        (ALOFT, r"cleared \(off plan\)", "INFO"),
        (ALOFT, r"mode AUTO -> RTL, not asked for by the gcs", "WARNING"),
        (ALOFT, r"cleared \(mode not asked for\): AUTO", "INFO"),
    ],
)
def test_each_finding_is_reported_once_in_the_json_and_on_stderr(flight, vid, pattern, level):
    found = _events(flight, vid, pattern)
    assert len(found) == 1, [e["text"] for e in flight[1]["Events"] if e["vehicle"] == vid]
    assert found[0]["level"] == level
    assert _on_stderr(flight, found[0])


def test_the_crash_ends_the_flight_with_exit_status_1_and_the_other_task_done(flight):
    code, out, stderr = flight
    assert code == 1
    assert out["TasksCompleted"] == [12] and out["TasksLost"] == [11]
    crashed = {v["ID"]: v["Crashed"] for v in out["Vehicles"]}
    assert crashed == {STUCK: True, ALOFT: False}
    assert any(line.endswith("] flight cannot complete: tasks [11] lost with crashed vehicle 1")
               for line in stderr)  # fmt: skip
    assert not any("timeout after" in e["text"] for e in out["Events"])  # ended by itself


def test_stdout_holds_only_the_json_and_the_track_ends_on_the_ground(flight):
    _code, out, _stderr = flight
    track = next(v["Track"] for v in out["Vehicles"] if v["ID"] == STUCK)
    assert track[-1][3] < 15.0  # MSL over ground at 0 m
    impact = _events(flight, STUCK, "crashed")[0]
    assert impact["t_ms"] > _events(flight, STUCK, "no progress")[0]["t_ms"]


def test_each_finding_is_a_service_status_on_the_bus_naming_vehicle_and_check(flight):
    _code, out, _stderr = flight
    health = [
        (s["StatusType"], {kv["Key"]: kv["Value"] for kv in s["Info"]})
        for s in out["ServiceStatuses"]
        if any(kv["Key"] == "Check" for kv in s["Info"])
    ]
    seen = {(kind, info["VehicleID"], info["Check"], info["Status"]) for kind, info in health}
    assert ("Error", "1", "crashed", "raised") in seen
    assert ("Warning", "2", "mode", "raised") in seen
    assert ("Information", "2", "mode", "cleared") in seen
    assert ("Warning", "2", "altitude", "raised") in seen
