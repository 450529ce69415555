"""MAVProxy as a test peer: started headless and scripted through stdin, its console read with
deadlines, stopped by PID; and the aircraft + QGC WPL mission file the MAVProxy tests fly."""

from __future__ import annotations

import os
import select
import socket
import subprocess
import sys
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

import vehicles
from sim.geo import LocalFrame
from sim.vehicle import SimVehicle

MAVPROXY = Path(sys.executable).with_name("mavproxy.py")
MODULES = "link,wp,param,mode,cmdlong,misc,arm"
UPLOADED = ("Got MISSION_ACK: TYPE_MISSION: ACCEPTED", "Mission accepted")
SYSID = 9


def _n_params() -> int:
    """How many parameters the default (ArduPilot-dialect) aircraft offers: its dialect's table
    plus whatever is added to it (the energy failsafe's entries)."""
    v = SimVehicle(vehicles.default_spec(SYSID), gcs_port=9)
    try:
        return len(v.params)
    finally:
        v.close()


N_PARAMS = _n_params()


def free_port() -> int:
    """A UDP port on 127.0.0.1 nobody holds right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Console:
    """MAVProxy's stdout with deadlines, read in raw chunks: its prompt ("LOITER> ") ends no
    line, so a readline() could block while MAVProxy prints nothing else."""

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

    def retry(self, command: str, text: str | tuple[str, ...], timeout: float, tries: int = 3):
        """Send ``command`` until ``text`` shows, as an operator would: right after connecting
        MAVProxy's own mission fetch can swallow a `wp load`, and a `wp list` can stall."""
        for attempt in range(tries):
            self.send(command)
            try:
                return self.expect(text, timeout)
            except AssertionError:
                if attempt == tries - 1:
                    raise
        return None


@contextmanager
def mavproxy(tmp_path: Path, port: int, modules: str = MODULES) -> Iterator[Console]:
    """MAVProxy listening with udpin on ``port``; stopped by PID on exit (`exit`, then SIGTERM,
    then SIGKILL: it may ignore SIGTERM for seconds)."""
    cmd = [
        sys.executable,
        str(MAVPROXY),
        f"--master=udpin:127.0.0.1:{port}",
        f"--state-basedir={tmp_path}",
        f"--default-modules={modules}",
    ]
    # MAVLINK20: our sim speaks MAVLink 2 only (and signing needs it);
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
    try:
        yield Console(mp)
    finally:
        if mp.poll() is None:
            try:
                mp.stdin.write(b"exit\n")
                mp.stdin.flush()
            except OSError:
                pass
            for stop in (None, mp.terminate, mp.kill):
                if stop is not None:
                    stop()
                try:
                    mp.wait(3)
                    break
                except subprocess.TimeoutExpired:
                    continue
        for stream in (mp.stdin, mp.stdout):
            stream.close()


def aircraft_and_mission(
    tmp_path: Path,
    points_ne: Sequence[tuple[float, float]],
    home_ne: tuple[float, float] = (0.0, 0.0),
) -> tuple[vehicles.VehicleSpec, Path]:
    """Vehicle SYSID circling in LOITER, and a QGC WPL file as MAVProxy's and QGroundControl's
    `wp save` write it for ArduPilot: line 0 the home (at ``home_ne`` north/east metres from the
    vehicle, absolute altitude), then waypoints 1..n at these north/east offsets (m), 20 m above
    home, acceptance radius 30 m."""
    init = vehicles.InitialState(lat_deg=25.1855, lon_deg=-80.861, alt_m=200.0, heading_deg=90)
    spec = vehicles.spec.replace(vehicles.default_spec(SYSID), initial=init)
    frame = LocalFrame(init.lat_deg, init.lon_deg)
    lat, lon = frame.to_latlon(*home_ne)
    home = [0, 0, 0, 16, 0, 0, 0, 0, f"{lat:.7f}", f"{lon:.7f}", init.alt_m, 1]
    lines = ["QGC WPL 110", "\t".join(map(str, home))]
    for i, (n, e) in enumerate(points_ne, start=1):
        lat, lon = frame.to_latlon(n, e)
        row = [i, int(i == 1), 6, 16, 0, 30, 0, 0, f"{lat:.7f}", f"{lon:.7f}", 20, 1]
        lines.append("\t".join(map(str, row)))
    wpfile = tmp_path / "mission.txt"
    wpfile.write_text("\n".join(lines) + "\n")
    return spec, wpfile
