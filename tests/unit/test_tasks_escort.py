"""EscortTask (§8): the point a standoff ahead of or behind the supported entity along its route,
the route from its mission, the prescribed waypoints or a line of interest, live line updates."""

import math

import pytest

from services.messages import cmasi, impact, uxtask
from services.service import SERVICE_TYPES
from services.tasks.escort import (
    EscortTaskService,
    flight_order,
    oriented_line,
    standoff_point,
)
from tests.unit.dynamic_support import (
    air_state,
    errors,
    put_on_task,
    request_options,
    start_dynamic,
)
from tests.unit.tasks_support import air_vehicle, loc, ne

TASK = 31
SUPPORTED = 9
L_PATH = [(0.0, 0.0), (3000.0, 0.0), (3000.0, 2000.0)]  # north, then east


def test_standoff_ahead_and_behind_along_a_path():
    here = (1000.0, 0.0)
    assert standoff_point(L_PATH, here, 0.0, 20.0, 300.0) == pytest.approx((1300.0, 0.0))
    assert standoff_point(L_PATH, here, 0.0, 20.0, -300.0) == pytest.approx((700.0, 0.0))
    # round the corner: 2000 m to it, then 500 m east
    assert standoff_point(L_PATH, here, 0.0, 20.0, 2500.0) == pytest.approx((3000.0, 500.0))
    # past either end: the end itself
    assert standoff_point(L_PATH, here, 0.0, 20.0, 9000.0) == pytest.approx((3000.0, 2000.0))
    assert standoff_point(L_PATH, here, 0.0, 20.0, -2000.0) == pytest.approx((0.0, 0.0))


def test_standoff_starts_from_the_closest_point_on_a_segment_running_the_entity_way():
    # beside the east leg, heading 120°: the north leg does not run its way, the east leg does
    here = (3100.0, 500.0)
    got = standoff_point(L_PATH, here, 120.0, 20.0, 400.0)
    assert got == pytest.approx((3000.0, 900.0))
    # a stopped entity takes the closest segment whatever its heading
    assert standoff_point(L_PATH, (2900.0, -50.0), 180.0, 0.0, 50.0) == pytest.approx((2950.0, 0.0))


def test_flight_order_follows_first_waypoint_and_next_waypoint():
    wps = [
        cmasi.Waypoint(Number=3, NextWaypoint=3, Latitude=3.0),
        cmasi.Waypoint(Number=1, NextWaypoint=2, Latitude=1.0),
        cmasi.Waypoint(Number=2, NextWaypoint=3, Latitude=2.0),
    ]
    mission = cmasi.MissionCommand(WaypointList=wps, FirstWaypoint=1)
    assert [w.Number for w in flight_order(mission)] == [1, 2, 3]
    mission.FirstWaypoint = 2
    assert [w.Number for w in flight_order(mission)] == [2, 3]


def test_line_orientation_follows_the_entity():
    line = [(0.0, 0.0), (1000.0, 0.0), (2000.0, 0.0)]
    assert oriented_line(line, (500.0, 10.0), 0.0, 20.0) == line
    assert oriented_line(line, (500.0, 10.0), 180.0, 20.0) == line[::-1]
    # stopped: reversed past half of its true length (the original counted segments twice)
    assert oriented_line(line, (900.0, 0.0), 0.0, 0.0) == line
    assert oriented_line(line, (1100.0, 0.0), 0.0, 0.0) == line[::-1]


def supported_state(north, east, heading=0.0, speed=20.0):
    return air_state(SUPPORTED, north, east, heading=heading, speed=speed)


def setup(standoff=300.0, route_id=0, prescribed=(), extra=(), state=None):
    task = impact.EscortTask(
        TaskID=TASK,
        SupportedEntityID=SUPPORTED,
        RouteID=route_id,
        PrescribedWaypoints=list(prescribed),
        StandoffDistance=standoff,
    )
    configs = [air_vehicle(1), air_vehicle(2), air_vehicle(SUPPORTED)]
    state = state or supported_state(1000.0, 0.0)
    states = [air_state(1, 0.0, -2000.0), air_state(2, 0.0, 2000.0), state]
    return start_dynamic(EscortTaskService, task, configs, [*states, *extra])


def mission_of(points, vid=SUPPORTED):
    wps = [
        cmasi.Waypoint(Number=k, NextWaypoint=min(k + 1, len(points)), Latitude=0.0)
        for k in range(1, len(points) + 1)
    ]
    for wp, p in zip(wps, points, strict=True):
        where = loc(*p)
        wp.Latitude, wp.Longitude = where.Latitude, where.Longitude
    return cmasi.MissionCommand(VehicleID=vid, WaypointList=wps, FirstWaypoint=1)


def option_points(bus, rec, rid=1):
    tpo = request_options(bus, rec, TASK, (1, 2, SUPPORTED), rid=rid)
    return [ne(o.StartLocation) for o in tpo.Options], tpo


@pytest.mark.parametrize("standoff, expected", [(300.0, (1300.0, 0.0)), (-300.0, (700.0, 0.0))])
def test_options_ahead_or_behind_on_the_supported_entity_mission(standoff, expected):
    bus, svc, _, rec, _ = setup(standoff, extra=[mission_of(L_PATH)])
    points, tpo = option_points(bus, rec)
    assert [o.EligibleEntities for o in tpo.Options] == [[1], [2]]  # never the escorted one
    assert [o.OptionID for o in tpo.Options] == [1, 2]
    for p in points:
        assert math.dist(p, expected) < 1.0
    assert errors(rec) == [] and bus.faults == []


def test_route_follows_a_mission_published_later_and_a_follow_path_command():
    bus, svc, _, rec, _ = setup(500.0)
    bus.publish(mission_of([(0.0, 0.0), (1200.0, 0.0), (1200.0, 3000.0)]))
    bus.run_until_idle()
    points, _ = option_points(bus, rec)
    assert math.dist(points[0], (1200.0, 300.0)) < 1.0
    path = mission_of([(0.0, 0.0), (5000.0, 0.0)])
    follow = cmasi.FollowPathCommand(
        VehicleID=SUPPORTED,
        FirstWaypoint=1,
        WaypointList=[cmasi.PathWaypoint(**_fields(w)) for w in path.WaypointList],
    )
    bus.publish(follow)
    bus.run_until_idle()
    points, _ = option_points(bus, rec, rid=2)
    assert math.dist(points[0], (1500.0, 0.0)) < 1.0


def _fields(wp):
    return {k: getattr(wp, k) for k in ("Number", "NextWaypoint", "Latitude", "Longitude")}


def test_route_from_prescribed_waypoints():
    prescribed = [cmasi.Waypoint(**_fields(w)) for w in mission_of(L_PATH).WaypointList]
    bus, _, _, rec, _ = setup(-400.0, prescribed=prescribed)
    points, _ = option_points(bus, rec)
    assert math.dist(points[0], (600.0, 0.0)) < 1.0


def lines():
    near = impact.LineOfInterest(LineID=3, Line=[loc(0.0, 100.0), loc(4000.0, 100.0)])
    far = impact.LineOfInterest(LineID=4, Line=[loc(0.0, 900.0), loc(4000.0, 900.0)])
    return [near, far]


def test_route_from_the_nearest_line_of_interest_turned_the_entity_way():
    bus, _, _, rec, _ = setup(300.0, extra=lines())
    points, _ = option_points(bus, rec)
    assert math.dist(points[0], (1300.0, 100.0)) < 1.0
    going_south = supported_state(1000.0, 0.0, heading=180.0)
    bus.publish(going_south)
    bus.run_until_idle()
    points, _ = option_points(bus, rec, rid=2)
    assert math.dist(points[0], (700.0, 100.0)) < 1.0  # ahead is south now


def test_named_line_and_its_live_update():
    bus, _, _, rec, _ = setup(300.0, route_id=4, extra=lines())
    points, _ = option_points(bus, rec)
    assert math.dist(points[0], (1300.0, 900.0)) < 1.0
    moved = impact.LineOfInterest(LineID=4, Line=[loc(0.0, -500.0), loc(4000.0, -500.0)])
    bus.publish(moved)
    bus.run_until_idle()
    points, _ = option_points(bus, rec, rid=2)
    assert math.dist(points[0], (1300.0, -500.0)) < 1.0


def test_unknown_named_line_escorts_at_the_entity():
    bus, _, _, rec, _ = setup(300.0, route_id=77)
    points, _ = option_points(bus, rec)
    assert math.dist(points[0], (1000.0, 0.0)) < 0.01
    assert bus.faults == []


def test_only_a_standoff_under_a_tenth_of_a_metre_is_zero():
    # quirk fix: the original's integer abs treats anything under ~1 m as no standoff
    bus, _, _, rec, _ = setup(0.05, extra=[mission_of(L_PATH)])
    points, _ = option_points(bus, rec)
    assert math.dist(points[0], (1000.0, 0.0)) < 0.01
    bus, _, _, rec, _ = setup(0.5, extra=[mission_of(L_PATH)])
    points, _ = option_points(bus, rec)
    assert points[0][0] - 1000.0 == pytest.approx(0.5, abs=0.01)


def test_escort_replans_as_the_supported_entity_moves_on():
    bus, svc, planner, rec, missions = setup(300.0, extra=[mission_of(L_PATH)])
    put_on_task(bus, rec, TASK, 1, 1, (1,))
    bus.clock.set_now(1000)
    bus.publish(air_state(1, 0.0, -2000.0, tasks=[TASK], wp=1))
    bus.run_until_idle()
    bus.clock.set_now(4000)
    bus.publish(supported_state(2000.0, 0.0))
    bus.publish(air_state(1, 0.0, -2000.0, tasks=[TASK], wp=1))
    bus.run_until_idle()
    assert svc.replans == 1
    (mission,) = missions.of(cmasi.MissionCommand)
    assert math.dist(ne(mission.WaypointList[-1]), (2300.0, 0.0)) < 1.0
    assert len(rec.of(uxtask.TaskActive)) == 1 and rec.of(uxtask.TaskComplete) == []
    assert errors(rec) == [] and bus.faults == []


def test_registered_under_both_names():
    assert SERVICE_TYPES["EscortTaskService"] is EscortTaskService
    assert SERVICE_TYPES["afrl.impact.EscortTask"] is EscortTaskService
