"""PointSearchTask: options, eligibility, implementation waypoints, Active → Completed."""

import math

import pytest

from services.messages import cmasi, uxtask
from services.service import ConfigError
from services.tasks.point_search import CmasiPointSearchTaskService
from services.tasks.task_service import TaskState
from tests.unit.tasks_support import (
    air_vehicle,
    fly_plan,
    implementation_request,
    loc,
    ne,
    plan_options,
    start_task,
    unique_request,
    vehicle_state,
)

TARGET = (2000.0, 1000.0)


def point_task(standoff=0.0, wedges=(), eligible=()):
    return cmasi.PointSearchTask(
        TaskID=7,
        SearchLocation=loc(*TARGET),
        StandoffDistance=standoff,
        ViewAngleList=list(wedges),
        EligibleEntities=list(eligible),
    )


def setup(task, configs=None):
    configs = configs or (air_vehicle(1), air_vehicle(2))
    return start_task(CmasiPointSearchTaskService, task, configs)


def options_of(bus, rec, entities=(1, 2), rid=1):
    return plan_options(bus, rec, 7, entities, rid=rid)


def test_sixteen_headings_without_standoff():
    bus, svc, _, rec = setup(point_task())
    assert rec.of(uxtask.TaskInitialized) == [uxtask.TaskInitialized(TaskID=7)]
    tpo = options_of(bus, rec)
    assert tpo.CorrespondingAutomationRequestID == 1
    assert [o.OptionID for o in tpo.Options] == list(range(10, 26))
    # the vehicle comes from direction h, so it flies h + 180
    assert [o.StartHeading for o in tpo.Options] == [(k * 22.5 + 180.0) % 360.0 for k in range(16)]
    assert all(o.Cost == 0 and o.EligibleEntities == [1, 2] for o in tpo.Options)
    assert all(ne(o.StartLocation) == pytest.approx(TARGET, abs=1e-3) for o in tpo.Options)
    assert tpo.Composition == "+(" + " ".join(f"p{i}" for i in range(10, 26)) + ")"
    assert svc.state == TaskState.OptionsPublished
    assert bus.faults == []


def test_standoff_options_start_out_at_the_standoff_and_cost_the_leg():
    bus, _, _, rec = setup(point_task(standoff=400.0))
    tpo = options_of(bus, rec)
    assert len(tpo.Options) == 16  # one speed/altitude group
    assert [o.OptionID for o in tpo.Options] == list(range(10, 26))  # consecutive (no [quirk] gaps)
    east = tpo.Options[4]  # h = 90°: starts east of the target, flies west
    n, e = ne(east.StartLocation)
    assert (n - TARGET[0], e - TARGET[1]) == (
        pytest.approx(0.0, abs=0.01),
        pytest.approx(400.0, abs=0.01),
    )
    assert east.StartHeading == 270.0
    assert east.Cost == 20000  # 400 m at 20 m/s


def test_wedge_headings():
    wedge = cmasi.Wedge(AzimuthCenterline=90.0, AzimuthExtent=45.0, VerticalCenterline=-45.0)
    bus, _, _, rec = setup(point_task(wedges=[wedge]))
    tpo = options_of(bus, rec)
    assert [o.StartHeading for o in tpo.Options] == [247.5, 270.0, 292.5]


def test_vehicle_without_camera_or_outside_eligible_is_excluded():
    configs = (air_vehicle(1), air_vehicle(2, payloads=[]), air_vehicle(3))
    bus, _, _, rec = setup(point_task(eligible=[1, 2]), configs)
    tpo = options_of(bus, rec, entities=(1, 2, 3))
    assert all(o.EligibleEntities == [1] for o in tpo.Options)


def test_unknown_vehicle_in_request_is_a_status_error_not_a_fault():
    bus, _, _, rec = setup(point_task())
    tpo = options_of(bus, rec, entities=(1, 99))
    assert all(o.EligibleEntities == [1] for o in tpo.Options)
    errors = [
        s for s in rec.of(cmasi.ServiceStatus) if s.StatusType == cmasi.ServiceStatusType.Error
    ]
    assert "vehicle 99" in errors[0].Info[0].Value
    assert bus.faults == []


def test_no_eligible_vehicle_publishes_empty_options_and_an_error():
    bus, _, _, rec = setup(point_task(), (air_vehicle(1, payloads=[]),))
    tpo = options_of(bus, rec, entities=(1,))
    assert tpo.Options == [] and tpo.Composition == ""
    assert any("no eligible vehicle" in s.Info[0].Value for s in rec.of(cmasi.ServiceStatus))


def test_task_without_location_is_rejected_at_configuration():
    svc = CmasiPointSearchTaskService(task=cmasi.PointSearchTask(TaskID=3, SearchLocation=None))
    with pytest.raises(ConfigError, match="no SearchLocation"):
        svc.configure()


def implement(bus, rec, option_id, first_wp=5, start_time=1000):
    bus.publish(
        implementation_request(7, option_id, 1, (0.0, 1000.0), 0.0, first_wp, start_time=start_time)
    )
    bus.run_until_idle()
    return rec.of(uxtask.TaskImplementationResponse)[-1]


def test_implementation_without_standoff_tags_the_transition_and_adds_terminal_copy():
    bus, svc, planner, rec = setup(point_task())
    options_of(bus, rec)
    resp = implement(bus, rec, 10)
    (req,) = planner.requests
    assert not req.IsCostOnlyRequest and req.AssociatedTaskID == 7
    assert [c.RouteID for c in req.RouteRequests] == [1]
    assert req.RouteRequests[0].EndHeading == 180.0
    wps = resp.TaskWaypoints
    assert [w.Number for w in wps] == [5, 6, 7]
    assert [w.NextWaypoint for w in wps] == [6, 7, 7]
    assert [w.AssociatedTasks for w in wps] == [[7], [7], []]
    assert ne(wps[1]) == pytest.approx(TARGET, abs=0.01)
    assert ne(wps[2]) == pytest.approx(TARGET, abs=0.01)
    assert all(w.Altitude == 500.0 and w.Speed == 20.0 for w in wps)
    assert resp.ResponseID == 1 and resp.OptionID == 10 and resp.VehicleID == 1
    assert resp.FinalTime == 1000 + int(2000.0 / 20.0 * 1000)  # 2000 m north at 20 m/s
    assert resp.FinalHeading == 180.0
    assert svc.state == TaskState.OptionSelected


def test_implementation_with_standoff_routes_the_in_leg_and_merges_the_join():
    bus, _, planner, rec = setup(point_task(standoff=400.0))
    options_of(bus, rec)
    resp = implement(bus, rec, 10)  # h = 0: start 400 m north of the target
    req = planner.requests[-1]
    assert [c.RouteID for c in req.RouteRequests] == [2, 1]
    wps = resp.TaskWaypoints
    # transition start, standoff point (merged join), target, terminal copy
    assert [w.Number for w in wps] == [5, 6, 7, 8]
    assert ne(wps[1]) == pytest.approx((TARGET[0] + 400.0, TARGET[1]), abs=0.01)
    assert wps[-1].AssociatedTasks == [] and wps[-1].NextWaypoint == 8
    transition = math.dist((0.0, 1000.0), (TARGET[0] + 400.0, TARGET[1]))
    assert resp.FinalTime == pytest.approx(1000 + transition / 20.0 * 1000 + 20000, abs=2)


def test_unknown_option_answers_with_no_waypoints_and_an_error():
    bus, _, _, rec = setup(point_task())
    options_of(bus, rec)
    resp = implement(bus, rec, 99)
    assert resp.TaskWaypoints == []
    assert any("unknown option 99" in s.Info[0].Value for s in rec.of(cmasi.ServiceStatus))


def test_failed_transition_route_answers_with_no_waypoints():
    bus, _, planner, rec = setup(point_task())
    planner.fail_routes = {1}
    options_of(bus, rec)
    assert implement(bus, rec, 10).TaskWaypoints == []
    assert bus.faults == []


def test_active_then_completed_from_entity_states_and_gimbal_stare():
    bus, svc, _, rec = setup(point_task())
    options_of(bus, rec)
    resp = implement(bus, rec, 10)
    # not yet planned for this vehicle: tagged states are ignored
    bus.publish(vehicle_state(1, tasks=[7]))
    bus.run_until_idle()
    assert rec.of(uxtask.TaskActive) == []
    fly_plan(bus, resp)
    bus.clock.set_now(5000)
    bus.publish(vehicle_state(1, tasks=[], wp=5))
    bus.publish(vehicle_state(1, tasks=[7], wp=6))
    bus.publish(vehicle_state(1, tasks=[7], wp=6))
    bus.run_until_idle()
    assert rec.of(uxtask.TaskActive) == [
        uxtask.TaskActive(TaskID=7, EntityID=1, TimeTaskActivated=5000)
    ]
    assert svc.state == TaskState.Active
    (cmd,) = rec.of(cmasi.VehicleActionCommand)
    assert cmd.VehicleID == 1 and cmd.VehicleActionList[0].PayloadID == 101
    assert ne(cmd.VehicleActionList[0].Starepoint) == pytest.approx(TARGET, abs=0.01)
    bus.clock.set_now(9000)
    bus.publish(vehicle_state(1, tasks=[], wp=7))
    bus.run_until_idle()
    assert rec.of(uxtask.TaskComplete) == [
        uxtask.TaskComplete(TaskID=7, EntitiesInvolved=[1], TimeTaskCompleted=9000)
    ]
    assert TaskState.Completed in [s for _, s in svc.transitions]
    assert svc.state == TaskState.Idle
    assert bus.faults == []


def test_new_foreign_mission_unassigns_but_plan_segments_do_not():
    bus, svc, _, rec = setup(point_task())
    options_of(bus, rec)
    resp = implement(bus, rec, 10)
    fly_plan(bus, resp)
    segment = cmasi.MissionCommand(VehicleID=1, WaypointList=resp.TaskWaypoints[1:])
    bus.publish(segment)
    bus.run_until_idle()
    assert svc.assigned == {1}
    other = cmasi.MissionCommand(VehicleID=1, WaypointList=[cmasi.Waypoint(Number=1)])
    bus.publish(other)
    bus.publish(vehicle_state(1, tasks=[7]))
    bus.run_until_idle()
    assert svc.assigned == set()
    assert rec.of(uxtask.TaskActive) == []


def test_sandbox_response_does_not_assign():
    bus, svc, _, rec = setup(point_task())
    req = unique_request(1, [7], [1])
    req.SandBoxRequest = True
    bus.publish(req)
    bus.run_until_idle()
    resp = implement(bus, rec, 10)
    fly_plan(bus, resp)
    assert svc.assigned == set()
