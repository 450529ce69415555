"""LineSearchTask: offset line options (forward/reverse), composition, keep-outs, implementation."""

import pytest

from services.messages import cmasi, uxtask
from services.service import ConfigError
from services.tasks.line_search import CmasiLineSearchTaskService, offset_line, simplify
from tests.unit.tasks_support import (
    air_vehicle,
    fly_plan,
    implementation_request,
    loc,
    ne,
    start_task,
    vehicle_state,
)
from tests.unit.tasks_support import plan_options as request_options

D = 500.0 / 3**0.5  # 60° down from 500 m: 288.7 m from the line
S = D * 0.5**0.5  # 45° off the travel direction: 204.1 m to the side and behind


def line_task(points=((1000.0, 0.0), (1000.0, 2000.0)), wedges=()):
    return cmasi.LineSearchTask(
        TaskID=3, PointList=[loc(*p) for p in points], ViewAngleList=list(wedges)
    )


def setup(task, configs=None, extra=(), options=None):
    configs = configs or (air_vehicle(1), air_vehicle(2, speed=30.0))
    return start_task(CmasiLineSearchTaskService, task, configs, extra, options)


def plan_options(bus, rec, entities=(1, 2), region=0):
    return request_options(bus, rec, 3, entities, region)


def test_offset_puts_the_vehicle_behind_and_left_of_a_45_degree_look():
    path = offset_line([(1000.0, 0.0), (1000.0, 2000.0)], 45.0, -60.0, 500.0)
    assert path == [
        pytest.approx((1000.0 + S, -S)),
        pytest.approx((1000.0 + S, 2000.0 - S)),
    ]
    assert offset_line([(0.0, 0.0), (0.0, 10.0)], 45.0, -90.0, 500.0) == [(0.0, 0.0), (0.0, 10.0)]


def test_simplify_drops_collinear_and_excess_points():
    assert simplify([(0.0, 0.0), (0.0, 100.0), (0.0, 300.0)]) == [(0.0, 0.0), (0.0, 300.0)]
    zigzag = [(float(k % 2), 50.0 * k) for k in range(21)]  # 1 km, 21 points
    assert len(simplify(zigzag)) == 5


def test_forward_and_reverse_options_per_group():
    bus, _, _, rec = setup(line_task())
    tpo = plan_options(bus, rec)
    assert [o.OptionID for o in tpo.Options] == [10, 11, 12, 13]
    assert tpo.Composition == "+(+(p10 p11) +(p12 p13))"
    fwd, rev, fwd30, _ = tpo.Options
    assert fwd.EligibleEntities == [1] and fwd30.EligibleEntities == [2]
    assert (fwd.StartHeading, fwd.EndHeading, rev.StartHeading) == (90.0, 90.0, 270.0)
    assert ne(fwd.StartLocation) == pytest.approx((1000.0 + S, -S), abs=0.01)
    assert ne(rev.StartLocation) == pytest.approx((1000.0 - S, 2000.0 + S), abs=0.01)
    assert fwd.Cost == pytest.approx(100000, abs=2)  # 2 km at 20 m/s
    assert fwd30.Cost == pytest.approx(66666, abs=2)
    assert bus.faults == []


def test_one_direction_option_and_wedges():
    wedges = [cmasi.Wedge(AzimuthCenterline=90.0, VerticalCenterline=-45.0, AzimuthExtent=22.5)]
    bus, _, _, rec = setup(
        line_task(wedges=wedges), (air_vehicle(1),), options={"LineSearchOneDirection": ""}
    )
    tpo = plan_options(bus, rec, entities=(1,))
    assert len(tpo.Options) == 2  # azimuths 78.75° and 101.25°, forward only
    assert tpo.Composition == "+(p10 p11)"


def test_sensorless_vehicle_is_not_eligible_and_short_lines_are_rejected():
    bus, _, _, rec = setup(line_task(), (air_vehicle(1), air_vehicle(2, speed=30.0, payloads=[])))
    tpo = plan_options(bus, rec)
    assert {tuple(o.EligibleEntities) for o in tpo.Options} == {(1,)}
    with pytest.raises(ConfigError, match="1 distinct point"):
        CmasiLineSearchTaskService(task=line_task(((0.0, 0.0), (0.0, 0.0)))).configure()


def test_offset_points_inside_keep_out_are_dropped():
    points = [(1000.0, 0.0), (1000.0, 1000.0), (1000.0, 2000.0)]
    zone = cmasi.KeepOutZone(
        ZoneID=1, Boundary=cmasi.Circle(CenterPoint=loc(1200.0, -200.0), Radius=50)
    )
    region = cmasi.OperatingRegion(ID=4, KeepOutAreas=[1])
    bus, _, _, rec = setup(line_task(points), (air_vehicle(1),), extra=(zone, region))
    tpo = plan_options(bus, rec, entities=(1,), region=4)
    fwd = tpo.Options[0]
    assert ne(fwd.StartLocation)[1] > 0.0  # the first offset point is in the zone: skipped
    assert bus.faults == []


def test_implementation_tags_the_line_and_not_the_transition_then_completes():
    bus, svc, planner, rec = setup(line_task(), (air_vehicle(1),))
    plan_options(bus, rec, entities=(1,))
    bus.publish(implementation_request(3, 10, 1, (0.0, 0.0), 90.0, first_wp=1, start_time=0))
    bus.run_until_idle()
    (resp,) = rec.of(uxtask.TaskImplementationResponse)
    assert [c.RouteID for c in planner.requests[-1].RouteRequests] == [2, 1]
    wps = resp.TaskWaypoints
    assert [w.Number for w in wps] == [1, 2, 3, 4]
    assert [w.AssociatedTasks for w in wps] == [[], [3], [3], []]
    assert ne(wps[2]) == pytest.approx((1000.0 + S, 2000.0 - S), abs=0.01)
    fly_plan(bus, resp)
    bus.publish(vehicle_state(1, 1000.0 + S, 0.0, tasks=[3], wp=2))
    bus.publish(vehicle_state(1, 1000.0 + S, 20.0, tasks=[3], wp=3))  # stare point moved 20 m
    bus.publish(vehicle_state(1, 1000.0 + S, 900.0, tasks=[3], wp=3))
    bus.publish(vehicle_state(1, 1000.0 + S, 1800.0, tasks=[], wp=4))
    bus.run_until_idle()
    stares = [c.VehicleActionList[0].Starepoint for c in rec.of(cmasi.VehicleActionCommand)]
    assert [ne(p) for p in stares] == [
        pytest.approx((1000.0, 0.0), abs=0.01),
        pytest.approx((1000.0, 900.0), abs=0.01),
    ]
    assert [m.TaskID for m in rec.of(uxtask.TaskComplete)] == [3]
    assert bus.faults == []
