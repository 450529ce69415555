"""ArduPilot's home convention seen by an independent ground station: MAVProxy loads a QGC WPL
file whose line 0 is a home line (as MAVProxy's and QGroundControl's own `wp save` write it),
uploads it to the ArduPilot-dialect sim, lists it back and finds the vehicle's home at 0 (not the
file's line 0), and the aircraft flies items 1..n and never goes near the file's home point.
Both processes are started and stopped by the test, by PID, with bounded waits."""

from __future__ import annotations

import math
import select
import socket
import threading
import time
from pathlib import Path

import pytest
from mavproxy_support import MAVPROXY, SYSID, UPLOADED, aircraft_and_mission, free_port, mavproxy
from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from sim.geo import LocalFrame
from sim.runner import SimProcess

POINTS_NE = [(0, 800), (800, 800), (800, 0)]
STALE_HOME_NE = (-3000.0, -3000.0)  # the file's home line: 4.2 km from the real home


def _watch(
    sim_port: int, seconds: float, track: list[tuple[float, float]], reached: list[int]
) -> None:
    """Collect the positions (lat, lon) and MISSION_ITEM_REACHED seqs the sim sends a second
    peer, until the last item is reached or ``seconds`` pass."""
    mav = mavlink2.MAVLink(None, srcSystem=251, srcComponent=190)
    mav.robust_parsing = True
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        hb = mav.heartbeat_encode(mavlink2.MAV_TYPE_GCS, mavlink2.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        sock.sendto(hb.pack(mav), ("127.0.0.1", sim_port))
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            if not select.select([sock], [], [], left)[0]:
                continue
            for msg in mav.parse_buffer(sock.recv(65535)) or []:
                kind = msg.get_type()
                if kind == "GLOBAL_POSITION_INT":
                    track.append((msg.lat * 1e-7, msg.lon * 1e-7))
                elif kind == "MISSION_ITEM_REACHED":
                    reached.append(msg.seq)
                    if msg.seq == len(POINTS_NE):
                        return


def _saved_rows(path: Path) -> list[list[str]]:
    lines = path.read_text().splitlines()
    assert lines[0].startswith("QGC WPL 110"), lines[:1]
    return [ln.split("\t") for ln in lines[1:] if ln.strip()]


@pytest.mark.skipif(not MAVPROXY.exists(), reason="MAVProxy not installed in this venv")
@pytest.mark.timeout(120)
def test_mavproxy_sees_home_at_0_and_the_aircraft_never_flies_to_the_files_home(
    tmp_path: Path,
) -> None:
    port = free_port()
    spec, wpfile = aircraft_and_mission(tmp_path, POINTS_NE, home_ne=STALE_HOME_NE)
    init = spec.initial
    frame = LocalFrame(init.lat_deg, init.lon_deg)
    stale_home = frame.to_latlon(*STALE_HOME_NE)
    with mavproxy(tmp_path, port) as console:
        with SimProcess([spec], gcs_port=port, speedup=30.0) as sim:
            console.expect(f"Detected vehicle {SYSID}:1", 20)
            console.retry(f"wp load {wpfile}", UPLOADED, 8)
            # `wp list` downloads the mission and saves it as MAVProxy writes WPL files
            line = console.retry("wp list", "Saved", 10)
            rows = _saved_rows(tmp_path / line.split(" to ")[-1].strip())
            track: list[tuple[float, float]] = []
            reached: list[int] = []
            watcher = threading.Thread(target=_watch, args=(sim.ports[SYSID], 60.0, track, reached))
            watcher.start()
            time.sleep(0.5)  # the watcher's heartbeat makes the sim send to it too
            console.send("arm throttle")
            console.expect("COMPONENT_ARM_DISARM: ACCEPTED", 10)
            console.send("mode AUTO")
            console.expect("Mode AUTO", 10)
            watcher.join(65.0)
            assert sim.popen.poll() is None
    # the listing: home at 0 is the vehicle's own home, the plan follows at 1..n unchanged
    assert len(rows) == 1 + len(POINTS_NE), rows
    home = rows[0]
    assert int(home[0]) == 0 and int(home[3]) == 16, home
    assert math.isclose(float(home[8]), init.lat_deg, abs_tol=1e-6), home
    assert math.isclose(float(home[9]), init.lon_deg, abs_tol=1e-6), home
    for seq, (row, (n, e)) in enumerate(zip(rows[1:], POINTS_NE, strict=True), start=1):
        lat, lon = frame.to_latlon(n, e)
        assert int(row[0]) == seq and int(row[3]) == 16, row
        assert math.isclose(float(row[8]), lat, abs_tol=1e-6), row
        assert math.isclose(float(row[9]), lon, abs_tol=1e-6), row
    # the flight: items 1..n reached in order, never item 0; never near the file's home line
    assert reached == list(range(1, len(POINTS_NE) + 1)), reached
    assert track, "no position seen"
    nearest = min(math.dist(frame.to_ne(lat, lon), frame.to_ne(*stale_home)) for lat, lon in track)
    assert nearest > 2500.0, f"flew within {nearest:.0f} m of the file's home line"
