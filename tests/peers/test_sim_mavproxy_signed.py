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

import os
import select
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from pymavlink.dialects.v20 import ardupilotmega as mavlink2
from test_sim_mavproxy import MAVPROXY, _free_port

import vehicles
from sim.geo import LocalFrame
from sim.params import default_params
from sim.runner import SimProcess
from vehicles.signing import key_from_text, timestamp_now

PASSPHRASE = "correct-horse-battery-staple"
SYSID = 9
PLANE_LOITER = 12  # ArduPlane custom_mode number the sim uses
UPLOADED = ("Got MISSION_ACK: TYPE_MISSION: ACCEPTED", "Mission accepted")
N_PARAMS = len(default_params(1, 20, 15, 30, 30, 100, 1))


def _aircraft_and_mission(tmp_path: Path) -> tuple[vehicles.VehicleSpec, Path]:
    """Vehicle 9 circling in LOITER, and a two-waypoint QGC WPL file 600 m away from it."""
    init = vehicles.InitialState(lat_deg=25.1855, lon_deg=-80.861, alt_m=200.0, heading_deg=90)
    spec = vehicles.spec.replace(vehicles.default_spec(SYSID), initial=init)
    frame = LocalFrame(init.lat_deg, init.lon_deg)
    lines = ["QGC WPL 110"]
    for i, (n, e) in enumerate([(0, 600), (600, 600)]):
        lat, lon = frame.to_latlon(n, e)
        row = [i, int(i == 0), 6, 16, 0, 30, 0, 0, f"{lat:.7f}", f"{lon:.7f}", 20, 1]
        lines.append("\t".join(map(str, row)))
    wpfile = tmp_path / "mission.txt"
    wpfile.write_text("\n".join(lines) + "\n")
    return spec, wpfile


class _Console:
    """MAVProxy's stdout with deadlines, read in raw chunks: its prompt ("LOITER> ") ends no line,
    so the readline() of test_sim_mavproxy's console can block when nothing else is printed."""

    def __init__(self, proc: subprocess.Popen) -> None:
        self.proc = proc
        self.lines: list[str] = []
        self._checked = 0  # lines before this one were looked at by expect()
        self._pending = b""

    def _pump(self, until: float) -> None:
        ready, _, _ = select.select([self.proc.stdout], [], [], max(0.0, until - time.monotonic()))
        if ready:
            data = os.read(self.proc.stdout.fileno(), 65536)
            if not data:
                raise AssertionError(f"MAVProxy exited; last lines: {self.lines[-15:]}")
            *done, self._pending = (self._pending + data).split(b"\n")
            self.lines += [raw.decode(errors="replace").rstrip() for raw in done]

    def expect(self, text: str | tuple[str, ...], timeout: float) -> str:
        """The next line holding ``text`` (or one of them), within ``timeout`` seconds."""
        wanted = (text,) if isinstance(text, str) else text
        end = time.monotonic() + timeout
        while True:
            while self._checked < len(self.lines):
                line = self.lines[self._checked]
                self._checked += 1
                if any(w in line for w in wanted):
                    return line
            if time.monotonic() >= end:
                raise AssertionError(f"MAVProxy never printed {text!r}; last: {self.lines[-15:]}")
            self._pump(min(end, time.monotonic() + 0.2))

    def read_for(self, seconds: float) -> list[str]:
        """Every line printed in the next ``seconds``; MAVProxy must stay alive meanwhile."""
        start = len(self.lines)
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self._pump(end)
        self._checked = len(self.lines)
        return self.lines[start:]

    def send(self, command: str) -> None:
        self.proc.stdin.write(command.encode() + b"\n")
        self.proc.stdin.flush()


@contextmanager
def _mavproxy(tmp_path: Path, port: int, passphrase: str, strict: bool) -> Iterator[_Console]:
    """MAVProxy listening on ``port``, its signing key set from ``passphrase`` before any packet
    can arrive; ``strict`` turns `allow_unsigned` off. Stopped by PID on exit."""
    cmd = [
        sys.executable,
        str(MAVPROXY),
        f"--master=udpin:127.0.0.1:{port}",
        f"--state-basedir={tmp_path}",
        "--default-modules=link,signing,wp,param,mode,cmdlong,misc,arm",
    ]
    # MAVLINK20: signing needs MAVLink 2 ("You must be using MAVLink2 for signing" otherwise);
    # HOME: no ~/.mavinit.scr and no ~/.mavproxy/signing.keys of the user's get in
    env = dict(os.environ, MAVLINK20="1", HOME=str(tmp_path))
    mp = subprocess.Popen(
        cmd,
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        cwd=tmp_path,
        env=env,
    )
    console = _Console(mp)
    try:
        if strict:
            console.send("set allow_unsigned 0")
        console.send(f"signing key {passphrase}")
        console.expect("Setup signing key", 20)
        if strict:
            console.send("set allow_unsigned")  # echoes the current value
            line = console.expect("allow_unsigned", 5)
            assert line.split()[-1] == "False", line
        yield console
    finally:
        if mp.poll() is None:
            try:
                console.send("exit")
            except OSError:
                pass
            try:
                mp.wait(3)
            except subprocess.TimeoutExpired:
                mp.terminate()  # MAVProxy may ignore it for several seconds
                try:
                    mp.wait(3)
                except subprocess.TimeoutExpired:
                    mp.kill()
                    mp.wait(5)
        for stream in (mp.stdin, mp.stdout):
            stream.close()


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
    port = _free_port()
    spec, wpfile = _aircraft_and_mission(tmp_path)
    key = key_from_text(PASSPHRASE)
    with _mavproxy(tmp_path, port, PASSPHRASE, strict=True) as console:
        with SimProcess([spec], gcs_port=port, speedup=30.0, signing_key=key) as sim:
            console.expect(f"Detected vehicle {SYSID}:1", 20)
            console.expect(f"Received {N_PARAMS} parameters", 20)
            # right after connecting, MAVProxy's own mission fetch can swallow a `wp load`
            for attempt in range(3):
                console.send(f"wp load {wpfile}")
                try:
                    console.expect(UPLOADED, 8)
                    break
                except AssertionError:
                    if attempt == 2:
                        raise
            console.send("arm throttle")
            console.expect("COMPONENT_ARM_DISARM: ACCEPTED", 10)
            console.send("mode AUTO")
            console.expect("DO_SET_MODE: ACCEPTED", 10)
            console.expect("Mode AUTO", 10)
            for n in (1, 2):
                console.expect(f"waypoint {n}", 30)
            assert sim.popen.poll() is None


@pytest.mark.skipif(not MAVPROXY.exists(), reason="MAVProxy not installed in this venv")
@pytest.mark.timeout(60)
def test_mavproxy_with_a_wrong_key_cannot_command_the_signed_sim(tmp_path: Path) -> None:
    port = _free_port()
    spec, wpfile = _aircraft_and_mission(tmp_path)
    key = key_from_text(PASSPHRASE)
    with _mavproxy(tmp_path, port, "not-the-passphrase", strict=False) as console:
        with SimProcess([spec], gcs_port=port, speedup=30.0, signing_key=key) as sim:
            # MAVProxy hears the vehicle (allow_unsigned) and so addresses its commands to it
            console.expect(f"Detected vehicle {SYSID}:1", 20)
            console.send(f"wp load {wpfile}")
            console.expect("Loaded 2 waypoints from", 5)  # read from the file, nothing sent yet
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
