"""`gcs fly --lmcp-server`: we are AMASE's TCP server in front of a JSBSim aircraft over MAVLink.

The scenario (tests/scenarios/lmcp_server) holds one vehicle only: its configuration and its
state. Client A (tests/peers/lmcp_client.py: its own framing, as OpenUxAS's TcpBridge) connects
before the flight starts, checks what is served, commands the vehicle (a MissionCommand numbered
101..103, then an AutomationResponse holding a LoiterAction), sends garbage, bad frames, states
and a SessionStatus; client B sees what A sends relayed. The flight ends at Ctrl-C (SIGINT),
cleanly. A second flight, run alongside, ends at its --timeout: the normal end, exit 0.
"""

from __future__ import annotations

import json
import math
import os
import signal
import socket
import subprocess
import sys
import time

import pytest

from gcs.vehicle_commands import LOITER_WAYPOINT
from services.messages import cmasi, to_binary
from tests.conftest import ROOT
from tests.peers.lmcp_client import LmcpTestClient, envelope_of, frame_of

SCENARIO = ROOT / "tests/scenarios/lmcp_server"
SPEEDUP = 25.0
VEHICLE = 1
RUNNING, STOPPED = cmasi.SimulationStatusType.Running, cmasi.SimulationStatusType.Stopped
M_PER_DEG = 111_320.0


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _gcs_fly(port: int, timeout_s: float, tmp_path, name: str) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "gcs.cli", "fly", str(SCENARIO), "--speedup", str(SPEEDUP)]
    cmd += ["--timeout", str(timeout_s), "--lmcp-server", f"127.0.0.1:{port}", "--json"]
    cmd += ["--log", str(tmp_path / f"{name}.jsonl")]
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.Popen(
        cmd,
        cwd=tmp_path,
        env=env,
        stdout=subprocess.PIPE,
        stderr=open(tmp_path / f"{name}.err", "w"),  # noqa: SIM115 - closed with the process
        text=True,
    )


def _offset(loc: cmasi.Location3D, north: float, east: float) -> tuple[float, float]:
    lat = loc.Latitude + north / M_PER_DEG
    return lat, loc.Longitude + east / (M_PER_DEG * math.cos(math.radians(loc.Latitude)))


def _distance_m(a: cmasi.Location3D, lat: float, lon: float) -> float:
    dn = (a.Latitude - lat) * M_PER_DEG
    de = (a.Longitude - lon) * M_PER_DEG * math.cos(math.radians(lat))
    return math.hypot(dn, de)


def _states(received, after: float = 0.0) -> list[cmasi.AirVehicleState]:
    return [r.obj for r in received if isinstance(r.obj, cmasi.AirVehicleState) and r.t >= after]


def _mission(here: cmasi.Location3D) -> cmasi.MissionCommand:
    legs = ((300.0, 1200.0), (-300.0, 2200.0), (200.0, 3000.0))  # north, east of the vehicle
    waypoints = []
    for k, (north, east) in enumerate(legs):
        lat, lon = _offset(here, north, east)
        number = 101 + k
        waypoints.append(
            cmasi.Waypoint(
                Latitude=lat,
                Longitude=lon,
                Altitude=300.0,
                AltitudeType=cmasi.AltitudeType.MSL,
                Number=number,
                NextWaypoint=min(number + 1, 103),
                Speed=22.0,
            )
        )
    return cmasi.MissionCommand(
        CommandID=7, VehicleID=VEHICLE, WaypointList=waypoints, FirstWaypoint=101
    )


@pytest.fixture(scope="module")
def flights(tmp_path_factory):
    """Flight 1 (clients A and B, ended by SIGINT) and flight 2 (ends at --timeout 4)."""
    tmp = tmp_path_factory.mktemp("lmcp_server")
    port1, port2 = _free_port(), _free_port()
    p1 = _gcs_fly(port1, 60, tmp, "one")
    p2 = _gcs_fly(port2, 4, tmp, "two")
    a = None
    try:
        a = LmcpTestClient("127.0.0.1", port1)  # before the flight starts: waits in the backlog
        yield tmp, p1, p2, port1, a
    finally:
        for p in (p1, p2):
            if p.poll() is None:
                p.kill()
            p.wait(10)
        if a is not None:
            a.close()


def test_served_flight(flights):
    tmp, p1, p2, port, a = flights
    t0 = time.monotonic()
    # -- what is served on connect, and then at 2 Hz --------------------------------------------
    a.wait_for(lambda rs: len(_states(rs)) >= 3, 30, "three AirVehicleStates")
    first = a.snapshot()
    assert isinstance(first[0].obj, cmasi.AirVehicleConfiguration) and first[0].obj.ID == VEHICLE
    for r in first:  # AMASE's envelope, a real LMCP checksum
        name = r.obj.LMCP_FULL_NAME
        assert (r.address, r.content_type, r.descriptor) == (name, "lmcp", name)
        assert (r.group, r.entity_id, r.service_id) == ("", "0", "0")
        assert int.from_bytes(r.lmcp[-4:], "big") == sum(r.lmcp[:-4]) & 0xFFFFFFFF
        assert r.lmcp == to_binary(r.obj)
    statuses = [r for r in first if isinstance(r.obj, cmasi.SessionStatus)]
    assert len(statuses) >= 3
    assert all(s.obj.State == RUNNING and s.obj.StartTime == 0 for s in statuses)
    assert all(s.obj.RealTimeMultiple == SPEEDUP for s in statuses)
    times = [s.obj.ScenarioTime for s in statuses]
    assert times == sorted(times) and times[-1] > times[0]
    gaps = [y.t - x.t for x, y in zip(statuses, statuses[1:], strict=False)]
    print(f"SessionStatus every {min(gaps):.2f}..{max(gaps):.2f} s wall, ScenarioTime {times}")
    assert 0.3 < sum(gaps) / len(gaps) < 0.8  # 2 Hz
    after = [type(r.obj).__name__ for r in first[first.index(statuses[0]) :]][:4]
    assert after == ["SessionStatus", "AirVehicleState"] * 2  # each status, then the state
    print("first frames:", [type(r.obj).__name__ for r in first[:6]])

    # -- a second client; garbage and bad frames from A do not end A's connection --------------
    b = LmcpTestClient("127.0.0.1", port)
    b.wait_for(
        lambda rs: rs and isinstance(rs[0].obj, cmasi.AirVehicleConfiguration), 10, "B's config"
    )
    kvp = cmasi.KeyValuePair(Key="hello", Value="from A")
    good = envelope_of(kvp, 100, 10)
    bad_sum = frame_of(good).replace(b"%d?^" % sum(good), b"%d?^" % (sum(good) + 1))
    a.send_raw(b"garbage#@+=" * 20)
    a.send_raw(bad_sum)
    a.send_raw(frame_of(b"no envelope here"))
    a.send_raw(frame_of(b"afrl.cmasi.KeyValuePair$lmcp|afrl.cmasi.KeyValuePair||1|2$LMCP\0\0"))
    a.send(cmasi.AirVehicleState(ID=VEHICLE))  # a teleport AMASE would obey: ignored
    a.send(cmasi.SessionStatus(State=STOPPED, ScenarioTime=1))  # would move time: ignored
    a.send(kvp)
    a.send(cmasi.MissionCommand(CommandID=9, VehicleID=77, WaypointList=[cmasi.Waypoint()]))
    relayed = b.wait_for(
        lambda rs: [r for r in rs if isinstance(r.obj, cmasi.KeyValuePair)], 10, "relayed KVP"
    )
    assert relayed[0].obj == kvp and (relayed[0].entity_id, relayed[0].service_id) == ("0", "0")
    states_b = b.of(cmasi.EntityState) + b.of(cmasi.SessionStatus)
    assert not [s for s in states_b if getattr(s, "ScenarioTime", None) == 1]  # not relayed
    assert not [s for s in states_b if getattr(s, "Location", None) == cmasi.Location3D()]

    # -- A's MissionCommand is flown: CurrentWaypoint is its Numbers, and advances -------------
    here = _states(a.snapshot())[-1].Location
    mission = _mission(here)
    sent = time.monotonic()
    a.send(mission)
    b.wait_for(lambda rs: [r for r in rs if r.obj == mission], 10, "the MissionCommand relayed")

    def numbers(rs):
        return [s.CurrentWaypoint for s in _states(rs, sent) if s.CurrentCommand == 7]

    a.wait_for(lambda rs: 103 in numbers(rs), 30, "CurrentWaypoint 103")
    seen = numbers(a.snapshot())
    flying = next(
        s for s in a.snapshot() if s.t >= sent and getattr(s.obj, "CurrentCommand", 0) == 7
    )
    print(
        f"CurrentWaypoint after the MissionCommand: {sorted(set(seen))}; the first state "
        f"flying it {flying.t - sent:.2f} s wall after it was sent"
    )
    assert set(seen) <= {101, 102, 103} and seen == sorted(seen) and 102 in seen
    assert not [r for r in a.snapshot() if isinstance(r.obj, cmasi.MissionCommand)]  # no echo

    # -- an AutomationResponse holding a LoiterAction: the vehicle goes there and circles -------
    here = _states(a.snapshot())[-1].Location
    lat, lon = _offset(here, 1500.0, 0.0)
    centre = cmasi.Location3D(Latitude=lat, Longitude=lon, Altitude=300.0)
    loiter = cmasi.LoiterAction(Radius=250.0, Duration=-1, Airspeed=22.0, Location=centre)
    action = cmasi.VehicleActionCommand(CommandID=8, VehicleID=VEHICLE, VehicleActionList=[loiter])
    sent = time.monotonic()
    a.send(cmasi.AutomationResponse(VehicleCommandList=[action]))

    def circling(rs):
        near = [
            _distance_m(s.Location, lat, lon)
            for s in _states(rs, sent)
            if s.CurrentWaypoint == LOITER_WAYPOINT
        ]
        return near if len(near) > 5 and near[-1] < 400 else None

    near = a.wait_for(circling, 30, "the vehicle circling the loiter point")
    print(f"loiter: {min(near):.0f} m from the centre at the closest")

    # -- Ctrl-C ends the flight cleanly: SessionStatus Stopped, the socket closed, exit 0 -------
    p1.send_signal(signal.SIGINT)
    out, _ = p1.communicate(timeout=30)
    assert p1.returncode == 0
    assert a.wait_closed(5) and b.wait_closed(5)
    last = a.snapshot()[-1].obj
    assert isinstance(last, cmasi.SessionStatus) and last.State == STOPPED
    assert a.bad_frames == 0 and not a.undecodable
    texts = [e["text"] for e in json.loads(out)["Events"]]
    print(f"flight 1: {time.monotonic() - t0:.1f} s wall after A's first frames")

    def said(part: str) -> int:
        return sum(part in t for t in texts)

    assert said("lmcp server: interrupted, stopping") == 1
    assert said("connected") >= 2 and said("disconnected") == 2
    assert said("frame dropped") >= 1 and said("garbage skipped") >= 1
    assert said("message dropped") == 2  # the bad envelope and the cut LMCP message
    assert said("AirVehicleState ignored") == 1 and said("SessionStatus ignored") == 1
    assert said("vehicle 77 is not flown here") == 1
    assert said("MissionCommand 7 for vehicle 1, 3 waypoints") == 1
    assert said("mission 7 replaced on vehicle 1") == 1
    assert said("vehicle 1 is commanded by lmcp client") == 1
    bus = [json.loads(x) for x in (tmp / "one.jsonl").read_text().splitlines()]
    from_clients = {x["msg"]["LmcpType"] for x in bus if x["from"] == "lmcp-server"}
    assert from_clients == {
        "afrl.cmasi.KeyValuePair",
        "afrl.cmasi.MissionCommand",
        "afrl.cmasi.AutomationResponse",
    }
    b.close()


def test_timeout_is_the_normal_end(flights):
    tmp, p1, p2, port, a = flights
    out, _ = p2.communicate(timeout=60)
    assert p2.returncode == 0, (tmp / "two.err").read_text()
    events = json.loads(out)["Events"]
    stop = [e for e in events if e["text"] == "lmcp server: timeout reached, stopping"]
    assert len(stop) == 1 and stop[0]["level"] == "INFO"
    assert not [e for e in events if e["level"] != "INFO"]
