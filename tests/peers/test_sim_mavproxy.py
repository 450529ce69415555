"""MAVProxy (headless, scripted through stdin) flies the sim: parameter fetch, `wp load`,
`wp list`, `arm throttle`, `mode AUTO`, then every waypoint. Both processes are started and
stopped by the test, by PID, with bounded waits."""

from __future__ import annotations

import os
import select
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

import vehicles
from sim.geo import LocalFrame
from sim.params import default_params
from sim.runner import SimProcess

MAVPROXY = Path(sys.executable).with_name("mavproxy.py")


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class _Console:
    """MAVProxy's stdout, read line by line with deadlines."""

    def __init__(self, proc: subprocess.Popen) -> None:
        self.proc = proc
        self.lines: list[str] = []

    def expect(self, text: str | tuple[str, ...], timeout: float) -> str:
        wanted = (text,) if isinstance(text, str) else text
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            ready, _, _ = select.select([self.proc.stdout], [], [], 0.2)
            if ready:
                line = self.proc.stdout.readline()
                if not line:
                    break
                self.lines.append(line.rstrip())
                if any(w in line for w in wanted):
                    return line
        raise AssertionError(f"MAVProxy never printed {text!r}; last lines: {self.lines[-15:]}")

    def send(self, command: str) -> None:
        self.proc.stdin.write(command + "\n")
        self.proc.stdin.flush()


@pytest.mark.skipif(not MAVPROXY.exists(), reason="MAVProxy not installed in this venv")
@pytest.mark.timeout(90)
def test_mavproxy_loads_lists_arms_and_flies_the_mission(tmp_path):
    port = _free_port()
    init = vehicles.InitialState(lat_deg=25.1855, lon_deg=-80.861, alt_m=200.0, heading_deg=90)
    spec = vehicles.spec.replace(vehicles.default_spec(9), initial=init)
    f = LocalFrame(init.lat_deg, init.lon_deg)
    lines = ["QGC WPL 110"]
    for i, (n, e) in enumerate([(0, 800), (800, 800), (800, 0)]):
        lat, lon = f.to_latlon(n, e)
        row = [i, int(i == 0), 6, 16, 0, 30, 0, 0, f"{lat:.7f}", f"{lon:.7f}", 20, 1]
        lines.append("\t".join(map(str, row)))
    wpfile = tmp_path / "square.txt"
    wpfile.write_text("\n".join(lines) + "\n")
    cmd = [
        sys.executable,
        str(MAVPROXY),
        f"--master=udpin:127.0.0.1:{port}",
        f"--state-basedir={tmp_path}",
        "--default-modules=link,wp,param,mode,cmdlong,misc,arm",
    ]
    mp = subprocess.Popen(
        cmd,
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        cwd=tmp_path,
        env=dict(os.environ, MAVLINK20="1"),
    )
    console = _Console(mp)
    try:
        with SimProcess([spec], gcs_port=port, speedup=30.0) as sim:
            console.expect("Detected vehicle 9:1", 20)
            # the parameter fetch completes
            console.expect(
                f"Received {len(default_params(1, 20, 15, 30, 30, 100, 1))} parameters", 20
            )
            # MAVProxy does not always echo the ACK; the vehicle's statustext and the
            # download below show that the upload was accepted either way. Right after
            # connecting, MAVProxy's own mission fetch can swallow a `wp load` (it then never
            # sends the count), so an operator's retry is allowed.
            accepted = ("Got MISSION_ACK: TYPE_MISSION: ACCEPTED", "Mission accepted")
            for attempt in range(3):
                console.send(f"wp load {wpfile}")
                try:
                    console.expect(accepted, 8)
                    break
                except AssertionError:
                    if attempt == 2:
                        raise
            for attempt in range(3):  # MAVProxy's download can stall under load: ask again
                console.send("wp list")
                try:
                    console.expect("Saved 3 waypoints", 10)
                    break
                except AssertionError:
                    if attempt == 2:
                        raise
            # the three uploaded waypoints read back (MAVProxy prints each download it does)
            listed = {ln for ln in console.lines if ln.startswith("16 6 ")}
            assert len(listed) == 3
            console.send("arm throttle")
            console.expect("COMPONENT_ARM_DISARM: ACCEPTED", 10)
            console.send("mode AUTO")
            console.expect("DO_SET_MODE: ACCEPTED", 10)
            console.expect("Mode AUTO", 10)
            for n in (1, 2, 3):
                console.expect(f"waypoint {n}", 30)
            # "waypoint 3" is MISSION_CURRENT = item count: the vehicle's "mission complete";
            # MAVProxy also shows the vehicle's statustext, but not always before we look
            assert any("waypoint 3" in ln for ln in console.lines)
            assert sim.popen.poll() is None
    finally:
        if mp.poll() is None:
            try:
                console.send("exit")
            except OSError:
                pass
            try:
                mp.wait(3)
            except subprocess.TimeoutExpired:
                mp.kill()
                mp.wait(5)
        for stream in (mp.stdin, mp.stdout):
            stream.close()
