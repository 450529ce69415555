"""AngledAreaSearchTask: AOI resolution, four corner options per vehicle, lanes along SweepAngle
spaced 0.9 footprint widths (clamped by the TaskOptions), rotated rectangles, zones, progress."""

import math

import pytest
from shapely.geometry import Point, Polygon

from services.messages import cmasi, impact, uxtask
from services.sensors.sensor_manager import SensorManagerService
from services.tasks import task_geometry as geo
from services.tasks.angled_area_search import AngledAreaSearchTaskService, corner_passes
from tests.unit.impact_support import (
    composed_ids,
    errors,
    route_points,
    segment,
    square_keep_in,
)
from tests.unit.tasks_support import (
    FRAME,
    air_vehicle,
    fly_plan,
    implementation_request,
    loc,
    ne,
    plan_options,
    start_task,
    vehicle_state,
)

CENTRE = (3000.0, 0.0)
# the test camera's widest zoom (45° HFOV, 4:3) at 500 m, 60° down, as the SensorManager has it
SPACING = 0.9 * 2.0 * 500.0 / math.sin(math.radians(60.0)) * math.tan(math.radians(22.5))
LEAD = 500.0 / math.tan(math.radians(60.0 - 45.0 / (1024 / 768) / 2))
TRAIL = 500.0 / math.tan(math.radians(60.0 + 45.0 / (1024 / 768) / 2))
SQUARE = [(4000.0, -1000.0), (4000.0, 1000.0), (2000.0, 1000.0), (2000.0, -1000.0)]


def square_aoi(aid=21):
    return impact.AreaOfInterest(
        AreaID=aid, Area=cmasi.Polygon(BoundaryPoints=[loc(*p) for p in SQUARE])
    )


def area_task(sweep=0.0, area_id=21, gsd=0.0):
    return impact.AngledAreaSearchTask(
        TaskID=5, SearchAreaID=area_id, SweepAngle=sweep, GroundSampleDistance=gsd
    )


def setup(task, configs=None, extra=None, options=None):
    configs = configs or (air_vehicle(1), air_vehicle(2))
    extra = (square_aoi(),) if extra is None else extra
    return start_task(
        AngledAreaSearchTaskService, task, configs, extra, options, before=[SensorManagerService]
    )


def options(bus, rec, entities=(1, 2), region=0):
    return plan_options(bus, rec, 5, entities, region)


def request_for(planner, option):
    """The cost-only RoutePlanRequest whose first leg starts at the option's start."""
    (req,) = [
        r
        for r in planner.requests
        if r.IsCostOnlyRequest
        and r.VehicleID == option.EligibleEntities[0]
        and r.RouteRequests[0].StartLocation == option.StartLocation
    ]
    return req


def lane_legs(req):
    return route_points(req)[::2]  # lane, turn, lane, turn, …


def test_four_corner_options_per_vehicle_along_the_sweep_angle():
    bus, svc, planner, rec = setup(area_task())
    tpo = options(bus, rec)
    (fr,) = rec.of(uxtask.SensorFootprintRequests)
    assert fr.RequestID == 5
    assert [(f.FootprintRequestID, f.VehicleID) for f in fr.Footprints] == [(1, 1), (2, 2)]
    assert fr.Footprints[0].ElevationAngles == [pytest.approx(math.radians(-60.0))]
    assert [o.OptionID for o in tpo.Options] == list(range(10, 18))
    assert [o.EligibleEntities for o in tpo.Options] == [[1]] * 4 + [[2]] * 4
    assert composed_ids(tpo.Composition) == list(range(10, 18))
    first_lane = -1000.0 + SPACING / 2
    by_id = {o.OptionID: o for o in tpo.Options}
    # 13 (k = 1): west side, first lane up; 11 (k = 3): west, down; 10 (k = 2): east, up;
    # 12 (k = 0): east, down
    assert ne(by_id[13].StartLocation) == pytest.approx((2000.0 - LEAD, first_lane), abs=0.01)
    assert ne(by_id[11].StartLocation) == pytest.approx((4000.0 + LEAD, first_lane), abs=0.01)
    assert ne(by_id[10].StartLocation) == pytest.approx((2000.0 - LEAD, -first_lane), abs=0.01)
    assert ne(by_id[12].StartLocation) == pytest.approx((4000.0 + LEAD, -first_lane), abs=0.01)
    assert [by_id[k].StartHeading for k in (10, 11, 12, 13)] == [0.0, 180.0, 180.0, 0.0]
    for o in tpo.Options:
        lanes = lane_legs(request_for(planner, o))
        assert len(lanes) == 5  # 2000 m wide at 430 m spacing
        easts = [a[1] for a, _ in lanes]
        assert all(
            abs(b - a) == pytest.approx(SPACING, abs=1e-3)
            for a, b in zip(easts, easts[1:], strict=False)
        )
        assert all(a[1] == pytest.approx(b[1], abs=1e-6) for a, b in lanes)  # due north/south
        headings = [geo.bearing_deg(a, b) for a, b in lanes]
        assert headings == [o.StartHeading, (o.StartHeading + 180) % 360] * 2 + [o.StartHeading]
    turn = math.dist((4000.0 - TRAIL, first_lane), (4000.0 + LEAD, first_lane + SPACING))
    lane = 2000.0 + LEAD - TRAIL
    assert by_id[13].Cost == pytest.approx((5 * lane + 4 * turn) / 20.0 * 1000, abs=10)
    assert errors(rec) == [] and bus.faults == []


def test_lanes_follow_an_angled_sweep_from_the_start_side_across_the_area():
    bus, _, planner, rec = setup(area_task(sweep=30.0), (air_vehicle(1),))
    tpo = options(bus, rec, entities=(1,))
    assert len(tpo.Options) == 4
    square = Polygon([(e, n) for n, e in SQUARE])
    psi = math.radians(30.0)
    corners = [e * math.cos(psi) - n * math.sin(psi) for n, e in SQUARE]
    lo, hi = min(corners), max(corners)
    for o in tpo.Options:
        lanes = lane_legs(request_for(planner, o))
        assert {round(geo.bearing_deg(a, b), 6) for a, b in lanes} == {30.0, 210.0}
        across = [a[1] * math.cos(psi) - a[0] * math.sin(psi) for a, _ in lanes]
        gaps = [abs(b - a) for a, b in zip(across, across[1:], strict=False)]
        assert gaps == pytest.approx([SPACING] * len(gaps), abs=1e-3)
        first = lo + SPACING / 2 if across[1] > across[0] else hi - SPACING / 2
        assert across[0] == pytest.approx(first, abs=1e-3)
        assert min(across[-1] - lo, hi - across[-1]) < SPACING  # the far side is reached
        for a, b in lanes:  # each lane crosses the area, lead before and trail short of it
            assert segment(a, b).intersects(square)
            assert not square.covers(Point(a[1], a[0]))


def test_rotated_rectangle_keeps_its_rotation_and_lanes_keep_the_sweep_angle():
    rect = cmasi.Rectangle(CenterPoint=loc(*CENTRE), Width=1000.0, Height=2000.0, Rotation=45.0)
    aoi = impact.AreaOfInterest(AreaID=21, Area=rect)
    bus, _, planner, rec = setup(area_task(sweep=0.0), (air_vehicle(1),), extra=(aoi,))
    tpo = options(bus, rec, entities=(1,))
    outline = Polygon([(e, n) for n, e in geo.boundary_ne(FRAME, rect)])
    for o in tpo.Options:
        for a, b in lane_legs(request_for(planner, o)):
            assert a[1] == pytest.approx(b[1], abs=1e-6)  # heading 0 / 180, not the 45° rotation
            south, north = sorted((a, b))
            # lanes run from lead before the boundary to trail before the far side
            lo = (south[0] + LEAD, south[1]) if a[0] < b[0] else (south[0] - TRAIL, south[1])
            assert outline.exterior.distance(Point(lo[1], lo[0])) < 0.5


def test_lane_width_options_clamp_the_spacing_only_when_both_are_set():
    opts = {"SearchLaneWidthMin_m": "100", "SearchLaneWidthMax_m": "300"}
    bus, _, planner, rec = setup(area_task(), (air_vehicle(1),), options=opts)
    tpo = options(bus, rec, entities=(1,))
    easts = [a[1] for a, _ in lane_legs(request_for(planner, tpo.Options[0]))]
    assert [b - a for a, b in zip(easts, easts[1:], strict=False)] == pytest.approx(
        [-300.0] * 6, abs=1e-6
    )
    bus, _, planner, rec = setup(
        area_task(), (air_vehicle(1),), options={"SearchLaneWidthMax_m": "300"}
    )
    tpo = options(bus, rec, entities=(1,))
    assert len(lane_legs(request_for(planner, tpo.Options[0]))) == 5  # unclamped
    warnings = [s.Info[0].Value for s in rec.of(cmasi.ServiceStatus)]
    assert any("only one of SearchLaneWidthMin_m" in w for w in warnings)


def test_zero_lane_spacing_is_an_error_and_drops_only_that_vehicle():
    low = air_vehicle(2, alt=5.0)  # below 10 m the sensor manager finds no footprint
    bus, _, _, rec = setup(area_task(), (air_vehicle(1), low))
    tpo = options(bus, rec)
    assert [o.EligibleEntities for o in tpo.Options] == [[1]] * 4
    assert composed_ids(tpo.Composition) == [10, 11, 12, 13]
    assert errors(rec) == ["lane spacing is zero: vehicle 2 has no footprint"]


def test_task_gsd_is_asked_for():
    bus, _, _, rec = setup(area_task(gsd=0.5), (air_vehicle(1),))
    options(bus, rec, entities=(1,))
    (fr,) = rec.of(uxtask.SensorFootprintRequests)
    assert fr.Footprints[0].GroundSampleDistances == [0.5]


def test_lanes_stay_out_of_keep_outs_and_inside_keep_ins():
    hole = cmasi.KeepOutZone(
        ZoneID=1,
        Boundary=cmasi.Circle(CenterPoint=loc(3000.0, -1000.0 + SPACING / 2), Radius=150.0),
    )
    keep_in = square_keep_in(2, 3000.0, 0.0, 800.0)
    region = cmasi.OperatingRegion(ID=9, KeepOutAreas=[1], KeepInAreas=[2])
    bus, _, planner, rec = setup(
        area_task(), (air_vehicle(1),), extra=(square_aoi(), hole, keep_in, region)
    )
    tpo = options(bus, rec, entities=(1,), region=9)
    assert len(tpo.Options) == 4
    circle = Point(-1000.0 + SPACING / 2, 3000.0).buffer(150.0)
    allowed = Point(0.0, 3000.0).buffer(800.0, cap_style="square")
    for o in tpo.Options:
        req = request_for(planner, o)
        assert req.OperatingRegion == 9
        for a, b in lane_legs(req):
            piece = segment(a, b)
            assert not piece.intersects(circle.buffer(-0.5))
            assert allowed.buffer(0.5).covers(piece)
    cut = lane_legs(request_for(planner, next(o for o in tpo.Options if o.OptionID == 13)))
    # lanes 1–4 lie in the keep-in (the fifth, 937 m east, does not); the hole cuts the first
    assert len(cut) == 5 and cut[0][1][0] < 3000.0 - 150.0 < 3000.0 + 150.0 < cut[1][0][0]
    assert errors(rec) == [] and bus.faults == []


def test_unknown_area_of_interest_is_an_error_and_no_options():
    bus, _, _, rec = setup(area_task(area_id=99))
    assert any("AreaOfInterest 99" in e for e in errors(rec))
    tpo = options(bus, rec)
    assert tpo.Options == [] and tpo.Composition == ""
    assert rec.of(uxtask.SensorFootprintRequests) == []
    flat = impact.AreaOfInterest(
        AreaID=21, Area=cmasi.Polygon(BoundaryPoints=[loc(0, 0), loc(0, 100), loc(0, 200)])
    )
    bus, _, _, rec = setup(area_task(), extra=(flat,))
    assert any("no area" in e for e in errors(rec))
    assert bus.faults == []


def test_corner_passes_by_hand():
    left_up = corner_passes(SQUARE, 0.0, SPACING, LEAD, TRAIL, True, True)
    right_down = corner_passes(SQUARE, 0.0, SPACING, LEAD, TRAIL, False, False)
    right_up = corner_passes(SQUARE, 0.0, SPACING, LEAD, TRAIL, False, True)
    left_down = corner_passes(SQUARE, 0.0, SPACING, LEAD, TRAIL, True, False)
    e0 = -1000.0 + SPACING / 2
    assert left_up[0][:2] == (pytest.approx((2000 - LEAD, e0)), pytest.approx((4000 - TRAIL, e0)))
    assert left_down[0][:2] == (pytest.approx((4000 + LEAD, e0)), pytest.approx((2000 + TRAIL, e0)))
    assert right_up[0][:2] == (
        pytest.approx((2000 - LEAD, -e0)),
        pytest.approx((4000 - TRAIL, -e0)),
    )
    assert right_down[0][:2] == (
        pytest.approx((4000 + LEAD, -e0)),
        pytest.approx((2000 + TRAIL, -e0)),
    )
    assert [h for *_, h in left_down] == [180.0, 0.0, 180.0, 0.0, 180.0]


def test_implementation_flies_transition_then_lanes_and_completes():
    bus, svc, planner, rec = setup(area_task(), (air_vehicle(1),))
    tpo = options(bus, rec, entities=(1,))
    bus.publish(implementation_request(5, 13, 1, (0.0, 0.0), 0.0, first_wp=3, start_time=100))
    bus.run_until_idle()
    (resp,) = rec.of(uxtask.TaskImplementationResponse)
    req = planner.requests[-1]
    assert not req.IsCostOnlyRequest
    assert [c.RouteID for c in req.RouteRequests] == list(range(2, 11)) + [1]
    wps = resp.TaskWaypoints
    assert wps[0].AssociatedTasks == [] and wps[-1].AssociatedTasks == []
    assert all(w.AssociatedTasks == [5] for w in wps[1:-1])
    assert ne(wps[1]) == pytest.approx((2000.0 - LEAD, -1000.0 + SPACING / 2), abs=0.01)
    option = next(o for o in tpo.Options if o.OptionID == 13)
    transition = math.dist((0.0, 0.0), ne(option.StartLocation))
    assert resp.FinalTime == pytest.approx(100 + option.Cost + transition / 20.0 * 1000, abs=2)
    fly_plan(bus, resp)
    bus.publish(vehicle_state(1, tasks=[5], wp=4))
    bus.publish(vehicle_state(1, tasks=[], wp=wps[-1].Number))
    bus.run_until_idle()
    assert len(rec.of(uxtask.TaskActive)) == 1 and len(rec.of(uxtask.TaskComplete)) == 1
    assert rec.of(cmasi.VehicleActionCommand) == []  # no active hook
    assert bus.faults == []
