"""DynamicTaskServiceBase (§1.3): options at the target, MoveOut in the request's region, the first
plan holding at the target, throttled re-plans and their MissionCommands, staying on task."""

import pytest
from shapely.geometry import Point, Polygon

from services.geometry.move_out import r25
from services.messages import cmasi, impact, route, uxtask
from services.tasks.dynamic_task import DynamicTaskService
from tests.unit.dynamic_support import (
    air_state,
    errors,
    ground_state,
    ground_vehicle,
    implement,
    put_on_task,
    request_options,
    start_dynamic,
    warnings,
)
from tests.unit.tasks_support import Recorder, air_vehicle, loc, ne

TASK = 7
TARGET = (3000.0, 0.0)
RING = 1.5 * r25(20.0)  # 150 m for the 20 m/s test aircraft


class FixedTarget(DynamicTaskService):
    """A dynamic task whose target the test moves by hand."""

    TYPE_NAME = "FixedTargetTest"
    TASK_TYPE = impact.WatchTask

    def __init__(self, context=None, name=None, task=None):
        super().__init__(context, name, task)
        self.where: tuple[float, float] | None = TARGET

    def target(self, state):
        return None if self.where is None else loc(*self.where, 0.0)


def square(zid, centre, half, keep_in=False):
    n, e = centre
    corners = [
        (n - half, e - half),
        (n - half, e + half),
        (n + half, e + half),
        (n + half, e - half),
    ]
    boundary = cmasi.Polygon(BoundaryPoints=[loc(*c) for c in corners])
    cls = cmasi.KeepInZone if keep_in else cmasi.KeepOutZone
    return cls(ZoneID=zid, Boundary=boundary)


def setup(configs=None, states=None, extra=(), options=None, ground=False):
    configs = configs or [air_vehicle(1), air_vehicle(2)]
    states = states if states is not None else [air_state(1), air_state(2, 0.0, 500.0)]
    task = impact.WatchTask(TaskID=TASK, WatchedEntityID=99)
    return start_dynamic(FixedTarget, task, configs, [*states, *extra], options, ground)


def test_one_option_per_vehicle_with_a_state_ids_from_one():
    configs = [air_vehicle(1), air_vehicle(2, speed=30.0), air_vehicle(3)]
    bus, svc, _, rec, _ = setup(configs)
    tpo = request_options(bus, rec, TASK, (1, 2, 3))
    assert [o.OptionID for o in tpo.Options] == [1, 2]
    assert [o.EligibleEntities for o in tpo.Options] == [[1], [2]]
    assert tpo.Composition == "+(p1 p2)"
    for o in tpo.Options:
        assert ne(o.StartLocation) == pytest.approx(TARGET, abs=0.01)
        assert ne(o.EndLocation) == pytest.approx(TARGET, abs=0.01)
        assert (o.StartHeading, o.EndHeading, o.Cost) == (0.0, 0.0, 0)
    assert any("vehicle 3 has no EntityState" in w for w in warnings(rec))
    assert errors(rec) == [] and bus.faults == []


def test_no_target_skips_the_vehicle_with_a_warning_not_a_crash():
    bus, svc, _, rec, _ = setup()
    svc.where = None
    tpo = request_options(bus, rec, TASK, (1, 2))
    assert tpo.Options == [] and tpo.Composition == ""
    assert any("no target known for vehicle 1" in w for w in warnings(rec))
    assert bus.faults == [] and errors(rec) == []


def test_move_out_uses_the_request_region_keep_out_zones():
    zone = square(50, TARGET, 100.0)
    regions = [cmasi.OperatingRegion(ID=5, KeepOutAreas=[50])]
    bus, _, _, rec, _ = setup(extra=[zone, *regions])
    tpo = request_options(bus, rec, TASK, (1, 2), region=5)
    poly = Polygon([(e, n) for n, e in [(2900, -100), (2900, 100), (3100, 100), (3100, -100)]])
    for o in tpo.Options:
        n, e = ne(o.StartLocation)
        assert not poly.contains(Point(e, n))
        assert poly.exterior.distance(Point(e, n)) == pytest.approx(RING, abs=0.5)
        assert ne(o.EndLocation) == pytest.approx((n, e), abs=1e-6)


def test_region_zero_means_no_zones_even_if_a_region_zero_exists():
    # quirk fix: the original always used OperatingRegion 0's zones, whatever the request said
    zone = square(50, TARGET, 100.0)
    bus, _, _, rec, _ = setup(extra=[zone, cmasi.OperatingRegion(ID=0, KeepOutAreas=[50])])
    tpo = request_options(bus, rec, TASK, (1, 2), region=0)
    assert all(ne(o.StartLocation) == pytest.approx(TARGET, abs=0.01) for o in tpo.Options)


def test_target_outside_the_keep_in_zones_is_pulled_inside_by_the_ring():
    keep_in = cmasi.KeepInZone(
        ZoneID=60,
        Boundary=cmasi.Rectangle(CenterPoint=loc(500.0, 0.0), Width=2000.0, Height=3000.0),
    )
    region = cmasi.OperatingRegion(ID=6, KeepInAreas=[60])  # north edge at 2000 m
    bus, _, _, rec, _ = setup(extra=[keep_in, region])
    tpo = request_options(bus, rec, TASK, (1, 2), region=6)
    for o in tpo.Options:
        assert ne(o.StartLocation) == pytest.approx((2000.0 - RING, 0.0), abs=0.5)


def test_ground_vehicles_are_not_moved_out():
    zone = square(50, TARGET, 100.0)
    region = cmasi.OperatingRegion(ID=5, KeepOutAreas=[50])
    bus, _, _, rec, _ = setup(
        [ground_vehicle(1)], [ground_state(1)], extra=[zone, region], ground=True
    )
    tpo = request_options(bus, rec, TASK, (1,), region=5)
    assert ne(tpo.Options[0].StartLocation) == pytest.approx(TARGET, abs=0.01)


def test_first_plan_is_tagged_and_holds_at_the_target():
    bus, svc, planner, rec, _ = setup()
    request_options(bus, rec, TASK, (1, 2))
    resp = implement(bus, rec, TASK, 1, 1)
    (req,) = planner.requests
    assert [c.RouteID for c in req.RouteRequests] == [1]  # the transition leg only
    wps = resp.TaskWaypoints
    assert [w.Number for w in wps] == [1, 2, 3]
    assert [w.AssociatedTasks for w in wps] == [[TASK], [TASK], []]
    hold = wps[1]
    assert ne(hold) == pytest.approx(TARGET, abs=0.01)
    (loiter,) = [a for a in hold.VehicleActionList if isinstance(a, cmasi.LoiterAction)]
    assert loiter.LoiterType == cmasi.LoiterType.Circular
    assert loiter.Radius == r25(20.0) == 100.0
    assert loiter.Direction == cmasi.LoiterDirection.CounterClockwise
    assert loiter.Duration == -1 and loiter.Airspeed == 20.0
    assert loiter.AssociatedTaskList == [TASK]
    assert ne(loiter.Location) == pytest.approx(TARGET, abs=0.01)
    assert loiter.Location.Altitude == 500.0
    assert not any(isinstance(a, cmasi.LoiterAction) for a in wps[2].VehicleActionList)


def test_ground_vehicle_first_plan_hovers():
    bus, _, _, rec, _ = setup([ground_vehicle(1)], [ground_state(1)], ground=True)
    request_options(bus, rec, TASK, (1,))
    resp = implement(bus, rec, TASK, 1, 1)
    (loiter,) = resp.TaskWaypoints[-2].VehicleActionList
    assert loiter.LoiterType == cmasi.LoiterType.Hover and loiter.Radius == 0.0
    assert loiter.Airspeed == 10.0


def on_task(bus, rec, svc, region=0, speed=None, alt=None, extra_entities=(2,)):
    # numbered from 10, as after earlier tasks: the re-plans' 1..n are then a different plan
    put_on_task(bus, rec, TASK, 1, 1, (1, *extra_entities), region, speed, alt, first_wp=10)
    assert svc.assigned == {1}
    bus.clock.set_now(0)
    bus.publish(air_state(1, tasks=[TASK], wp=10))
    bus.run_until_idle()


def state_at(bus, t_ms, north=0.0, east=0.0, wp=1):
    bus.clock.set_now(t_ms)
    bus.publish(air_state(1, north, east, tasks=[TASK], wp=wp, time=t_ms))
    bus.run_until_idle()


def replan_requests(planner):
    return [r for r in planner.requests if r.VehicleID == 1][1:]  # after the implementation


def test_replan_waits_for_the_throttle_on_the_scenario_clock():
    bus, svc, planner, rec, missions = setup()
    on_task(bus, rec, svc)
    svc.where = (4000.0, 0.0)
    state_at(bus, 2999)
    assert replan_requests(planner) == [] and svc.replans == 0
    state_at(bus, 3000)
    (req,) = replan_requests(planner)
    assert not req.IsCostOnlyRequest and req.AssociatedTaskID == TASK
    (leg,) = req.RouteRequests
    assert leg.RouteID == 1 and not leg.UseStartHeading and not leg.UseEndHeading
    assert ne(leg.StartLocation) == pytest.approx((50.0, 0.0), abs=0.01)  # LeadDistance_m
    assert ne(leg.EndLocation) == pytest.approx((4000.0, 0.0), abs=0.01)
    assert svc.replans == 1 and len(missions.of(cmasi.MissionCommand)) == 1
    state_at(bus, 4000)  # throttled again from the re-plan
    svc.where = (5000.0, 0.0)
    state_at(bus, 5999)
    assert svc.replans == 1
    state_at(bus, 6000)
    assert svc.replans == 2


def test_no_replan_while_the_target_moved_less_than_the_threshold():
    bus, svc, planner, rec, _ = setup()
    on_task(bus, rec, svc)
    svc.where = (3399.0, 0.0)  # 399 m from the planned target
    state_at(bus, 3000)
    assert replan_requests(planner) == [] and svc.replans == 0
    assert rec.of(uxtask.TaskComplete) == []


def test_no_replan_when_the_vehicle_is_already_near_the_moved_target():
    bus, svc, planner, rec, _ = setup()
    on_task(bus, rec, svc)
    svc.where = (4000.0, 0.0)
    state_at(bus, 3000, north=3700.0)  # 300 m from it
    assert replan_requests(planner) == []
    # the new target is remembered: far from the vehicle again, it does not move → no re-plan
    state_at(bus, 6000, north=0.0)
    assert replan_requests(planner) == [] and svc.replans == 0
    svc.where = (4400.0, 0.0)
    state_at(bus, 9000)
    assert len(replan_requests(planner)) == 1


def test_replan_mission_numbering_tags_speed_altitude_gimbal_and_loiter():
    bus, svc, _, rec, missions = setup()
    on_task(bus, rec, svc, speed=25.0, alt=700.0)
    svc.where = (4000.0, 1000.0)
    state_at(bus, 3000)
    (mission,) = missions.of(cmasi.MissionCommand)
    wps = mission.WaypointList
    assert mission.VehicleID == 1 and mission.CommandID == 1 and mission.FirstWaypoint == 1
    assert [w.Number for w in wps] == [1, 2]  # the planner leaves 0s: renumbered
    assert [w.NextWaypoint for w in wps] == [2, 2]
    assert all(TASK in w.AssociatedTasks for w in wps)
    assert all(w.Speed == 25.0 and w.Altitude == 700.0 for w in wps)
    (stare,) = wps[0].VehicleActionList
    assert isinstance(stare, cmasi.GimbalStareAction) and stare.PayloadID == 101
    assert stare.Duration == -1 and stare.AssociatedTaskList == [TASK]
    assert ne(stare.Starepoint) == pytest.approx((4000.0, 1000.0), abs=0.01)
    (loiter,) = wps[-1].VehicleActionList
    assert isinstance(loiter, cmasi.LoiterAction)
    assert ne(loiter.Location) == pytest.approx((4000.0, 1000.0), abs=0.01)
    assert loiter.Location.Altitude == 700.0 and loiter.Radius == 100.0
    assert loiter.Duration == -1 and loiter.Airspeed == 20.0
    assert ne(wps[-1]) == pytest.approx((4000.0, 1000.0), abs=0.01)
    svc.where = (5000.0, 1000.0)
    state_at(bus, 6000)
    assert [m.CommandID for m in missions.of(cmasi.MissionCommand)] == [1, 2]
    assert svc.replans == 2


def test_replan_flies_the_nominal_pair_when_the_plan_says_speed_zero():
    bus, svc, _, rec, missions = setup()
    on_task(bus, rec, svc, speed=0.0, alt=0.0)
    svc.where = (4000.0, 0.0)
    state_at(bus, 3000)
    (mission,) = missions.of(cmasi.MissionCommand)
    assert all(w.Speed == 20.0 and w.Altitude == 500.0 for w in mission.WaypointList)


def test_replans_keep_one_task_active_and_never_complete():
    bus, svc, _, rec, missions = setup()
    on_task(bus, rec, svc)
    for k in range(1, 4):
        svc.where = (3000.0 + 1000.0 * k, 0.0)
        state_at(bus, 3000 * k)
        # the mission comes back as others re-serve it (WaypointPlanManager, gcs): same plan
        bus.publish(missions.of(cmasi.MissionCommand)[-1])
        bus.run_until_idle()
        state_at(bus, 3000 * k + 500, wp=1)
        state_at(bus, 3000 * k + 1000, wp=2)
    assert svc.replans == 3
    assert svc.assigned == {1} and svc.active == {1}
    assert len(rec.of(uxtask.TaskActive)) == 1
    assert rec.of(uxtask.TaskComplete) == []
    assert errors(rec) == [] and bus.faults == []


def test_replan_routes_in_the_region_of_the_assigning_request():
    bus, svc, planner, rec, _ = setup(extra=[cmasi.OperatingRegion(ID=5)])
    on_task(bus, rec, svc, region=5)
    svc.where = (4000.0, 0.0)
    state_at(bus, 3000)
    (req,) = replan_requests(planner)
    assert req.OperatingRegion == 5
    assert svc.vehicle_regions == {1: 5}


def test_no_route_keeps_the_mission_with_a_warning():
    bus, svc, planner, rec, missions = setup()
    on_task(bus, rec, svc)
    planner.fail_routes = {1}
    svc.where = (4000.0, 0.0)
    state_at(bus, 3000)
    assert missions.of(cmasi.MissionCommand) == [] and svc.replans == 0
    assert any("no route to the moved target" in w for w in warnings(rec))
    assert bus.faults == []


def test_task_options_are_read_and_bad_values_warned():
    options = {
        "Throttle_ms": "1000",
        "TargetMovementRecalculateThreshold_m": "100",
        "LeadDistance_m": "far",
    }
    bus, svc, planner, rec, _ = setup(options=options)
    assert (svc.throttle_ms, svc.threshold_m, svc.lead_m) == (1000.0, 100.0, 50.0)
    assert any("LeadDistance_m='far'" in w for w in warnings(rec))
    on_task(bus, rec, svc)
    svc.where = (3150.0, 0.0)  # 150 m: above the 100 m threshold
    state_at(bus, 1000)
    assert len(replan_requests(planner)) == 1


def test_ground_vehicle_replans_only_at_the_end_of_its_dynamic_leg():
    bus, svc, planner, rec, missions = setup([ground_vehicle(1)], [ground_state(1)], ground=True)
    put_on_task(bus, rec, TASK, 1, 1, (1,))

    def state(t, wp):
        bus.clock.set_now(t)
        bus.publish(ground_state(1, tasks=[TASK], wp=wp, time=t))
        bus.run_until_idle()

    state(0, 1)
    svc.where = (4000.0, 0.0)
    state(3000, 1)
    assert svc.replans == 1
    (mission,) = missions.of(cmasi.MissionCommand)
    (loiter,) = mission.WaypointList[-1].VehicleActionList
    assert loiter.LoiterType == cmasi.LoiterType.Hover and loiter.Radius == 0.0
    svc.where = (5000.0, 0.0)
    state(6000, 1)  # still on the way: ground vehicles finish their leg first
    assert svc.replans == 1
    state(9000, mission.WaypointList[-1].Number)
    assert svc.replans == 2
    assert isinstance(planner.requests[-1], route.RoutePlanRequest)


def test_a_new_plan_restarts_the_throttle_and_takes_its_target():
    bus, svc, planner, rec, _ = setup()
    on_task(bus, rec, svc)
    svc.where = (4000.0, 0.0)
    state_at(bus, 3000)
    assert svc.replans == 1
    # a second plan for the same vehicle: the target it flies to now is the new option's
    bus.clock.set_now(4000)
    put_on_task(bus, rec, TASK, 1, 1, (1, 2))
    assert ne(svc.targets[1]) == pytest.approx((4000.0, 0.0), abs=0.01)
    state_at(bus, 4500)  # first state of the new plan: only starts the throttle
    state_at(bus, 7400)
    assert svc.replans == 1
    assert len(rec.of(uxtask.TaskActive)) == 2  # a new plan is a new activation
    assert len(planner.requests) == 3  # two implementations and the one re-plan


def test_replan_target_is_moved_out_of_the_region_keep_out_zones():
    zone = square(50, (4000.0, 0.0), 100.0)
    bus, svc, planner, rec, missions = setup(
        extra=[zone, cmasi.OperatingRegion(ID=5, KeepOutAreas=[50])]
    )
    on_task(bus, rec, svc, region=5)
    svc.where = (4000.0, 0.0)  # into the zone's middle
    state_at(bus, 3000)
    (req,) = replan_requests(planner)
    n, e = ne(req.RouteRequests[0].EndLocation)
    poly = Polygon([(e_, n_) for n_, e_ in [(3900, -100), (3900, 100), (4100, 100), (4100, -100)]])
    assert poly.exterior.distance(Point(e, n)) == pytest.approx(RING, abs=0.5)
    assert not poly.contains(Point(e, n))
    (loiter,) = missions.of(cmasi.MissionCommand)[0].WaypointList[-1].VehicleActionList
    assert ne(loiter.Location) == pytest.approx((n, e), abs=0.01)


def test_an_answer_to_a_superseded_replan_is_dropped():
    bus, svc, planner, rec, missions = setup()
    on_task(bus, rec, svc)
    bus.remove(planner)  # the planner goes quiet: the answer comes later, by hand
    held = Recorder(svc.context, route.RoutePlanRequest)
    bus.add(held)
    held.join("AircraftPathPlanner")
    svc.where = (4000.0, 0.0)
    state_at(bus, 3000)
    (req,) = held.got
    bus.remove(held)
    bus.add(planner)
    bus.clock.set_now(3500)
    put_on_task(bus, rec, TASK, 1, 1, (1, 2))  # a new plan arrives before the answer
    state_at(bus, 3600, wp=1)  # and the vehicle is on task in it
    assert svc.active == {1}
    late = route.RoutePlanResponse(
        ResponseID=req.RequestID,
        AssociatedTaskID=TASK,
        VehicleID=1,
        RouteResponses=[
            route.RoutePlan(
                RouteID=1,
                RouteCost=1000,
                Waypoints=[cmasi.Waypoint(**_latlon(req.RouteRequests[0].EndLocation))],
            )
        ],
    )
    bus.send(late, to=svc.name)
    bus.run_until_idle()
    assert missions.of(cmasi.MissionCommand) == [] and svc.replans == 0
    assert bus.faults == []


def _latlon(where):
    return {"Latitude": where.Latitude, "Longitude": where.Longitude}
