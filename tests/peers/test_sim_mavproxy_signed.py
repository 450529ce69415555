"""MAVLink 2 signing against an independent implementation: MAVProxy's own `signing` module.

With the right passphrase (`signing key PASSPHRASE`, SHA-256 as in vehicles.signing) and
`allow_unsigned` off, MAVProxy takes only packets the sim signed correctly and the sim takes only
packets MAVProxy signed correctly, so the parameter fetch, `wp load`, `arm throttle`,
`mode AUTO` and the flight through every waypoint prove both directions.

With a wrong passphrase MAVProxy is left at its default `allow_unsigned` = 1, under which it also
takes the sim's packets whose signature it cannot verify: it sees the vehicle and targets it, so
the only thing in the way is the sim dropping MAVProxy's wrongly signed packets. The upload then
never completes, no parameter arrives, and an observer holding the right key sees the sim still
in LOITER after `mode AUTO`.

Both processes are started and stopped by the test, by PID, with bounded waits."""

from __future__ import annotations

import select
import socket
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from mavproxy_support import (
    MAVPROXY,
    N_PARAMS,
    SYSID,
    UPLOADED,
    Console,
    aircraft_and_mission,
    free_port,
    mavproxy,
)
from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from sim.runner import SimProcess
from vehicles.signing import key_from_text, timestamp_now

PASSPHRASE = "correct-horse-battery-staple"
PLANE_LOITER = 12  # ArduPlane custom_mode number the sim uses
MISSION = [(0, 600), (600, 600)]


@contextmanager
def _signing_mavproxy(
    tmp_path: Path, port: int, passphrase: str, strict: bool
) -> Iterator[Console]:
    """MAVProxy with its `signing` module, the key set from ``passphrase`` before any packet
    can arrive; ``strict`` turns `allow_unsigned` off."""
    with mavproxy(tmp_path, port, "link,signing,wp,param,mode,cmdlong,misc,arm") as console:
        if strict:
            console.send("set allow_unsigned 0")
        console.send(f"signing key {passphrase}")
        console.expect("Setup signing key", 20)
        if strict:
            console.send("set allow_unsigned")  # echoes the current value
            line = console.expect("allow_unsigned", 5)
            assert line.split()[-1] == "False", line
        yield console


def _heartbeat_modes(port: int, key: bytes, seconds: float) -> list[int]:
    """custom_mode of every HEARTBEAT vehicle SYSID sends in ``seconds`` to a new peer that signs
    with ``key`` (pymavlink's own signing; unsigned or wrongly signed packets are not taken)."""
    mav = mavlink2.MAVLink(None, srcSystem=250, srcComponent=190)
    mav.robust_parsing = True
    mav.signing.secret_key = key
    mav.signing.sign_outgoing = True
    mav.signing.link_id = 1
    mav.signing.timestamp = timestamp_now(time.time())
    modes = []
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        hb = mav.heartbeat_encode(mavlink2.MAV_TYPE_GCS, mavlink2.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        sock.sendto(hb.pack(mav), ("127.0.0.1", port))  # the sim answers a peer it can verify
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            if select.select([sock], [], [], left)[0]:
                for msg in mav.parse_buffer(sock.recv(65535)) or []:
                    if msg.get_type() == "HEARTBEAT" and msg.get_srcSystem() == SYSID:
                        modes.append(msg.custom_mode)
    return modes


@pytest.mark.skipif(not MAVPROXY.exists(), reason="MAVProxy not installed in this venv")
@pytest.mark.timeout(60)
def test_mavproxy_with_the_key_flies_the_signed_sim(tmp_path: Path) -> None:
    port = free_port()
    spec, wpfile = aircraft_and_mission(tmp_path, MISSION)
    key = key_from_text(PASSPHRASE)
    with _signing_mavproxy(tmp_path, port, PASSPHRASE, strict=True) as console:
        with SimProcess([spec], gcs_port=port, speedup=30.0, signing_key=key) as sim:
            console.expect(f"Detected vehicle {SYSID}:1", 20)
            console.expect(f"Received {N_PARAMS} parameters", 20)
            console.retry(f"wp load {wpfile}", UPLOADED, 8)
            console.send("arm throttle")
            console.expect("COMPONENT_ARM_DISARM: ACCEPTED", 10)
            console.send("mode AUTO")
            console.expect("DO_SET_MODE: ACCEPTED", 10)
            console.expect("Mode AUTO", 10)
            console.expect("waypoint 2", 30)  # item 1 current since the upload (0 is home)
            assert sim.popen.poll() is None


@pytest.mark.skipif(not MAVPROXY.exists(), reason="MAVProxy not installed in this venv")
@pytest.mark.timeout(60)
def test_mavproxy_with_a_wrong_key_cannot_command_the_signed_sim(tmp_path: Path) -> None:
    port = free_port()
    spec, wpfile = aircraft_and_mission(tmp_path, MISSION)
    key = key_from_text(PASSPHRASE)
    with _signing_mavproxy(tmp_path, port, "not-the-passphrase", strict=False) as console:
        with SimProcess([spec], gcs_port=port, speedup=30.0, signing_key=key) as sim:
            # MAVProxy hears the vehicle (allow_unsigned) and so addresses its commands to it
            console.expect(f"Detected vehicle {SYSID}:1", 20)
            console.send(f"wp load {wpfile}")
            console.expect("Loaded 3 waypoints from", 5)  # home + 2, read from the file only
            upload = console.read_for(6)
            console.send("mode AUTO")
            command = console.read_for(4)
            modes = _heartbeat_modes(sim.ports[SYSID], key, 2.0)
            assert sim.popen.poll() is None
    for ln in upload:
        assert not any(w in ln for w in (*UPLOADED, "Sent all", "MISSION_ACK")), ln
    for ln in command:
        assert "DO_SET_MODE" not in ln and "Mode AUTO" not in ln, ln
    assert not any(f"Received {N_PARAMS} parameters" in ln for ln in console.lines)
    # the sim is alive, signs, takes a correctly signed peer, and never left LOITER
    assert len(modes) >= 5, modes
    assert set(modes) == {PLANE_LOITER}, modes
