"""WatchTask (OverwatchTaskService, §6): the watched entity's predicted position, options and
re-plans there, staleness, and start-up without a watched state."""

import math

import pytest

from services.bus import Bus
from services.clock import Clock
from services.context import ScenarioContext
from services.messages import cmasi, impact, uxtask
from services.service import SERVICE_TYPES
from services.tasks.task_manager import TaskManagerService
from services.tasks.watch import OverwatchTaskService, predicted_location, velocity
from tests.unit.dynamic_support import (
    air_state,
    errors,
    put_on_task,
    request_options,
    start_dynamic,
    warnings,
)
from tests.unit.tasks_support import FRAME, Recorder, air_vehicle, ne

TASK = 40
WATCHED = 9


def moving(n0, e0, speed, course_deg, times, vid=WATCHED):
    """States of an entity moving straight at ``speed`` along ``course_deg``."""
    c = math.radians(course_deg)
    out = []
    for t in times:
        run = speed * (t - times[0]) / 1000.0
        out.append(air_state(vid, n0 + run * math.cos(c), e0 + run * math.sin(c), time=t))
    return out


def test_velocity_of_a_straight_mover():
    speed, course = velocity(moving(1000.0, 1000.0, 12.0, 60.0, [0, 1000, 2000, 3000]))
    assert speed == pytest.approx(12.0, abs=0.05)
    assert course == pytest.approx(60.0, abs=0.1)


@pytest.mark.parametrize("course", [0.0, 90.0, 180.0, 270.0])
def test_course_uses_the_east_component_quirk_fixed(course):
    # the original's dE = east − north would report 315° for a target going due north
    _, got = velocity(moving(0.0, 0.0, 10.0, course, [0, 1000, 2000]))
    assert min(abs(got - course), 360.0 - abs(got - course)) < 0.1


def test_prediction_dead_reckons_within_a_few_metres():
    window = moving(2000.0, 0.0, 15.0, 45.0, [10000, 11000, 12000, 13000])
    got = predicted_location(window, 17000)  # 4 s after the last state: 60 m further on
    run = 15.0 * 7.0
    expected = (2000.0 + run * math.cos(math.radians(45)), run * math.sin(math.radians(45)))
    assert ne(got) == pytest.approx(expected, abs=2.0)
    assert got.Altitude == window[-1].Location.Altitude


def test_prediction_ignores_gaps_and_repeats_and_goes_stale():
    a, b, c = moving(0.0, 0.0, 10.0, 90.0, [0, 1000, 2000])
    repeat = air_state(WATCHED, *ne(c.Location), time=2005)  # 5 ms later: the same sample
    late = air_state(WATCHED, 0.0, 5000.0, time=9000)  # 7 s gap: not one straight leg
    assert velocity([a, b, c, repeat]) == pytest.approx((10.0, 90.0), abs=0.1)
    assert velocity([c, late]) == (0.0, 0.0)
    assert ne(predicted_location([c, late], 9050)) == pytest.approx((0.0, 5000.0), abs=0.01)
    assert predicted_location([a, b, c], 2000 + 15000) is not None
    assert predicted_location([a, b, c], 2000 + 15001) is None
    assert predicted_location([], 0) is None


def setup(watched_states, configs=None, options=None, extra=()):
    configs = configs or [air_vehicle(1), air_vehicle(2), air_vehicle(WATCHED)]
    task = impact.WatchTask(TaskID=TASK, WatchedEntityID=WATCHED)
    states = [air_state(1, time=3000), air_state(2, 0.0, 800.0, time=3000)]
    return start_dynamic(
        OverwatchTaskService, task, configs, [*states, *watched_states, *extra], options
    )


def test_options_sit_at_the_predicted_position_and_the_watched_entity_is_not_eligible():
    track = moving(2000.0, 0.0, 10.0, 0.0, [0, 1000, 2000, 3000])
    bus, svc, _, rec, _ = setup(track)
    assert rec.of(uxtask.TaskInitialized) == [uxtask.TaskInitialized(TaskID=TASK)]
    tpo = request_options(bus, rec, TASK, (1, 2, WATCHED))
    assert [o.EligibleEntities for o in tpo.Options] == [[1], [2]]
    assert [o.OptionID for o in tpo.Options] == [1, 2]
    # the watchers' states are at t = 3000, the watched entity's last one too: no extrapolation
    assert ne(tpo.Options[0].StartLocation) == pytest.approx((2030.0, 0.0), abs=0.5)
    assert errors(rec) == [] and bus.faults == []


def test_options_extrapolate_to_the_watcher_state_time():
    track = moving(2000.0, 0.0, 10.0, 0.0, [0, 1000, 2000, 3000])
    bus, svc, _, rec, _ = setup(track)
    bus.publish(air_state(1, time=8000))
    bus.run_until_idle()
    tpo = request_options(bus, rec, TASK, (1,))
    assert ne(tpo.Options[0].StartLocation) == pytest.approx((2080.0, 0.0), abs=1.0)


def test_no_watched_state_warns_then_options_follow_the_first_state():
    bus, svc, _, rec, _ = setup([])
    assert any(f"watched entity {WATCHED}" in w for w in warnings(rec))
    tpo = request_options(bus, rec, TASK, (1, 2))
    assert tpo.Options == []
    assert bus.faults == [] and errors(rec) == []
    bus.publish(air_state(WATCHED, 1500.0, 300.0, time=3000))
    bus.run_until_idle()
    tpo = request_options(bus, rec, TASK, (1, 2), rid=2)
    assert [o.OptionID for o in tpo.Options] == [1, 2]
    assert ne(tpo.Options[1].StartLocation) == pytest.approx((1500.0, 300.0), abs=0.01)


def test_states_without_a_position_fix_are_ignored():
    bus, svc, _, rec, _ = setup([air_state(WATCHED, 1500.0, 300.0, time=3000)])
    no_fix = cmasi.AirVehicleState(ID=WATCHED, Location=cmasi.Location3D(), Time=3000)
    bus.publish(no_fix)
    bus.run_until_idle()
    tpo = request_options(bus, rec, TASK, (1,))
    assert ne(tpo.Options[0].StartLocation) == pytest.approx((1500.0, 300.0), abs=0.01)


def test_stale_watched_state_gives_no_option():
    bus, svc, _, rec, _ = setup([air_state(WATCHED, 1500.0, 300.0, time=0)])
    bus.publish(air_state(1, time=15001))
    bus.run_until_idle()
    tpo = request_options(bus, rec, TASK, (1, 2))
    assert [o.EligibleEntities for o in tpo.Options] == [[2]]  # vehicle 2's state is at 3 s
    assert any("no target known for vehicle 1" in w for w in warnings(rec))


def test_watcher_replans_towards_the_moving_target_and_stays_on_task():
    track = moving(3000.0, 0.0, 200.0, 90.0, [0, 1000, 2000, 3000])  # fast: 400 m in 2 s
    bus, svc, planner, rec, missions = setup(track)
    put_on_task(bus, rec, TASK, 1, 1, (1,))
    bus.clock.set_now(3000)
    bus.publish(air_state(1, tasks=[TASK], wp=2, time=3000))
    bus.run_until_idle()
    assert len(rec.of(uxtask.TaskActive)) == 1
    for t in (4000, 5000, 6000):
        bus.clock.set_now(t)
        bus.publish(moving(3000.0, 0.0, 200.0, 90.0, [0, t])[-1])
        bus.publish(air_state(1, tasks=[TASK], wp=2, time=t))
        bus.run_until_idle()
    assert svc.replans == 1
    (mission,) = missions.of(cmasi.MissionCommand)
    # planned for where it was at 3 s (600 m east); at 6 s it is 1200 m east
    assert ne(svc.targets[1]) == pytest.approx((3000.0, 1200.0), abs=2.0)
    assert ne(mission.WaypointList[-1]) == pytest.approx((3000.0, 1200.0), abs=2.0)
    assert rec.of(uxtask.TaskComplete) == [] and len(rec.of(uxtask.TaskActive)) == 1
    assert errors(rec) == [] and bus.faults == []


def test_registered_under_both_names_and_built_by_the_task_manager():
    assert SERVICE_TYPES["OverwatchTaskService"] is OverwatchTaskService
    assert SERVICE_TYPES["afrl.impact.WatchTask"] is OverwatchTaskService
    ctx = ScenarioContext(frame=FRAME)
    bus = Bus(Clock())
    rec = Recorder(ctx, uxtask.TaskInitialized, cmasi.ServiceStatus)
    bus.add(rec)
    bus.add(TaskManagerService(ctx))
    for msg in (air_vehicle(1), air_state(1), air_state(WATCHED, 1000.0, 0.0)):
        bus.publish(msg)
    bus.publish(impact.WatchTask(TaskID=TASK, WatchedEntityID=WATCHED))
    bus.run_until_idle()
    (svc,) = [s for s in bus.services.values() if isinstance(s, OverwatchTaskService)]
    assert rec.of(uxtask.TaskInitialized) == [uxtask.TaskInitialized(TaskID=TASK)]
    assert list(svc.watched)[-1].ID == WATCHED
    assert errors(rec) == [] and bus.faults == []
