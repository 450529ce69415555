"""RendezvousTask speed trim while on task: slower when ahead, faster when behind, within the
vehicles' speed limits, commanded sparingly, and nominal again at the end."""

import pytest

from services.messages import cmasi, uxnative, uxtask
from services.tasks.rendezvous import RendezvousTask
from tests.unit.rendezvous_support import (
    MEET,
    SPEED,
    TASK,
    air_state,
    aircraft,
    rendezvous_task,
)
from tests.unit.tasks_support import loc, plan_options, start_task


def mission(vid, east, first=1):
    """Waypoints from 3000 m south of the meeting point to it, then the terminal copy."""
    wps = []
    for k, (n, tagged) in enumerate([(0.0, True), (3000.0, True), (3000.0, False)]):
        where = loc(n, east, 500.0)
        wps.append(
            cmasi.Waypoint(
                Latitude=where.Latitude,
                Longitude=where.Longitude,
                Number=first + k,
                NextWaypoint=first + min(k + 1, 2),
                AssociatedTasks=[TASK] if tagged else [],
            )
        )
    return cmasi.MissionCommand(CommandID=vid, VehicleID=vid, FirstWaypoint=first, WaypointList=wps)


def on_task(vehicles=(1, 2), configs=None):
    configs = configs or [aircraft(v) for v in vehicles]
    bus, svc, _, rec = start_task(RendezvousTask, rendezvous_task(MEET), configs)
    plan_options(bus, rec, TASK, entities=vehicles)
    missions = [mission(v, 100.0 * v) for v in vehicles]
    bus.publish(
        uxtask.UniqueAutomationResponse(
            ResponseID=1, OriginalResponse=cmasi.AutomationResponse(MissionCommandList=missions)
        )
    )
    bus.run_until_idle()
    return bus, svc, rec


def fly(bus, vid, left_m, t_ms, on=True):
    """A state of ``vid`` with ``left_m`` to go, at scenario time t_ms."""
    bus.run_until(t_ms)
    state = air_state(
        vid, 3000.0 - left_m, 100.0 * vid, time=t_ms, tasks=[TASK] if on else [], wp=2
    )
    bus.publish(state)
    bus.run_until_idle()


def speeds(rec, vid):
    out = []
    for c in rec.of(cmasi.VehicleActionCommand):
        if c.VehicleID == vid:
            (action,) = c.VehicleActionList
            assert isinstance(action, uxnative.SpeedOverrideAction)
            assert action.VehicleID == vid and action.AssociatedTaskList == [TASK]
            out.append(action.Speed)
    return out


def test_the_vehicle_ahead_slows_and_the_one_behind_speeds_up():
    bus, svc, rec = on_task()
    fly(bus, 2, 2050.0, 0)  # alone on its way: nominal speed, nothing to command
    assert speeds(rec, 2) == []
    fly(bus, 1, 1950.0, 0)
    fly(bus, 2, 2050.0, 0)
    (slow,), (fast,) = speeds(rec, 1), speeds(rec, 2)
    # both aim at the mean arrival, 100 s: 19.5 and 20.5 m/s, trimmed by the gain of 2
    assert slow == pytest.approx(18.5) and fast == pytest.approx(21.5)
    assert rec.of(uxtask.TaskActive) and bus.faults == []


def test_speeds_stay_within_minimum_and_maximum():
    bus, svc, rec = on_task()
    fly(bus, 2, 4000.0, 0)
    fly(bus, 1, 1000.0, 0)
    fly(bus, 2, 4000.0, 100)
    assert speeds(rec, 1) == [15.0]  # MinimumSpeed
    assert speeds(rec, 2) == [30.0]  # MaximumSpeed


def test_commands_only_on_a_big_change_or_every_2_s():
    bus, svc, rec = on_task()
    sent_at = []
    for k in range(50):  # 5 s of 10 Hz telemetry; vehicle 2 crawls, so our speed drifts down
        t = 100 * k
        fly(bus, 2, 2050.0 - 0.5 * k, t)
        before = len(speeds(rec, 1))
        fly(bus, 1, 1950.0 - 2.0 * k, t)
        sent_at += [t] * (len(speeds(rec, 1)) - before)
    drift = speeds(rec, 1)
    assert sent_at[0] == 0 and len(sent_at) >= 2  # small changes: refreshed...
    assert all(b - a >= 2000 for a, b in zip(sent_at, sent_at[1:], strict=False))  # ...every 2 s
    assert all(abs(b - a) <= 0.5 for a, b in zip(drift, drift[1:], strict=False))
    fly(bus, 2, 4000.0, 5000)  # the other vehicle suddenly far behind: a big change, at once
    fly(bus, 1, 1850.0, 5000)
    assert len(speeds(rec, 1)) == len(drift) + 1 and speeds(rec, 1)[-1] == 15.0


def test_a_neighbour_without_configuration_counts_at_our_speed_without_a_fault():
    bus, svc, rec = on_task(vehicles=(1, 2), configs=[aircraft(1)])
    fly(bus, 2, 2050.0, 0)
    fly(bus, 1, 1950.0, 0)
    # fixed at 20 m/s it arrives in 102.5 s: we must too (1950 m / 102.5 s, gain 2)
    assert speeds(rec, 1) == [pytest.approx(3 * 1950.0 / 102.5 - 2 * SPEED)]
    assert bus.faults == []  # (its planning error, no configuration, is the base's)


def test_a_slow_neighbour_close_by_counts_as_its_time_to_go():
    """The original skips a neighbour whose distance is below our speed in m/s."""
    slow = cmasi.EntityConfiguration(ID=2, NominalSpeed=2.0, NominalAltitude=500.0)
    bus, svc, rec = on_task(configs=[aircraft(1), slow])
    fly(bus, 2, 15.0, 0)  # 15 m at 2 m/s: 7.5 s to go
    fly(bus, 1, 1950.0, 0)
    assert speeds(rec, 1) == [30.0]  # hurry: it is there in seconds


def test_leaving_the_task_restores_the_nominal_speed():
    bus, svc, rec = on_task()
    fly(bus, 2, 4000.0, 0)
    fly(bus, 1, 1000.0, 0)
    fly(bus, 1, 0.0, 500, on=False)
    assert speeds(rec, 1) == [15.0, SPEED]
    assert rec.of(uxtask.TaskComplete)


def test_ground_vehicles_get_no_speed_commands():
    ground = cmasi.EntityConfiguration(ID=1, NominalSpeed=10.0, NominalAltitude=0.0)
    bus, svc, rec = on_task(configs=[ground, aircraft(2)])
    fly(bus, 2, 4000.0, 0)
    fly(bus, 1, 1000.0, 0)
    assert speeds(rec, 1) == []


def test_remaining_distance_follows_the_tagged_waypoints_only():
    bus, svc, rec = on_task()
    fly(bus, 1, 1950.0, 0)
    assert svc.remaining[1] == (pytest.approx(1950.0, abs=0.01), 0)
    bus.publish(air_state(1, -100.0, 100.0, time=10, tasks=[TASK], wp=1))  # before the first
    bus.run_until_idle()
    assert svc.remaining[1] == (pytest.approx(3100.0, abs=0.01), 10)
    bus.publish(air_state(1, 3000.0, 100.0, time=20, wp=3))  # at the untagged terminal copy
    bus.run_until_idle()
    assert svc.remaining[1] == (0.0, 20)


def test_an_empty_time_window_aims_at_its_middle():
    """Two neighbours fixed at 20 m/s, 80 s and 140 s out: no time suits both, so aim at 110 s
    (the original's (tmin − tmax)/2 + tmin aims at 170 s, past both)."""
    bus, svc, rec = on_task(vehicles=(1, 2, 3), configs=[aircraft(1, lo=5.0, hi=50.0)])
    fly(bus, 2, 1600.0, 0)
    fly(bus, 3, 2800.0, 0)
    fly(bus, 1, 2000.0, 0)
    assert speeds(rec, 1) == [pytest.approx(3 * 2000.0 / 110.0 - 2 * SPEED)]
