"""PatternSearchTask: POI resolution, an option for every vehicle, spiral growth and extent,
sector passes through the centre, a sweep covering the square, zones, stares and progress."""

import math
import xml.etree.ElementTree as ET

import pytest
from shapely.geometry import Point
from shapely.ops import unary_union

from services.messages import cmasi, impact, uxnative, uxtask
from services.sensors.sensor_manager import SensorManagerService
from services.tasks import task_geometry as geo
from services.tasks.pattern_search import PatternSearchTaskService, spiral
from services.tasks.task_manager import TaskManagerService
from tests.unit.impact_support import (
    composed_ids,
    errors,
    route_points,
    segment,
    square_keep_out,
    square_polygon,
)
from tests.unit.tasks_support import (
    Recorder,
    air_vehicle,
    fly_plan,
    implementation_request,
    loc,
    make_bus,
    ne,
    plan_options,
    start_task,
    vehicle_state,
)

C = (3000.0, 2000.0)
SPACING = 0.9 * 2.0 * 500.0 / math.sin(math.radians(60.0)) * math.tan(math.radians(22.5))
LEAD = 500.0 / math.tan(math.radians(60.0 - 45.0 / (1024 / 768) / 2))
TRAIL = 500.0 / math.tan(math.radians(60.0 + 45.0 / (1024 / 768) / 2))
Spiral, Sector, Sweep = (impact.AreaSearchPattern[n] for n in ("Spiral", "Sector", "Sweep"))


def poi(pid=44, at=C):
    return impact.PointOfInterest(PointID=pid, Location=loc(*at, 20.0))


def pattern_task(pattern=Spiral, extent=1000.0, poi_id=44, where=None, bands=(), gsd=0.0):
    return impact.PatternSearchTask(
        TaskID=6,
        SearchLocationID=poi_id,
        SearchLocation=loc(*where) if where else None,
        Pattern=pattern,
        Extent=extent,
        DesiredWavelengthBands=list(bands),
        GroundSampleDistance=gsd,
    )


def setup(task, configs=None, extra=None, options=None):
    configs = configs or (air_vehicle(1), air_vehicle(2))
    extra = (poi(),) if extra is None else extra
    return start_task(
        PatternSearchTaskService, task, configs, extra, options, before=[SensorManagerService]
    )


def options(bus, rec, entities=(1, 2), region=0):
    return plan_options(bus, rec, 6, entities, region)


def cost_request(planner, vehicle):
    (req,) = [r for r in planner.requests if r.IsCostOnlyRequest and r.VehicleID == vehicle]
    return req


def rel(p):
    return p[0] - C[0], p[1] - C[1]


def test_every_vehicle_of_a_group_gets_an_option_and_its_footprint():
    bus, svc, planner, rec = setup(pattern_task(gsd=0.4))
    tpo = options(bus, rec)
    assert [(o.OptionID, o.EligibleEntities) for o in tpo.Options] == [(10, [1]), (11, [2])]
    assert composed_ids(tpo.Composition) == [10, 11]
    (fr,) = rec.of(uxtask.SensorFootprintRequests)
    assert [(f.FootprintRequestID, f.VehicleID) for f in fr.Footprints] == [(10, 1), (11, 2)]
    assert fr.Footprints[0].GroundSampleDistances == [pytest.approx(0.4)]
    assert fr.Footprints[0].ElevationAngles == [pytest.approx(math.radians(-60.0))]
    assert svc.search_location.Altitude == 20.0
    assert errors(rec) == [] and bus.faults == []


def test_spiral_grows_a_spacing_per_turn_out_past_the_extent():
    waypoints, aims = spiral(C, 1000.0, SPACING, 200.0)
    radii = [math.dist(C, a) for a in aims]
    assert radii[0] == pytest.approx(50.0)
    assert rel(aims[0]) == pytest.approx((0.0, 50.0))  # starts east, turns counter-clockwise
    assert rel(aims[1])[0] > 0.0
    assert radii[-2] <= 1000.0 + 0.55 * SPACING < radii[-1]  # the extent is covered
    assert all(b > a for a, b in zip(radii[1:], radii[2:], strict=False))
    # one full turn later the aim point is 0.9 spacings further out
    theta, k, turns = 0.0, 1, []
    angles = [math.atan2(a[0] - C[0], a[1] - C[1]) for a in aims]
    for a, b in zip(angles[1:], angles[2:], strict=False):
        theta += (b - a) % (2 * math.pi)
        k += 1
        turns.append((theta, radii[k]))
    r_at = dict(turns)
    thetas = [t for t, _ in turns]
    t0 = thetas[3]
    t1 = min(thetas, key=lambda t: abs(t - t0 - 2 * math.pi))
    growth = (r_at[t1] - r_at[t0]) * 2 * math.pi / (t1 - t0)
    assert growth == pytest.approx(0.9 * SPACING, rel=0.01)
    # aim points 50 m of arc apart; the vehicle never inside the centre radius
    arcs = [
        r * ((b - a) % (2 * math.pi)) for r, a, b in zip(radii, angles, angles[1:], strict=False)
    ]
    assert arcs == pytest.approx([50.0] * len(arcs))
    assert all(math.dist(C, w) >= 200.0 - 1e-6 for w in waypoints)
    assert all(
        math.dist(C, w) == pytest.approx(max(r, 200.0))
        for w, r in zip(waypoints, radii, strict=False)
    )


def test_spiral_option_flies_its_waypoints_and_is_costed_by_the_planner():
    bus, _, planner, rec = setup(pattern_task(extent=600.0), (air_vehicle(1),))
    (option,) = options(bus, rec, entities=(1,)).Options
    waypoints, _ = spiral(C, 600.0, SPACING, 200.0)
    legs = route_points(cost_request(planner, 1))
    assert len(legs) == len(waypoints) - 1
    assert [a for a, _ in legs] == [pytest.approx(w, abs=0.01) for w in waypoints[:-1]]
    assert ne(option.StartLocation) == pytest.approx(waypoints[0], abs=0.01)
    assert ne(option.EndLocation) == pytest.approx(waypoints[-1], abs=0.01)
    assert option.StartHeading == pytest.approx(geo.bearing_deg(waypoints[0], waypoints[1]))
    assert option.EndHeading == pytest.approx(geo.bearing_deg(waypoints[-2], waypoints[-1]))
    length = geo.polyline_length(waypoints)  # not counting centre → first waypoint
    assert option.Cost == pytest.approx(length / 20.0 * 1000, abs=len(legs))


def test_spiral_centre_radius_option_and_a_zero_extent_spiral():
    bus, _, planner, rec = setup(
        pattern_task(extent=0.0), (air_vehicle(1),), options={"SpiralCenterRadius_m": "350"}
    )
    (option,) = options(bus, rec, entities=(1,)).Options
    legs = route_points(cost_request(planner, 1))
    assert len(legs) == 1  # r = 50 m, then 255 m > 0.55 spacing: done
    assert math.dist(C, legs[0][0]) == pytest.approx(350.0)
    assert math.dist(C, legs[0][1]) == pytest.approx(350.0)


def test_sector_passes_cross_the_centre_a_spacing_apart_at_the_rim():
    extent = 1500.0
    bus, _, planner, rec = setup(pattern_task(Sector, extent), (air_vehicle(1),))
    (option,) = options(bus, rec, entities=(1,)).Options
    legs = route_points(cost_request(planner, 1))
    passes = legs[::2]
    alpha = SPACING / extent
    count = math.ceil((math.pi - alpha / 2) / alpha)
    assert len(passes) == count and len(legs) == 2 * count - 1
    for k, (a, b) in enumerate(passes):
        assert segment(a, b).distance(Point(C[1], C[0])) < 1e-6  # through the centre
        direction = (90.0 - math.degrees(k * alpha)) % 360.0
        if k % 2:
            direction = (direction + 180.0) % 360.0
        assert geo.bearing_deg(a, b) == pytest.approx(direction, abs=1e-6)
        assert math.dist(C, a) == pytest.approx(extent + LEAD, abs=1e-6)
        assert math.dist(C, b) == pytest.approx(extent - TRAIL, abs=1e-6)
    # neighbouring passes are one spacing apart at the Extent
    rim = [
        (C[0] + extent * math.sin(k * alpha), C[1] + extent * math.cos(k * alpha)) for k in range(2)
    ]
    assert math.dist(*rim) == pytest.approx(2 * extent * math.sin(alpha / 2))
    assert extent * alpha == pytest.approx(SPACING)
    assert option.StartHeading == pytest.approx(90.0)


def test_sweep_lanes_cover_the_square_of_side_twice_the_extent():
    extent = 1000.0
    bus, _, planner, rec = setup(pattern_task(Sweep, extent), (air_vehicle(1),))
    (option,) = options(bus, rec, entities=(1,)).Options
    lanes = route_points(cost_request(planner, 1))[::2]
    assert len(lanes) == math.ceil(2 * extent / SPACING)
    easts = [a[1] for a, _ in lanes]
    assert [b - a for a, b in zip(easts, easts[1:], strict=False)] == pytest.approx(
        [SPACING] * (len(lanes) - 1)
    )
    assert sum(easts) / len(easts) == pytest.approx(C[1])  # centred on the point
    swaths = []
    for a, b in lanes:
        assert a[1] == pytest.approx(b[1])  # north-south
        un = 1.0 if b[0] > a[0] else -1.0
        seen = ((a[0] + TRAIL * un, a[1]), (b[0] + LEAD * un, b[1]))
        swaths.append(segment(*seen).buffer(SPACING / 0.9 / 2, cap_style="flat"))
    square = square_polygon(*C, extent)
    assert square.difference(unary_union(swaths)).area < 1.0
    assert option.StartHeading == 0.0


def test_sector_or_sweep_without_extent_is_an_error_and_no_option():
    for pattern in (Sector, Sweep):
        bus, _, _, rec = setup(pattern_task(pattern, 0.0))
        tpo = options(bus, rec)
        assert tpo.Options == [] and tpo.Composition == ""
        assert any("needs an Extent > 0" in e for e in errors(rec))
        assert bus.faults == []


def test_unknown_point_of_interest_and_search_location_fallback():
    bus, _, _, rec = setup(pattern_task(poi_id=12))
    assert any("PointOfInterest 12" in e for e in errors(rec))
    assert options(bus, rec).Options == []
    bus, svc, planner, rec = setup(pattern_task(poi_id=0, where=(0.0, 0.0), extent=300.0))
    assert svc.search_location is not None and errors(rec) == []
    tpo = options(bus, rec)
    assert math.dist((0.0, 0.0), ne(tpo.Options[0].StartLocation)) == pytest.approx(200.0)


def test_pattern_stays_out_of_keep_outs():
    zone = square_keep_out(3, C[0], C[1] + 700.0, 150.0)
    region = cmasi.OperatingRegion(ID=2, KeepOutAreas=[3])
    blocked = square_polygon(C[0], C[1] + 700.0, 150.0)
    for pattern in (Spiral, Sector, Sweep):
        bus, _, planner, rec = setup(
            pattern_task(pattern, 1000.0), (air_vehicle(1),), extra=(poi(), zone, region)
        )
        assert len(options(bus, rec, entities=(1,), region=2).Options) == 1
        req = cost_request(planner, 1)
        assert req.OperatingRegion == 2
        legs = route_points(req)
        inner = blocked.buffer(-0.5)  # lane pieces may end on the boundary
        for a, b in legs:
            assert not inner.contains(Point(a[1], a[0]))
            assert not inner.contains(Point(b[1], b[0]))
        if pattern != Spiral:  # the lanes themselves are clipped; turns are the planner's
            for a, b in legs[::2]:
                assert not segment(a, b).intersects(blocked.buffer(-0.5))


def test_spiral_implementation_and_camera_following_the_aim_point():
    bus, svc, _, rec = setup(pattern_task(extent=600.0, bands=[cmasi.WavelengthBand.EO]))
    videos = bus.add(Recorder(svc.context, uxnative.VideoRecord))
    options(bus, rec)
    bus.publish(implementation_request(6, 10, 1, (0.0, 0.0), 0.0, first_wp=1))
    bus.publish(implementation_request(6, 11, 2, (0.0, 0.0), 0.0, first_wp=1, rid=2))
    bus.run_until_idle()
    resp = rec.of(uxtask.TaskImplementationResponse)[0]
    waypoints, aims = spiral(C, 600.0, SPACING, 200.0)
    wps = resp.TaskWaypoints
    assert wps[0].AssociatedTasks == [] and wps[-1].AssociatedTasks == []
    assert all(w.AssociatedTasks == [6] for w in wps[1:-1])
    assert [ne(w) for w in wps[1:-1]] == [pytest.approx(w, abs=0.01) for w in waypoints]
    fly_plan(bus, resp)
    k = len(waypoints) // 2
    half = (
        (waypoints[k][0] + waypoints[k + 1][0]) / 2,
        (waypoints[k][1] + waypoints[k + 1][1]) / 2,
    )
    bus.publish(vehicle_state(1, *waypoints[k], tasks=[6], wp=k + 2))
    bus.publish(vehicle_state(1, *half, tasks=[6], wp=k + 3))  # under 50 m on: not re-aimed
    bus.publish(vehicle_state(1, *waypoints[k + 3], tasks=[6], wp=k + 5))
    bus.publish(vehicle_state(1, *waypoints[-1], tasks=[], wp=wps[-1].Number))
    bus.run_until_idle()
    first, second = rec.of(cmasi.VehicleActionCommand)
    stream, stare = first.VehicleActionList
    assert stream == cmasi.VideoStreamAction(
        AssociatedTaskList=[6], VideoStreamID=0, ActiveSensor=1001
    )
    assert stare.PayloadID == 101 and stare.AssociatedTaskList == [6]
    assert ne(stare.Starepoint) == pytest.approx(aims[k], abs=0.01)
    assert stare.Starepoint.Altitude == 20.0
    (stare2,) = second.VehicleActionList
    assert ne(stare2.Starepoint) == pytest.approx(aims[k + 3], abs=0.01)
    assert videos.got == [uxnative.VideoRecord(Record=True)]
    assert [m.EntitiesInvolved for m in rec.of(uxtask.TaskComplete)] == [[1]]
    assert errors(rec) == [] and bus.faults == []


def test_sector_looks_down_ahead_while_active():
    bus, svc, _, rec = setup(pattern_task(Sector, 1000.0), (air_vehicle(1),))
    videos = bus.add(Recorder(svc.context, uxnative.VideoRecord))
    options(bus, rec, entities=(1,))
    bus.publish(implementation_request(6, 10, 1, (0.0, 0.0), 0.0, first_wp=1))
    bus.run_until_idle()
    (resp,) = rec.of(uxtask.TaskImplementationResponse)
    fly_plan(bus, resp)
    bus.publish(vehicle_state(1, *C, tasks=[6], wp=2))
    bus.publish(vehicle_state(1, *C, tasks=[6], wp=3))
    bus.run_until_idle()
    (cmd,) = rec.of(cmasi.VehicleActionCommand)
    assert cmd.VehicleActionList == [
        cmasi.GimbalAngleAction(AssociatedTaskList=[6], PayloadID=101, Azimuth=0.0, Elevation=-80.0)
    ]
    assert videos.got == [uxnative.VideoRecord(Record=True)]
    assert [m.EntityID for m in rec.of(uxtask.TaskActive)] == [1]


def test_created_by_the_task_manager_with_its_bundled_poi_and_task_options():
    bus, ctx, _, rec = make_bus()
    bus.add(SensorManagerService(ctx))
    manager = TaskManagerService(ctx)
    manager.configure(
        ET.fromstring(
            '<Service Type="TaskManagerService"><TaskOptions TaskId="6">'
            '<Option OptionName="SpiralCenterRadius_m" Value="300"/></TaskOptions></Service>'
        )
    )
    bus.add(manager)
    for msg in (air_vehicle(1), poi(), pattern_task(extent=500.0)):
        bus.publish(msg)
    bus.run_until_idle()
    (svc,) = [s for s in bus.services.values() if isinstance(s, PatternSearchTaskService)]
    assert svc.task_options == {"SpiralCenterRadius_m": "300"}
    assert ne(svc.search_location) == pytest.approx(C, abs=1e-3)
    (option,) = options(bus, rec, entities=(1,)).Options
    assert math.dist(C, ne(option.StartLocation)) == pytest.approx(300.0)
    assert errors(rec) == [] and bus.faults == []
