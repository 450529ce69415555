"""MAVProxy (headless, scripted through stdin) flies the sim: parameter fetch, `wp load`,
`wp list`, `arm throttle`, `mode AUTO`, then every waypoint. Both processes are started and
stopped by the test, by PID, with bounded waits."""

from __future__ import annotations

from pathlib import Path

import pytest
from mavproxy_support import (
    MAVPROXY,
    N_PARAMS,
    SYSID,
    UPLOADED,
    aircraft_and_mission,
    free_port,
    mavproxy,
)

from sim.runner import SimProcess


@pytest.mark.skipif(not MAVPROXY.exists(), reason="MAVProxy not installed in this venv")
@pytest.mark.timeout(90)
def test_mavproxy_loads_lists_arms_and_flies_the_mission(tmp_path: Path) -> None:
    port = free_port()
    spec, wpfile = aircraft_and_mission(tmp_path, [(0, 800), (800, 800), (800, 0)])
    with mavproxy(tmp_path, port) as console:
        with SimProcess([spec], gcs_port=port, speedup=30.0) as sim:
            console.expect(f"Detected vehicle {SYSID}:1", 20)
            console.expect(f"Received {N_PARAMS} parameters", 20)
            # MAVProxy does not always echo the ACK; the vehicle's statustext and the download
            # below show that the upload was accepted either way
            console.retry(f"wp load {wpfile}", UPLOADED, 8)
            console.retry("wp list", "Saved 4 waypoints", 10)  # home at 0, then the 3
            # the three uploaded waypoints read back (MAVProxy prints each download it does)
            listed = {ln for ln in console.lines if ln.startswith("16 6 ")}
            assert len(listed) == 3
            console.send("arm throttle")
            console.expect("COMPONENT_ARM_DISARM: ACCEPTED", 10)
            console.send("mode AUTO")
            console.expect("DO_SET_MODE: ACCEPTED", 10)
            console.expect("Mode AUTO", 10)
            # ArduPilot: item 0 is home, so the mission is current at 1 from the upload on
            # (MAVProxy prints "waypoint 1" then) and the flight moves on to 2 and 3
            assert any("waypoint 1" in ln for ln in console.lines)
            for n in (2, 3):
                console.expect(f"waypoint {n}", 30)
            # the last item flown, ArduPlane ends its mission in RTL, as MAVProxy shows
            console.expect("Mode RTL", 60)
            assert sim.popen.poll() is None
