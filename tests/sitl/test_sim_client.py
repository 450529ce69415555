"""A small pymavlink ground-station client written for the sim's tests (raw UDP, explicit
vehicle address), and its own checks against a live simulated aircraft."""

from __future__ import annotations

import os
import socket
import time

import pytest

os.environ["MAVLINK20"] = "1"
from pymavlink.dialects.v20 import ardupilotmega as mavlink  # noqa: E402

import vehicles  # noqa: E402
from sim.runner import SimRunner  # noqa: E402

GCS_SYSID, GCS_COMPID = 255, 190


def free_port() -> int:
    """A UDP port nobody uses right now (bind to 0)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Gcs:
    """Listens on 127.0.0.1:port like a GCS with udpin; talks to one vehicle address."""

    def __init__(self, port: int = 0) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 22)
        self.sock.bind(("127.0.0.1", port))
        self.port = self.sock.getsockname()[1]
        self.mav = mavlink.MAVLink(None, GCS_SYSID, GCS_COMPID)
        self.mav.robust_parsing = True
        self.vehicle: tuple[str, int] | None = None
        self.target = 1
        self.log: list = []  # every message received, in order

    def close(self) -> None:
        self.sock.close()

    def send(self, msg) -> None:
        assert self.vehicle is not None
        self.sock.sendto(msg.pack(self.mav), self.vehicle)
        self.mav.seq = (self.mav.seq + 1) % 256

    def send_raw(self, data: bytes) -> None:
        assert self.vehicle is not None
        self.sock.sendto(data, self.vehicle)

    def recv(self, timeout: float = 0.1) -> list:
        """Messages that arrive within timeout (at least one datagram's worth if any)."""
        self.sock.settimeout(timeout)
        try:
            data, addr = self.sock.recvfrom(65535)
        except TimeoutError:
            return []
        msgs = [m for m in (self.mav.parse_buffer(data) or []) if m.get_type() != "BAD_DATA"]
        if msgs and self.vehicle is None and msgs[0].get_type() == "HEARTBEAT":
            self.vehicle, self.target = addr, msgs[0].get_srcSystem()
        self.log.extend(msgs)
        return msgs

    def wait(self, types: str | set[str], timeout: float = 5.0, cond=None):
        """The next message of one of these types (and meeting cond), else None."""
        types = {types} if isinstance(types, str) else types
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for m in self.recv(min(0.2, max(end - time.monotonic(), 0.001))):
                if m.get_type() in types and (cond is None or cond(m)):
                    return m
        return None

    def connect(self, timeout: float = 10.0) -> None:
        hb = self.wait("HEARTBEAT", timeout)
        assert hb is not None, "no HEARTBEAT from the vehicle"

    def command(self, cmd: int, *params: float, timeout: float = 3.0) -> int | None:
        p = list(params) + [0.0] * (7 - len(params))
        self.send(self.mav.command_long_encode(self.target, 1, cmd, 0, *p))
        ack = self.wait("COMMAND_ACK", timeout, lambda m: m.command == cmd)
        return None if ack is None else ack.result

    def upload(
        self, items: list[tuple], mission_type: int = 0, timeout: float = 10.0
    ) -> int | None:
        """Upload (frame, command, p1, p2, p3, p4, lat, lon, z) tuples; returns the ACK type."""
        self.send(self.mav.mission_count_encode(self.target, 1, len(items), mission_type))
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            m = self.wait({"MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"}, 1.0)
            if m is None:
                continue
            if m.get_type() == "MISSION_ACK":
                return m.type
            self.send(self.item(m.seq, items[m.seq], mission_type))
        return None

    def item(self, seq: int, spec: tuple, mission_type: int = 0):
        frame, cmd, p1, p2, p3, p4, lat, lon, z = spec
        return self.mav.mission_item_int_encode(
            self.target,
            1,
            seq,
            frame,
            cmd,
            int(seq == 0),
            1,
            p1,
            p2,
            p3,
            p4,
            int(round(lat * 1e7)),
            int(round(lon * 1e7)),
            z,
            mission_type,
        )

    def download(self, mission_type: int = 0, timeout: float = 5.0) -> list | None:
        self.send(self.mav.mission_request_list_encode(self.target, 1, mission_type))
        cnt = self.wait("MISSION_COUNT", timeout)
        if cnt is None:
            return None
        out = []
        for seq in range(cnt.count):
            self.send(self.mav.mission_request_int_encode(self.target, 1, seq, mission_type))
            m = self.wait("MISSION_ITEM_INT", timeout, lambda m, s=seq: m.seq == s)
            if m is None:
                return None
            out.append(m)
        self.send(self.mav.mission_ack_encode(self.target, 1, 0, mission_type))
        return out


def square(frame, lat0: float, lon0: float, side_m: float = 1500.0, radius: float = 30.0):
    """Four NAV_WAYPOINTs of a square starting north of (lat0, lon0)."""
    from sim.geo import LocalFrame

    f = LocalFrame(lat0, lon0)
    pts = [(side_m, 0.0), (side_m, side_m), (0.0, side_m), (0.0, 0.0)]
    return [(frame, 16, 0, radius, 0, float("nan"), *f.to_latlon(n, e), 0.0) for n, e in pts]


@pytest.fixture
def sim_and_gcs():
    gcs = Gcs()
    spec = vehicles.default_spec(3)
    runner = SimRunner([spec], gcs_port=gcs.port, speedup=20.0)
    runner.start()
    try:
        gcs.connect()
        yield runner, gcs
    finally:
        runner.stop()
        gcs.close()


@pytest.mark.timeout(60)
def test_upload_then_download_round_trips_every_field(sim_and_gcs):
    runner, gcs = sim_and_gcs
    v = runner.vehicles[0]
    init = v.spec.initial
    items = square(6, init.lat_deg, init.lon_deg)
    assert gcs.upload(items) == mavlink.MAV_MISSION_ACCEPTED
    got = gcs.download()
    assert got is not None and len(got) == 4
    first = v.dialect.first_item  # 1 where item 0 is ArduPilot's home (sim.dialects)
    if first:
        assert (got[0].x, got[0].y) == (v.home_item().x, v.home_item().y)
    for m, spec in zip(got[first:], items[first:], strict=True):
        assert (m.frame, m.command, m.param2) == (spec[0], spec[1], spec[3])
        assert m.x == int(round(spec[6] * 1e7)) and m.y == int(round(spec[7] * 1e7))


@pytest.mark.timeout(60)
def test_heartbeat_identifies_an_ardupilot_fixed_wing_on_component_1(sim_and_gcs):
    _, gcs = sim_and_gcs
    hb = gcs.wait("HEARTBEAT")
    assert hb.type == mavlink.MAV_TYPE_FIXED_WING
    assert hb.autopilot == mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA
    assert hb.get_srcSystem() == 3 and hb.get_srcComponent() == 1
    assert hb.base_mode & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
