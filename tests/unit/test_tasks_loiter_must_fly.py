"""LoiterTask and MustFlyTask: options, implementation waypoints, Active → Completed."""

import pytest

from services.messages import cmasi, uxtask
from services.service import ConfigError
from services.tasks.loiter import LoiterTaskService
from services.tasks.must_fly import MustFlyTaskService
from tests.unit.tasks_support import (
    air_vehicle,
    fly_plan,
    implementation_request,
    loc,
    ne,
    plan_options,
    start_task,
    vehicle_state,
)


def setup(cls, task, configs=None):
    configs = configs or (air_vehicle(1), air_vehicle(2, payloads=[]))
    bus, svc, planner, rec = start_task(cls, task, configs)
    return bus, svc, planner, rec, plan_options(bus, rec, task.TaskID)


def loiter_task(duration=60000):
    action = cmasi.LoiterAction(
        LoiterType=cmasi.LoiterType.Circular,
        Radius=300.0,
        Duration=duration,
        Location=loc(1500.0, 500.0, 0.0),
    )
    return cmasi.LoiterTask(TaskID=11, DesiredAction=action)


def test_loiter_single_option_any_vehicle_costed_by_duration():
    bus, _, _, rec, tpo = setup(LoiterTaskService, loiter_task())
    (opt,) = tpo.Options
    assert opt.OptionID == 10 and opt.EligibleEntities == [1, 2]  # no sensor needed
    assert opt.Cost == 60000 and (opt.StartHeading, opt.EndHeading) == (0.0, 0.0)
    assert ne(opt.StartLocation) == pytest.approx((1500.0, 500.0), abs=0.01)
    assert tpo.Composition == "+(p10)"
    _, _, _, _, forever = setup(LoiterTaskService, loiter_task(duration=-1))
    assert forever.Options[0].Cost == 0
    assert bus.faults == []


def test_loiter_implementation_puts_the_action_on_the_arrival_waypoint():
    bus, _, _, rec, _ = setup(LoiterTaskService, loiter_task())
    bus.publish(implementation_request(11, 10, 1, (0.0, 500.0), 0.0, first_wp=4, start_time=10))
    bus.run_until_idle()
    (resp,) = rec.of(uxtask.TaskImplementationResponse)
    wps = resp.TaskWaypoints
    assert [w.Number for w in wps] == [4, 5, 6]
    assert [w.AssociatedTasks for w in wps] == [[], [11], []]
    (action,) = wps[1].VehicleActionList
    assert isinstance(action, cmasi.LoiterAction) and action.Radius == 300.0
    assert action.Location.Altitude == 500.0 and action.AssociatedTaskList == [11]
    assert wps[2].VehicleActionList == []  # the terminal copy does not loiter again
    assert resp.FinalTime == pytest.approx(10 + 1500.0 / 20.0 * 1000 + 60000, abs=2)
    fly_plan(bus, resp)
    bus.publish(vehicle_state(1, tasks=[11], wp=5))
    bus.publish(vehicle_state(1, tasks=[], wp=6))
    bus.run_until_idle()
    assert [m.TaskID for m in rec.of(uxtask.TaskActive)] == [11]
    assert [m.TaskID for m in rec.of(uxtask.TaskComplete)] == [11]


def test_loiter_without_action_is_rejected():
    with pytest.raises(ConfigError, match="no DesiredAction"):
        LoiterTaskService(task=cmasi.LoiterTask(TaskID=1, DesiredAction=None)).configure()


def must_fly_task(use_altitude=True):
    return cmasi.MustFlyTask(TaskID=12, Position=loc(0.0, 1000.0, 250.0), UseAltitude=use_altitude)


def test_must_fly_sixteen_headings_one_ms_each():
    bus, _, _, _, tpo = setup(MustFlyTaskService, must_fly_task())
    assert [o.OptionID for o in tpo.Options] == list(range(10, 26))
    assert [o.StartHeading for o in tpo.Options] == [k * 22.5 for k in range(16)]
    assert all(o.Cost == 1 and o.EligibleEntities == [1, 2] for o in tpo.Options)
    assert bus.faults == []


def test_must_fly_flies_straight_in_at_the_point_altitude():
    bus, _, planner, rec, _ = setup(MustFlyTaskService, must_fly_task())
    bus.publish(implementation_request(12, 13, 1, (0.0, 0.0), 0.0, first_wp=1))
    bus.run_until_idle()
    (leg,) = planner.requests[-1].RouteRequests
    assert leg.RouteID == 1 and not leg.UseEndHeading and leg.EndHeading == pytest.approx(90.0)
    (resp,) = rec.of(uxtask.TaskImplementationResponse)
    wps = resp.TaskWaypoints
    assert [w.AssociatedTasks for w in wps] == [[], [12], []]
    assert all(w.Altitude == 250.0 for w in wps)
    assert resp.FinalTime == pytest.approx(1000.0 / 20.0 * 1000 + 1, abs=2)
    bus2, _, _, rec2, _ = setup(MustFlyTaskService, must_fly_task(use_altitude=False))
    bus2.publish(implementation_request(12, 13, 1, (0.0, 0.0), 0.0))
    bus2.run_until_idle()
    assert all(
        w.Altitude == 500.0 for w in rec2.of(uxtask.TaskImplementationResponse)[0].TaskWaypoints
    )


def test_must_fly_without_position_is_rejected():
    with pytest.raises(ConfigError, match="no Position"):
        MustFlyTaskService(task=cmasi.MustFlyTask(TaskID=1)).configure()
