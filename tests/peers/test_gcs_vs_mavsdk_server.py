"""The gcs flies an independent vehicle implementation: mavsdk's server components (autopilot
side; tests/peers/mavsdk_server_vehicle.py, a child process) as the vehicle. The gcs discovers it,
uploads a MissionCommand and a fence, starts it (PX4-style modes, as that vehicle reports
MAV_AUTOPILOT_GENERIC) and follows its progress to N/N in the AirVehicleStates."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "sitl"))
from gcs_link_support import free_port, mission_command, run, until  # noqa: E402

from gcs.link import Fleet  # noqa: E402
from gcs.mission_items import MissionItem  # noqa: E402
from services.messages import cmasi  # noqa: E402

pytest.importorskip("mavsdk")
VEHICLE = Path(__file__).resolve().parent / "mavsdk_server_vehicle.py"
SYSID = 12
BOX = [(0.0, 500.0), (500.0, 500.0), (500.0, 0.0), (0.0, 0.0)]
TASKS = [[], [5], [5, 6], [6]]


def fence() -> list[MissionItem]:
    """One inclusion polygon (4 vertices) around the box, as FENCE items."""
    corners = [(45.29, -121.01), (45.29, -120.99), (45.31, -120.99), (45.31, -121.01)]
    return [
        MissionItem(
            seq=i, command=5001, frame=0, param1=4, x=int(la * 1e7), y=int(lo * 1e7), mission_type=1
        )
        for i, (la, lo) in enumerate(corners)
    ]


@pytest.mark.timeout(40)
def test_gcs_uploads_starts_and_sees_progress_to_the_end_on_a_mavsdk_server_vehicle():
    port = free_port()
    states: list[cmasi.AirVehicleState] = []

    async def body():
        async with Fleet(
            [f"udpin://127.0.0.1:{port}"], entity_ids=[SYSID], on_state=states.append
        ) as fleet:
            proc = subprocess.Popen(
                [sys.executable, str(VEHICLE), str(port), str(SYSID)],
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                text=True,
            )
            try:
                assert proc.stdout.readline().strip() == "VEHICLE READY"
                (v,) = await fleet.wait_for([SYSID], timeout_s=10)
                assert v.assembler.autopilot == 0  # MAV_AUTOPILOT_GENERIC: not our sim
                report = await fleet.fly(mission_command(SYSID, BOX, TASKS, command_id=3), fence())
                await until(lambda: v.progress.finished, 15, "progress to N/N")
                n = len(states)
                await until(lambda: len(states) > n + 3, 5, "states after the end")
                return v, report
            finally:
                proc.terminate()
                try:
                    proc.wait(5)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait(5)
                for stream in (proc.stdout, proc.stderr):
                    stream.close()

    v, report = run(body(), 35)
    assert (report.items, report.fence_items, report.replaced) == (5, 4, False)
    assert (v.progress.current, v.progress.total) == (5, 5)
    assert v.progress.reached == [0, 1, 2, 3, 4]
    assert v.progress.waypoints_reached == [1, 2, 3, 4]
    track = []
    for s in states:
        key = (s.CurrentWaypoint, s.AssociatedTasks)
        if s.CurrentWaypoint and (not track or track[-1] != key):
            track.append(key)
    assert track == [(1, []), (2, [5]), (3, [5, 6]), (4, [6]), (4, [])]
    last = states[-1]
    assert last.ID == SYSID and last.CurrentCommand == 3
    assert last.Mode == cmasi.NavigationMode.Waypoint  # PX4 AUTO.MISSION decoded
    assert abs(last.Location.Latitude - 45.3) < 1e-4 and abs(last.Location.Longitude + 121.0) < 1e-4
    assert last.Location.Altitude == pytest.approx(700.0, abs=0.01)
    assert last.EnergyAvailable == pytest.approx(88, abs=1.5)
    times = [s.Time for s in states]
    assert times == sorted(times)
