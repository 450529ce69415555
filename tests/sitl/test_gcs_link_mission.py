"""gcs.link flies the sim: a hand-made 4-waypoint MissionCommand and a keep-in/keep-out fence are
uploaded, the aircraft is started and flies it, and the AirVehicleStates show CurrentWaypoint going
through the waypoint Numbers with their AssociatedTasks, on the vehicle's sim-time clock; then a
new MissionCommand replaces the mission in flight without a gap."""

from __future__ import annotations

import pytest
from gcs_link_support import HOME, aircraft, flying, free_port, mission_command, run, until

from gcs.link import Fleet
from gcs.mission_items import fence_items
from services.geometry.frame import LocalFrame
from services.messages import cmasi

SPEEDUP = 40.0
# the test aircraft are ArduPilots (the vehicles' default autopilot): the gcs writes their home
# at item 0 and the plan from item 1 (gcs.autopilot_dialect.home_at_zero)
HOME_ITEM = int(aircraft(0).autopilot == "ardupilot")
BOX = [(0.0, 700.0), (600.0, 700.0), (600.0, 0.0), (0.0, 0.0)]
TASKS = [[], [10], [10, 11], [11]]


def zones():
    frame = LocalFrame(*HOME)
    keep_in = cmasi.KeepInZone(
        ZoneID=1,
        Boundary=cmasi.Rectangle(
            CenterPoint=cmasi.Location3D(Latitude=HOME[0], Longitude=HOME[1]),
            Width=6000,
            Height=6000,
        ),
    )
    lat, lon = frame.to_latlon(-2000.0, -2000.0)
    keep_out = cmasi.KeepOutZone(
        ZoneID=2,
        Boundary=cmasi.Circle(
            CenterPoint=cmasi.Location3D(Latitude=lat, Longitude=lon), Radius=200
        ),
    )
    return fence_items([keep_in], [keep_out], frame)


def waypoint_track(states: list[cmasi.AirVehicleState]) -> list[tuple[int, list[int]]]:
    """(CurrentWaypoint, AssociatedTasks) as it changes, from the first non-zero waypoint on."""
    out: list[tuple[int, list[int]]] = []
    for s in states:
        key = (s.CurrentWaypoint, list(s.AssociatedTasks))
        if (out or s.CurrentWaypoint) and (not out or out[-1] != key):
            out.append(key)
    return out


def in_mission_until_the_end(states: list[cmasi.AirVehicleState], last_waypoint: int) -> int:
    """Index of the first state in mission mode; from there every state is in mission mode until
    the plan is flown out (an ArduPlane goes RTL once its mission is complete, a PX4 holds)."""
    started = next(i for i, s in enumerate(states) if s.Mode == cmasi.NavigationMode.Waypoint)
    after = states[started:]
    left = next((i for i, s in enumerate(after) if s.Mode != cmasi.NavigationMode.Waypoint), None)
    if left is not None:
        assert all(s.CurrentWaypoint == last_waypoint for s in after[left:]), "left mission mode"
        assert not after[left].AssociatedTasks
    return started


@pytest.mark.timeout(40)
def test_upload_fence_and_mission_start_and_fly_it_with_current_waypoint_and_tasks():
    port = free_port()
    states: list[cmasi.AirVehicleState] = []

    async def body():
        async with Fleet(
            [f"udpin://127.0.0.1:{port}"], entity_ids=[3], on_state=states.append
        ) as fleet:
            with flying([aircraft(3)], port, SPEEDUP) as runner:
                (v,) = await fleet.wait_for([3], timeout_s=10)
                fence = zones()
                report = await fleet.fly(mission_command(3, BOX, TASKS, command_id=7), fence)
                zones_loaded = len(runner.vehicles[0].fence.zones)
                await until(lambda: v.progress.finished, 20, "the mission to finish")
                n = len(states)
                await until(lambda: len(states) > n + 4, 5, "states after the end")
                return v, report, fence, zones_loaded

    v, report, fence, zones_loaded = run(body(), 35)
    # [home] + DO_CHANGE_SPEED (Number 1) + 4 NAV_WAYPOINTs; fence: 4 polygon vertices + 1 circle
    assert (report.items, report.fence_items, report.replaced) == (5 + HOME_ITEM, 5, False)
    assert v.mission.home == bool(HOME_ITEM) and v.assembler.autopilot_name == "ArduPilot"
    assert report.entity_id == 3 and report.command_id == 7 and report.seconds < 3.0
    assert len(fence) == 5 and zones_loaded == 2
    assert waypoint_track(states) == [(1, []), (2, [10]), (3, [10, 11]), (4, [11]), (4, [])]
    assert v.progress.waypoints_reached == [1, 2, 3, 4]
    assert v.progress.current == v.progress.total == 5 + HOME_ITEM
    flying_states = [s for s in states if s.CurrentWaypoint]
    in_mission_until_the_end(states, last_waypoint=4)
    assert {s.CurrentCommand for s in flying_states} == {7}
    times = [s.Time for s in states]
    assert all(b >= a for a, b in zip(times, times[1:], strict=False)) and times[-1] > times[0], (
        "Time in sim ms must increase"
    )
    assert 60_000 < times[-1] - flying_states[0].Time < 300_000  # ~2.6 km at 22 m/s, in sim ms


@pytest.mark.timeout(40)
def test_a_new_mission_command_replaces_the_mission_in_flight_without_a_gap():
    port = free_port()
    states: list[cmasi.AirVehicleState] = []

    async def body():
        async with Fleet(
            [f"udpin://127.0.0.1:{port}"], entity_ids=[4], on_state=states.append
        ) as fleet:
            with flying([aircraft(4)], port, SPEEDUP):
                (v,) = await fleet.wait_for([4], timeout_s=10)
                first = await fleet.fly(mission_command(4, BOX, TASKS, command_id=1))
                await until(lambda: 2 in v.progress.waypoints_reached, 15, "waypoint 2 reached")
                mark = len(states)
                new = mission_command(
                    4,
                    [(1200.0, 700.0), (1200.0, -300.0), (300.0, -300.0)],
                    [[20], [20], [21]],
                    command_id=2,
                    first_number=101,
                )
                second = await fleet.fly(new)
                await until(lambda: v.progress.finished, 20, "the new mission to finish")
                n = len(states)
                await until(lambda: len(states) > n + 4, 5, "states after the end")
                return v, first, second, mark

    v, first, second, mark = run(body(), 35)
    assert not first.replaced and second.replaced
    assert second.items == 4 + HOME_ITEM and second.command_id == 2
    after = states[mark:]
    track = [k for k in waypoint_track(after) if k[0] != 0]
    new_part = [k for k in track if k[0] > 100]
    old_part = track[: len(track) - len(new_part)]  # may be empty if no sample fell in between
    assert all(k[0] in (2, 3) for k in old_part), track  # the old mission, then only the new one
    assert new_part == [(101, [20]), (102, [20]), (103, [21]), (103, [])]
    # no gap: the vehicle stays in mission mode and reports on, every ~250 sim ms, throughout
    started = in_mission_until_the_end(states, last_waypoint=103)
    times = [s.Time for s in states[started:]]
    assert max(b - a for a, b in zip(times, times[1:], strict=False)) <= 600
    assert {s.CurrentCommand for s in after if s.CurrentWaypoint > 100} == {2}
    assert v.progress.waypoints_reached == [101, 102, 103]
    assert [u.command_id for u in v.uploads] == [1, 2]
