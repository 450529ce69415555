"""ImpactPointSearchTask: POI resolution, loiter point moved out of keep-outs, heading options,
standoff costs in ms, DesiredAction loiter and gimbal stare in the implementation, progress."""

import math

import pytest
from shapely.geometry import Point

from services.messages import cmasi, impact, uxtask, vehicles
from services.service import ConfigError
from services.tasks.impact_point_search import ImpactPointSearchTaskService
from tests.unit.impact_support import (
    composed_ids,
    errors,
    square_keep_in,
    square_keep_out,
    square_polygon,
)
from tests.unit.tasks_support import (
    air_vehicle,
    camera_payloads,
    fly_plan,
    implementation_request,
    loc,
    ne,
    plan_options,
    start_task,
    vehicle_state,
)

POI = (2000.0, 1000.0)
LOITER = (2500.0, 1500.0)


def point_task(standoff=0.0, wedges=(), poi_id=55, where=None, action=True, radius=200.0):
    desired = (
        cmasi.LoiterAction(
            Location=loc(*LOITER, 300.0), Radius=radius, Duration=60000, Airspeed=18.0
        )
        if action
        else None
    )
    return impact.ImpactPointSearchTask(
        TaskID=7,
        SearchLocationID=poi_id,
        SearchLocation=loc(*where) if where else None,
        StandoffDistance=standoff,
        ViewAngleList=list(wedges),
        DesiredAction=desired,
    )


def poi(pid=55, at=POI):
    return impact.PointOfInterest(PointID=pid, Location=loc(*at, 12.0))


def setup(task, configs=None, extra=None):
    configs = configs or (air_vehicle(1), air_vehicle(2))
    extra = (poi(),) if extra is None else extra
    return start_task(ImpactPointSearchTaskService, task, configs, extra)


def options_of(bus, rec, entities=(1, 2), region=0):
    return plan_options(bus, rec, 7, entities, region)


def implement(bus, rec, option_id, vehicle=1, first_wp=5, start_time=1000):
    req = implementation_request(
        7, option_id, vehicle, (0.0, 0.0), 0.0, first_wp, start_time=start_time
    )
    bus.publish(req)
    bus.run_until_idle()
    return rec.of(uxtask.TaskImplementationResponse)[-1]


def test_sixteen_headings_at_the_loiter_point_without_standoff():
    bus, svc, _, rec = setup(point_task())
    assert rec.of(uxtask.TaskInitialized) == [uxtask.TaskInitialized(TaskID=7)]
    tpo = options_of(bus, rec)
    assert [o.OptionID for o in tpo.Options] == list(range(10, 26))
    assert [o.StartHeading for o in tpo.Options] == [(k * 22.5 + 180.0) % 360.0 for k in range(16)]
    assert all(o.EndHeading == o.StartHeading for o in tpo.Options)
    assert all(o.Cost == 0 and o.EligibleEntities == [1, 2] for o in tpo.Options)
    # the options go to the DesiredAction's loiter point, not to the POI
    assert all(ne(o.StartLocation) == pytest.approx(LOITER, abs=1e-3) for o in tpo.Options)
    assert all(ne(o.EndLocation) == pytest.approx(LOITER, abs=1e-3) for o in tpo.Options)
    assert composed_ids(tpo.Composition) == list(range(10, 26))
    assert tpo.Composition.startswith("+(p10 p11")
    assert svc.search_location.Altitude == 12.0  # from the POI
    assert errors(rec) == [] and bus.faults == []


def test_search_location_id_zero_uses_the_search_location_and_no_action_loiters_there():
    task = point_task(poi_id=0, where=(100.0, -300.0), action=False)
    bus, svc, _, rec = setup(task, extra=(poi(),))
    tpo = options_of(bus, rec)
    assert ne(svc.search_location) == pytest.approx((100.0, -300.0), abs=1e-3)
    assert all(ne(o.StartLocation) == pytest.approx((100.0, -300.0), abs=1e-3) for o in tpo.Options)
    assert errors(rec) == []


def test_no_search_location_and_id_zero_is_rejected_at_configuration():
    svc = ImpactPointSearchTaskService(task=point_task(poi_id=0))
    with pytest.raises(ConfigError, match="no SearchLocation"):
        svc.configure()


def test_unknown_point_of_interest_is_an_error_and_gives_no_options():
    bus, svc, _, rec = setup(point_task(poi_id=99))
    assert any("PointOfInterest 99" in e for e in errors(rec))
    tpo = options_of(bus, rec)
    assert tpo.Options == [] and tpo.Composition == ""
    assert sum("PointOfInterest 99" in e for e in errors(rec)) == 2  # at start and per request
    assert bus.faults == []


def test_poi_arriving_after_the_task_does_not_change_it():
    bus, svc, _, rec = setup(point_task())
    bus.publish(poi(at=(0.0, 0.0)))
    bus.run_until_idle()
    assert ne(svc.search_location) == pytest.approx(POI, abs=1e-3)


def test_standoff_options_start_out_at_the_standoff_and_cost_in_milliseconds():
    bus, _, _, rec = setup(point_task(standoff=400.0), (air_vehicle(1), air_vehicle(2, speed=40.0)))
    tpo = options_of(bus, rec)
    assert len(tpo.Options) == 32  # 16 headings x 2 speed groups
    assert [o.OptionID for o in tpo.Options] == list(range(10, 42))
    east, east_fast = tpo.Options[8], tpo.Options[9]  # h = 90°: from the east, flying west
    assert east.EligibleEntities == [1] and east_fast.EligibleEntities == [2]
    n, e = ne(east.StartLocation)
    assert (n - LOITER[0], e - LOITER[1]) == (
        pytest.approx(0.0, abs=0.01),
        pytest.approx(400.0, abs=0.01),
    )
    assert ne(east.EndLocation) == pytest.approx(LOITER, abs=1e-3)
    assert east.StartHeading == 270.0
    assert east.Cost == 20000  # 400 m at 20 m/s, in ms (the original says 20)
    assert east_fast.Cost == 10000
    assert composed_ids(tpo.Composition) == list(range(10, 42))


def test_negative_standoff_gives_one_heading_and_wedges_give_theirs():
    bus, _, _, rec = setup(point_task(standoff=-1.0))
    tpo = options_of(bus, rec)
    assert [(o.OptionID, o.StartHeading) for o in tpo.Options] == [(10, 180.0)]
    wedge = cmasi.Wedge(AzimuthCenterline=90.0, AzimuthExtent=45.0, VerticalCenterline=-45.0)
    bus, _, _, rec = setup(point_task(wedges=[wedge]))
    tpo = options_of(bus, rec)
    assert [o.StartHeading for o in tpo.Options] == [247.5, 270.0, 292.5]


def test_loiter_point_inside_a_keep_out_moves_one_and_a_half_radii_beyond_it():
    # LOITER (2500, 1500) is 400 m inside the west edge (east = 1100) of this zone
    zone = square_keep_out(3, 2500.0, 1600.0, 500.0)
    bus, _, _, rec = setup(point_task(radius=200.0), extra=(poi(), zone))
    tpo = options_of(bus, rec)
    moved = ne(tpo.Options[0].StartLocation)
    assert moved == pytest.approx((2500.0, 1100.0 - 300.0), abs=0.5)
    assert square_polygon(2500.0, 1600.0, 500.0).exterior.distance(Point(moved[1], moved[0])) == (
        pytest.approx(300.0, abs=0.5)
    )


def test_loiter_ring_touching_a_keep_out_moves_out_and_radius_zero_uses_the_turn_radius():
    zone = square_keep_out(3, 2500.0, 1750.0, 100.0)  # west edge 100 m east of the point
    bus, _, _, rec = setup(point_task(radius=200.0), extra=(poi(), zone))
    moved = ne(options_of(bus, rec).Options[0].StartLocation)
    assert moved == pytest.approx((2500.0, 1650.0 - 300.0), abs=0.5)
    # radius 0 (vehicle default): the ring is the 25° bank turn at 20 m/s, 100 m → offset 150
    bus, _, _, rec = setup(point_task(radius=0.0), extra=(poi(), zone))
    moved = ne(options_of(bus, rec).Options[0].StartLocation)
    assert moved == pytest.approx((2500.0, 1650.0 - 150.0), abs=0.5)


def test_standoff_points_outside_the_request_keep_in_are_skipped():
    keep_in = square_keep_in(4, LOITER[0], LOITER[1], 600.0)
    region = cmasi.OperatingRegion(ID=9, KeepInAreas=[4])
    bus, _, _, rec = setup(point_task(standoff=900.0), extra=(poi(), keep_in, region))
    assert options_of(bus, rec, region=9).Options == []  # beyond even the corners (849 m)
    bus, _, _, rec = setup(point_task(standoff=500.0), extra=(poi(), keep_in, region))
    tpo = options_of(bus, rec, region=9)
    assert len(tpo.Options) == 16  # every start 500 m out lies within the 600 m square
    assert errors(rec) == []


def test_implementation_without_standoff_untagged_transition_loiter_and_stare():
    bus, svc, planner, rec = setup(point_task())
    options_of(bus, rec)
    resp = implement(bus, rec, 10)
    (req,) = planner.requests
    assert [c.RouteID for c in req.RouteRequests] == [1]
    wps = resp.TaskWaypoints
    assert [w.Number for w in wps] == [5, 6, 7]
    assert [w.NextWaypoint for w in wps] == [6, 7, 7]
    assert [w.AssociatedTasks for w in wps] == [[], [7], []]  # transition not tagged
    assert ne(wps[1]) == pytest.approx(LOITER, abs=0.01)
    (stare,) = wps[0].VehicleActionList
    assert isinstance(stare, cmasi.GimbalStareAction)
    assert stare.PayloadID == 101 and stare.Duration == 0
    assert ne(stare.Starepoint) == pytest.approx(POI, abs=0.01)  # the point, not the loiter
    (loiter,) = wps[1].VehicleActionList
    assert isinstance(loiter, cmasi.LoiterAction)
    assert loiter.AssociatedTaskList == [7] and loiter.Radius == 200.0
    assert loiter.Duration == 60000 and loiter.Airspeed == 18.0
    assert loiter.Location.Altitude == wps[1].Altitude == 500.0
    assert ne(loiter.Location) == pytest.approx(LOITER, abs=0.01)
    assert wps[1].TurnType == cmasi.TurnType.TurnShort
    assert not any(isinstance(a, cmasi.LoiterAction) for a in wps[2].VehicleActionList)
    assert resp.FinalTime == 1000 + int(math.dist((0.0, 0.0), LOITER) / 20.0 * 1000)
    assert svc.task.DesiredAction.AssociatedTaskList == []  # the task's own action is untouched


def test_implementation_with_standoff_flies_the_in_leg_tagged_and_loiters_at_its_end():
    bus, _, planner, rec = setup(point_task(standoff=400.0))
    options_of(bus, rec)
    resp = implement(bus, rec, 10, start_time=0)  # h = 0: from the north
    assert [c.RouteID for c in planner.requests[-1].RouteRequests] == [2, 1]
    wps = resp.TaskWaypoints
    # the transition's end merged into the in-leg's start, which is on task
    assert [w.AssociatedTasks for w in wps] == [[], [7], [7], []]
    assert ne(wps[1]) == pytest.approx((LOITER[0] + 400.0, LOITER[1]), abs=0.01)
    assert any(isinstance(a, cmasi.LoiterAction) for a in wps[2].VehicleActionList)
    transition = math.dist((0.0, 0.0), (LOITER[0] + 400.0, LOITER[1]))
    assert resp.FinalTime == pytest.approx(transition / 20.0 * 1000 + 20000, abs=2)


def test_moved_loiter_point_is_the_one_flown_and_loitered_at():
    zone = square_keep_out(3, 2500.0, 1600.0, 500.0)
    bus, _, _, rec = setup(point_task(), extra=(poi(), zone))
    options_of(bus, rec)
    wps = implement(bus, rec, 10).TaskWaypoints
    loiter = next(a for a in wps[1].VehicleActionList if isinstance(a, cmasi.LoiterAction))
    assert ne(wps[1]) == pytest.approx((2500.0, 800.0), abs=0.5)
    assert ne(loiter.Location) == pytest.approx((2500.0, 800.0), abs=0.5)


def test_surface_vehicle_holds_at_a_tagged_self_looping_copy():
    boat = vehicles.SurfaceVehicleConfiguration(
        ID=3,
        NominalSpeed=10.0,
        NominalAltitude=0.0,
        PayloadConfigurationList=camera_payloads(),
    )
    bus, _, _, rec = setup(point_task(), (boat,))
    options_of(bus, rec, entities=(3,))
    wps = implement(bus, rec, 10, vehicle=3).TaskWaypoints
    assert [w.Number for w in wps] == [5, 6, 7]
    assert [w.NextWaypoint for w in wps] == [6, 7, 7]
    assert [w.AssociatedTasks for w in wps] == [[], [7], [7]]  # no untagged terminal copy
    assert any(isinstance(a, cmasi.LoiterAction) for a in wps[2].VehicleActionList)
    assert not any(isinstance(a, cmasi.LoiterAction) for a in wps[1].VehicleActionList)


def test_vehicle_without_gimbal_stares_with_payload_zero_and_no_action_adds_no_loiter():
    configs = (air_vehicle(1, payloads=camera_payloads(gimbal=False)),)
    bus, _, _, rec = setup(point_task(action=False), configs)
    options_of(bus, rec, entities=(1,))
    wps = implement(bus, rec, 10).TaskWaypoints
    assert wps[0].VehicleActionList[0].PayloadID == 0
    assert ne(wps[1]) == pytest.approx(POI, abs=0.01)  # loiters (flies) to the point itself
    assert all(not isinstance(a, cmasi.LoiterAction) for w in wps for a in w.VehicleActionList)


def test_active_then_completed_without_payload_commands():
    bus, svc, _, rec = setup(point_task())
    options_of(bus, rec)
    resp = implement(bus, rec, 10)
    fly_plan(bus, resp)
    bus.clock.set_now(5000)
    bus.publish(vehicle_state(1, tasks=[], wp=5))
    bus.publish(vehicle_state(1, *LOITER, tasks=[7], wp=6))
    bus.run_until_idle()
    assert rec.of(uxtask.TaskActive) == [
        uxtask.TaskActive(TaskID=7, EntityID=1, TimeTaskActivated=5000)
    ]
    bus.clock.set_now(65000)
    bus.publish(vehicle_state(1, *LOITER, tasks=[], wp=7))
    bus.run_until_idle()
    assert rec.of(uxtask.TaskComplete) == [
        uxtask.TaskComplete(TaskID=7, EntitiesInvolved=[1], TimeTaskCompleted=65000)
    ]
    assert rec.of(cmasi.VehicleActionCommand) == []  # the stare is a waypoint action
    assert errors(rec) == [] and bus.faults == []
