"""mavsdk (in-process, GCS role) flies the ArduPilot-dialect sim as a GCS written for ArduPilot
does with MissionRaw: home at item 0 and the plan from 1, upload, download (home at 0 is the
vehicle's own home), arm, start, mission progress to N/N and, as ArduPlane does when its mission
ends, RTL. The sim runs in a child process the test starts and stops by PID."""

from __future__ import annotations

import math
import socket
import threading
import time

import pytest

import vehicles
from sim.geo import LocalFrame
from sim.runner import SimProcess

mavsdk = pytest.importorskip("mavsdk")
from mavsdk import ComponentType, Configuration, Mavsdk, log_subscribe  # noqa: E402
from mavsdk.plugins.action import Action  # noqa: E402
from mavsdk.plugins.mission_raw import MissionItem, MissionRaw  # noqa: E402
from mavsdk.plugins.telemetry import FlightMode, Telemetry  # noqa: E402


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.timeout(90)
def test_mavsdk_uploads_downloads_arms_starts_and_sees_progress_to_the_end():
    log_subscribe(lambda level, msg, f, line: level < 3)  # keep the test output quiet
    port = _free_port()
    init = vehicles.InitialState(lat_deg=25.1855, lon_deg=-80.861, alt_m=200.0, heading_deg=90)
    spec = vehicles.spec.replace(vehicles.default_spec(7), initial=init)
    f = LocalFrame(init.lat_deg, init.lon_deg)
    pts = [(-3000, -3000), (0, 800), (800, 800), (800, 0)]  # item 0: a stale home, replaced
    items = []
    for i, (n, e) in enumerate(pts):
        lat, lon = f.to_latlon(n, e)
        items.append(
            MissionItem(
                seq=i,
                frame=6,
                command=16,
                current=int(i == 1),
                autocontinue=1,
                param1=0,
                param2=30.0,
                param3=0,
                param4=math.nan,
                x=int(lat * 1e7),
                y=int(lon * 1e7),
                z=20.0,
                mission_type=0,
            )
        )
    with Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION)) as m:
        m.add_any_connection(f"udpin://127.0.0.1:{port}")
        with SimProcess([spec], gcs_port=port, speedup=50.0) as proc:
            assert proc.ports, "sim process reported no vehicle"
            system = m.first_autopilot(10.0)
            assert system is not None and system.get_system_id() == 7
            mr, act, tel = MissionRaw(system), Action(system), Telemetry(system)
            mr.upload_mission(items)
            got = mr.download_mission()
            assert [(i.seq, i.command, i.x, i.y) for i in got[1:]] == [
                (i.seq, i.command, i.x, i.y) for i in items[1:]
            ]
            home = got[0]
            assert (home.seq, home.command) == (0, 16)
            assert abs(home.x - init.lat_deg * 1e7) <= 1 and abs(home.y - init.lon_deg * 1e7) <= 1
            done = threading.Event()
            progress: list[tuple[int, int]] = []

            def on_progress(p, _ud=None):
                progress.append((p.current, p.total))
                if p.total == len(items) and p.current == p.total:
                    done.set()

            mr.subscribe_mission_progress(on_progress)
            act.arm()
            assert tel.armed()
            mr.start_mission()
            assert done.wait(60.0), f"progress stopped at {progress[-3:]}"
            # mavsdk updates its finished flag from the same MISSION_CURRENT, maybe a little later
            deadline = time.monotonic() + 5.0
            while not mr.is_mission_finished() and time.monotonic() < deadline:
                time.sleep(0.05)
            assert mr.is_mission_finished()
            # ArduPlane at the end of its mission: "Mission complete, changing mode to RTL"
            deadline = time.monotonic() + 5.0
            while tel.flight_mode() != FlightMode.RETURN_TO_LAUNCH and time.monotonic() < deadline:
                time.sleep(0.05)
            assert tel.flight_mode() == FlightMode.RETURN_TO_LAUNCH
            assert proc.popen.poll() is None  # the vehicle is alive until we stop it
        assert proc.popen.returncode is not None
