"""AreaSearchTask: footprint round trip, lawnmower options, keep-out clipping, implementation."""

import math

import pytest
from shapely.geometry import LineString, Point

from services.messages import cmasi, uxtask
from services.sensors.sensor_manager import SensorManagerService
from services.service import ConfigError
from services.tasks.area_search import CmasiAreaSearchTaskService, lane_passes
from services.tasks.task_service import TaskState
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

CENTRE = (3000.0, 0.0)
SPACING = 0.9 * 478.30  # 45° HFOV at 500 m, 60° down
LEAD, TRAIL = 533.84, 116.58


def rectangle_area():
    # 1000 m east-west, 2000 m north-south
    return cmasi.Rectangle(CenterPoint=loc(*CENTRE), Width=1000.0, Height=2000.0)


def area_task(area=None, wedges=()):
    return cmasi.AreaSearchTask(
        TaskID=5, SearchArea=area or rectangle_area(), ViewAngleList=list(wedges)
    )


def setup(task, configs=None, extra=()):
    configs = configs or (air_vehicle(1), air_vehicle(2))
    return start_task(
        CmasiAreaSearchTaskService, task, configs, extra, before=[SensorManagerService]
    )


def options(bus, rec, entities=(1, 2), region=0):
    return plan_options(bus, rec, 5, entities, region)


def test_lanes_by_hand():
    boundary = [(4000.0, -500.0), (4000.0, 500.0), (2000.0, 500.0), (2000.0, -500.0)]
    lanes = lane_passes(boundary, 0.0, SPACING, LEAD, TRAIL)
    assert len(lanes) == 2
    (a, b, h1), (c, d, h2) = lanes
    assert (h1, h2) == (0.0, 180.0)
    assert a == pytest.approx((2000.0 - LEAD, -500.0 + SPACING / 2), abs=1e-6)
    assert b == pytest.approx((4000.0 - TRAIL, -500.0 + SPACING / 2), abs=1e-6)
    assert c == pytest.approx((4000.0 + LEAD, -500.0 + 1.5 * SPACING), abs=1e-6)
    assert d == pytest.approx((2000.0 + TRAIL, -500.0 + 1.5 * SPACING), abs=1e-6)
    # sweeping east: lanes run east-west, the first on the left (north) side
    east = lane_passes(boundary, 90.0, SPACING, LEAD, TRAIL)
    assert len(east) == 5 and east[0][2] == 90.0 and east[1][2] == 270.0
    assert east[0][0][0] == pytest.approx(4000.0 - SPACING / 2, abs=1e-6)


def test_options_one_per_vehicle_and_heading_costed_by_the_planner():
    bus, svc, planner, rec = setup(area_task())
    tpo = options(bus, rec)
    (fr,) = rec.of(uxtask.SensorFootprintRequests)
    assert fr.RequestID == 5 and len(fr.Footprints) == 32
    assert fr.Footprints[1].VehicleID == 2  # each option asks for its own vehicle
    assert fr.Footprints[0].ElevationAngles == [pytest.approx(math.radians(-60.0))]
    assert [o.OptionID for o in tpo.Options] == list(range(10, 42))
    assert [o.EligibleEntities for o in tpo.Options[:4]] == [[1], [2], [1], [2]]
    assert [o.StartHeading for o in tpo.Options[:4]] == [0.0, 0.0, 22.5, 22.5]
    assert tpo.Composition == "+(" + " ".join(f"p{i}" for i in range(10, 42)) + ")"
    north = tpo.Options[0]
    lane = 2000.0 + LEAD - TRAIL
    turn = math.dist((4000.0 - TRAIL, 0.0), (4000.0 + LEAD, SPACING))
    assert north.Cost == pytest.approx((2 * lane + turn) / 20.0 * 1000, abs=5)
    assert ne(north.StartLocation) == pytest.approx((2000.0 - LEAD, -500.0 + SPACING / 2), abs=0.01)
    assert north.EndHeading == 180.0
    cost_requests = [r for r in planner.requests if r.IsCostOnlyRequest]
    assert len(cost_requests) == 32 and [c.RouteID for c in cost_requests[0].RouteRequests] == [
        2,
        3,
        4,
    ]
    assert svc.state == TaskState.OptionsPublished
    assert bus.faults == []


def test_vehicle_without_gimballed_camera_is_not_eligible():
    configs = (air_vehicle(1), air_vehicle(2, payloads=camera_payloads(gimbal=False)))
    bus, _, _, rec = setup(area_task(), configs)
    tpo = options(bus, rec)
    assert {tuple(o.EligibleEntities) for o in tpo.Options} == {(1,)}
    assert len(tpo.Options) == 16


def test_wedge_gives_its_headings_only():
    wedge = cmasi.Wedge(AzimuthCenterline=90.0, AzimuthExtent=0.0, VerticalCenterline=-90.0)
    bus, _, _, rec = setup(area_task(wedges=[wedge]), (air_vehicle(1),))
    tpo = options(bus, rec, entities=(1,))
    assert [o.StartHeading for o in tpo.Options] == [90.0]
    (fr,) = rec.of(uxtask.SensorFootprintRequests)
    assert fr.Footprints[0].ElevationAngles == [pytest.approx(-math.pi / 2)]


def test_malformed_area_is_rejected():
    two = cmasi.Polygon(BoundaryPoints=[loc(0, 0), loc(100, 0), loc(100, 0)])
    with pytest.raises(ConfigError, match="needs at least 3"):
        CmasiAreaSearchTaskService(task=area_task(two)).configure()
    with pytest.raises(ConfigError, match="no SearchArea"):
        CmasiAreaSearchTaskService(task=cmasi.AreaSearchTask(TaskID=1)).configure()


def test_lanes_avoid_keep_out_zones():
    blocker = cmasi.KeepOutZone(
        ZoneID=1, Boundary=cmasi.Circle(CenterPoint=loc(3000.0, -500.0 + SPACING / 2), Radius=150.0)
    )
    region = cmasi.OperatingRegion(ID=9, KeepOutAreas=[1])
    bus, _, planner, rec = setup(area_task(), (air_vehicle(1),), extra=(blocker, region))
    tpo = options(bus, rec, entities=(1,), region=9)
    first = [r for r in planner.requests if r.IsCostOnlyRequest][0]
    assert first.OperatingRegion == 9
    assert len(first.RouteRequests) == 5  # lane 1 cut in two, a detour leg, turn, lane 2
    circle = Point(-500.0 + SPACING / 2, 3000.0).buffer(150.0)
    for leg in first.RouteRequests[::2]:  # lane pieces
        a, b = ne(leg.StartLocation), ne(leg.EndLocation)
        assert not LineString([(a[1], a[0]), (b[1], b[0])]).intersects(circle.buffer(-0.5))
    assert len(tpo.Options) == 16


def test_implementation_flies_transition_then_lanes():
    bus, svc, planner, rec = setup(area_task(), (air_vehicle(1),))
    options(bus, rec, entities=(1,))
    bus.publish(implementation_request(5, 10, 1, (0.0, 0.0), 0.0, first_wp=3, start_time=100))
    bus.run_until_idle()
    (resp,) = rec.of(uxtask.TaskImplementationResponse)
    req = planner.requests[-1]
    assert not req.IsCostOnlyRequest and [c.RouteID for c in req.RouteRequests] == [2, 3, 4, 1]
    wps = resp.TaskWaypoints
    assert [w.Number for w in wps] == [3, 4, 5, 6, 7, 8]
    assert [w.AssociatedTasks for w in wps] == [[], [5], [5], [5], [5], []]
    assert wps[-1].NextWaypoint == 8 and wps[-2].NextWaypoint == 8
    assert ne(wps[1]) == pytest.approx((2000.0 - LEAD, -500.0 + SPACING / 2), abs=0.01)
    assert resp.FinalHeading == 180.0
    option_cost = rec.of(uxtask.TaskPlanOptions)[0].Options[0].Cost
    transition = math.dist((0.0, 0.0), (2000.0 - LEAD, -500.0 + SPACING / 2))
    assert resp.FinalTime == pytest.approx(100 + option_cost + transition / 20.0 * 1000, abs=2)
    fly_plan(bus, resp)
    bus.publish(vehicle_state(1, tasks=[5], wp=4))
    bus.publish(vehicle_state(1, tasks=[], wp=8))
    bus.run_until_idle()
    assert len(rec.of(uxtask.TaskActive)) == 1 and len(rec.of(uxtask.TaskComplete)) == 1
    (cmd,) = rec.of(cmasi.VehicleActionCommand)
    assert cmd.VehicleActionList[0].Elevation == -90.0
    assert bus.faults == []
