"""ImpactLineSearchTask: LOI resolution, 10° default view on the right side, nominal altitude as
the height, 50 m simplification, forward/reverse options, keep-outs, implementation, stares."""

import math

import pytest

from services.messages import cmasi, impact, uxnative, uxtask
from services.tasks.impact_line_search import ImpactLineSearchTaskService
from tests.unit.impact_support import errors
from tests.unit.tasks_support import (
    Recorder,
    air_vehicle,
    camera_payloads,
    fly_plan,
    implementation_request,
    loc,
    ne,
    start_task,
    vehicle_state,
)
from tests.unit.tasks_support import plan_options as request_options

D = 500.0 / math.tan(math.radians(60.0))  # 288.7 m from the line, from 500 m (not 500 − 100)
SIDE = D * math.sin(math.radians(10.0))  # 50.1 m to the left of the travel direction
BACK = D * math.cos(math.radians(10.0))  # 284.3 m behind


def loi(points=((1000.0, 0.0, 100.0), (1000.0, 2000.0, 300.0)), lid=8):
    return impact.LineOfInterest(LineID=lid, Line=[loc(n, e, a) for n, e, a in points])


def line_task(wedges=(), line_id=8):
    return impact.ImpactLineSearchTask(TaskID=3, LineID=line_id, ViewAngleList=list(wedges))


def setup(task, configs=None, extra=None, options=None):
    configs = configs or (air_vehicle(1), air_vehicle(2, speed=30.0))
    extra = (loi(),) if extra is None else extra
    return start_task(ImpactLineSearchTaskService, task, configs, extra, options)


def plan_options(bus, rec, entities=(1, 2), region=0):
    return request_options(bus, rec, 3, entities, region)


def test_forward_and_reverse_options_with_the_10_degree_view():
    bus, svc, _, rec = setup(line_task())
    tpo = plan_options(bus, rec)
    assert [o.OptionID for o in tpo.Options] == [10, 11, 12, 13]
    assert tpo.Composition == "+(+(p10 p11) +(p12 p13))"
    fwd, rev, fwd30, rev30 = tpo.Options
    assert fwd.EligibleEntities == [1] and fwd30.EligibleEntities == [2]
    # flying east, the camera looks 10° right: the vehicle is left (north) and behind
    assert ne(fwd.StartLocation) == pytest.approx((1000.0 + SIDE, -BACK), abs=0.01)
    assert ne(fwd.EndLocation) == pytest.approx((1000.0 + SIDE, 2000.0 - BACK), abs=0.01)
    # flying west, left is south
    assert ne(rev.StartLocation) == pytest.approx((1000.0 - SIDE, 2000.0 + BACK), abs=0.01)
    assert (fwd.StartHeading, fwd.EndHeading) == (90.0, 90.0)  # a 2-point plan ends at 90°
    assert (rev.StartHeading, rev.EndHeading) == (270.0, 270.0)
    assert fwd.Cost == pytest.approx(100000, abs=2)  # 2 km at 20 m/s
    assert rev30.Cost == pytest.approx(66666, abs=2)
    assert errors(rec) == [] and bus.faults == []


def test_the_line_keeps_one_point_per_50_m():
    # a gentle 1.02 km arc of 41 points: 20 remain (CMASI would keep 5)
    arc = [
        (5000.0 * math.cos(k * 0.0051) - 4000.0, 5000.0 * math.sin(k * 0.0051), 0.0)
        for k in range(41)
    ]
    bus, _, planner, rec = setup(line_task(), (air_vehicle(1),), extra=(loi(arc),))
    tpo = plan_options(bus, rec, entities=(1,))
    assert len(tpo.Options) == 2
    bus.publish(implementation_request(3, 10, 1, (0.0, 0.0), 0.0))
    bus.run_until_idle()
    legs = planner.requests[-1].RouteRequests
    assert len(legs) == 19 + 1  # 20 points → 19 on-task legs, plus the transition


def test_wedges_and_one_direction():
    wedges = [cmasi.Wedge(AzimuthCenterline=90.0, VerticalCenterline=-45.0, AzimuthExtent=22.5)]
    bus, _, _, rec = setup(
        line_task(wedges), (air_vehicle(1),), options={"LineSearchOneDirection": ""}
    )
    tpo = plan_options(bus, rec, entities=(1,))
    assert [o.OptionID for o in tpo.Options] == [10, 11]  # azimuths 78.75° and 101.25°
    assert tpo.Composition == "+(p10 p11)"
    d = 500.0  # 45° down from 500 m
    side = d * math.sin(math.radians(78.75))
    assert ne(tpo.Options[0].StartLocation)[0] == pytest.approx(1000.0 + side, abs=0.01)


def test_unknown_or_degenerate_line_of_interest_is_an_error_and_no_options():
    bus, _, _, rec = setup(line_task(line_id=77))
    assert any("LineOfInterest 77" in e for e in errors(rec))
    tpo = plan_options(bus, rec)
    assert tpo.Options == [] and tpo.Composition == ""
    bus, _, _, rec = setup(line_task(), extra=(loi(((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))),))
    assert any("1 distinct point" in e for e in errors(rec))
    assert plan_options(bus, rec).Options == []
    assert bus.faults == []


def test_offset_in_a_keep_out_on_one_side_drops_both_directions():
    # a strip along the north side of the line, where the forward offset lies
    strip = cmasi.KeepOutZone(
        ZoneID=2,
        Boundary=cmasi.Rectangle(CenterPoint=loc(1060.0, 1000.0), Width=4000.0, Height=80.0),
    )
    region = cmasi.OperatingRegion(ID=4, KeepOutAreas=[2])
    bus, _, _, rec = setup(line_task(), (air_vehicle(1),), extra=(loi(), strip, region))
    tpo = plan_options(bus, rec, entities=(1,), region=4)
    assert tpo.Options == []  # the forward side lies in the strip; the reverse alone is not kept
    assert any(
        "keep-out" in s.Info[0].Value
        for s in rec.of(cmasi.ServiceStatus)
        if s.StatusType == cmasi.ServiceStatusType.Warning
    )
    bus, _, _, rec = setup(line_task(), (air_vehicle(1),), extra=(loi(), strip))
    assert len(plan_options(bus, rec, entities=(1,)).Options) == 2  # region 0: no zones


def two_gimbals():
    extra = cmasi.GimbalConfiguration(PayloadID=102, ContainedPayloadList=[])
    return camera_payloads() + [extra]


def test_implementation_tags_the_line_not_the_transition_and_the_camera_follows_the_line():
    configs = (air_vehicle(1, payloads=two_gimbals()), air_vehicle(2, payloads=two_gimbals()))
    bus, svc, planner, rec = setup(line_task(), configs)
    videos = bus.add(Recorder(svc.context, uxnative.VideoRecord))
    tpo = plan_options(bus, rec)
    assert [o.EligibleEntities for o in tpo.Options] == [[1, 2], [1, 2]]
    bus.publish(implementation_request(3, 10, 1, (0.0, 0.0), 90.0, first_wp=1))
    bus.publish(implementation_request(3, 11, 2, (0.0, 3000.0), 270.0, first_wp=1, rid=2))
    bus.run_until_idle()
    resp1, resp2 = rec.of(uxtask.TaskImplementationResponse)
    assert [c.RouteID for c in planner.requests[-2].RouteRequests] == [2, 1]
    wps = resp1.TaskWaypoints
    assert [w.Number for w in wps] == [1, 2, 3, 4]
    assert [w.AssociatedTasks for w in wps] == [[], [3], [3], []]
    assert ne(wps[2]) == pytest.approx((1000.0 + SIDE, 2000.0 - BACK), abs=0.01)
    fly_plan(bus, resp1)
    # a quarter along its (forward) path, vehicle 1 looks a quarter along the line, although
    # vehicle 2 was given the reverse option after it
    bus.publish(vehicle_state(1, 1000.0 + SIDE, 500.0 - BACK, tasks=[3], wp=2))
    bus.publish(vehicle_state(1, 1000.0 + SIDE, 520.0 - BACK, tasks=[3], wp=3))  # 20 m: no update
    bus.publish(vehicle_state(1, 1000.0 + SIDE, 1000.0 - BACK, tasks=[3], wp=3))
    bus.publish(vehicle_state(1, 1000.0 + SIDE, 1800.0, tasks=[], wp=4))
    bus.run_until_idle()
    cmds = rec.of(cmasi.VehicleActionCommand)
    stares = [c.VehicleActionList[0] for c in cmds]
    assert [ne(s.Starepoint) for s in stares] == [
        pytest.approx((1000.0, 500.0), abs=0.01),
        pytest.approx((1000.0, 1000.0), abs=0.01),
    ]
    assert [s.Starepoint.Altitude for s in stares] == [pytest.approx(150.0), pytest.approx(200.0)]
    assert all(s.PayloadID == 101 and s.AssociatedTaskList == [3] for s in stares)  # first gimbal
    assert all(c.VehicleID == 1 for c in cmds)
    assert videos.got == [uxnative.VideoRecord(Record=True)]
    assert [m.TaskID for m in rec.of(uxtask.TaskActive)] == [3]
    assert [m.EntitiesInvolved for m in rec.of(uxtask.TaskComplete)] == [[1]]
    assert errors(rec) == [] and bus.faults == []
