"""mavsdk's Mission plugin, which MAVSDK writes for PX4's conventions (item 0 is the first flown
item, AUTO.MISSION as PX4 encodes it), flies the PX4-dialect sim unchanged: upload, download,
arm, start, progress to N/N, finished, and the flight mode decoded as MISSION. The sim runs in a
child process the test starts and stops by PID."""

from __future__ import annotations

import threading
import time

import pytest

import vehicles
from sim.geo import LocalFrame
from sim.runner import SimProcess

mavsdk = pytest.importorskip("mavsdk")
from mavproxy_support import free_port  # noqa: E402
from mavsdk import ComponentType, Configuration, Mavsdk, log_subscribe  # noqa: E402
from mavsdk.plugins.action import Action  # noqa: E402
from mavsdk.plugins.mission import Mission, MissionItem, MissionPlan  # noqa: E402
from mavsdk.plugins.telemetry import FlightMode, Telemetry  # noqa: E402

SYSID = 11
POINTS_NE = [(0, 800), (800, 800), (800, 0)]


def _plan(frame: LocalFrame) -> list[MissionItem]:
    items = []
    for n, e in POINTS_NE:
        lat, lon = frame.to_latlon(n, e)
        items.append(
            MissionItem(
                latitude_deg=lat,
                longitude_deg=lon,
                relative_altitude_m=20.0,
                speed_m_s=24.0,
                is_fly_through=True,
                gimbal_pitch_deg=float("nan"),
                gimbal_yaw_deg=float("nan"),
                camera_action=MissionItem.CameraAction.NONE,
                loiter_time_s=float("nan"),
                camera_photo_interval_s=float("nan"),
                acceptance_radius_m=30.0,
                yaw_deg=float("nan"),
                camera_photo_distance_m=float("nan"),
                vehicle_action=MissionItem.VehicleAction.NONE,
            )
        )
    return items


@pytest.mark.timeout(90)
def test_mavsdk_mission_plugin_flies_the_px4_sim() -> None:
    log_subscribe(lambda level, msg, f, line: level < 3)  # keep the test output quiet
    port = free_port()
    init = vehicles.InitialState(lat_deg=25.1855, lon_deg=-80.861, alt_m=200.0, heading_deg=90)
    spec = vehicles.spec.replace(vehicles.default_spec(SYSID), initial=init, autopilot="px4")
    items = _plan(LocalFrame(init.lat_deg, init.lon_deg))
    with Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION)) as m:
        m.add_any_connection(f"udpin://127.0.0.1:{port}")
        with SimProcess([spec], gcs_port=port, speedup=50.0) as proc:
            system = m.first_autopilot(10.0)
            assert system is not None and system.get_system_id() == SYSID
            mission, act, tel = Mission(system), Action(system), Telemetry(system)
            mission.upload_mission(MissionPlan(items))
            got = mission.download_mission().mission_items
            assert [(round(i.latitude_deg, 6), round(i.longitude_deg, 6)) for i in got] == [
                (round(i.latitude_deg, 6), round(i.longitude_deg, 6)) for i in items
            ]
            assert [i.speed_m_s for i in got] == [24.0] * len(items)
            done = threading.Event()
            progress: list[tuple[int, int]] = []

            def on_progress(p, _ud=None) -> None:
                progress.append((p.current, p.total))
                if p.total == len(items) and p.current == p.total:
                    done.set()

            mission.subscribe_mission_progress(on_progress)
            act.arm()
            assert tel.armed()
            mission.start_mission()
            deadline = time.monotonic() + 5.0
            while tel.flight_mode() != FlightMode.MISSION and time.monotonic() < deadline:
                time.sleep(0.05)
            assert tel.flight_mode() == FlightMode.MISSION  # PX4 AUTO.MISSION, decoded by mavsdk
            assert done.wait(60.0), f"progress stopped at {progress[-3:]}"
            # every item flown in order, the first one included (PX4: item 0 is flown)
            currents = [c for c, _ in progress]
            assert currents == sorted(currents) and currents[-1] == len(items)
            assert 1 in currents  # item 0 reached
            deadline = time.monotonic() + 5.0
            while not mission.is_mission_finished() and time.monotonic() < deadline:
                time.sleep(0.05)
            assert mission.is_mission_finished()
            assert proc.popen.poll() is None
        assert proc.popen.returncode is not None
