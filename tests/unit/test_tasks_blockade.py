"""BlockadeTask: the block point construction (§11 step 2), symmetric abreast offsets (quirk
fixed), options and teams as MultiVehicleWatch, and the block missions sent while on task, one per
50 m of block point movement (quirk fixed)."""

import math

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from services.messages import cmasi, impact, uxtask, vehicles
from services.service import ConfigError
from services.tasks.blockade import BlockadeTaskService, abreast_offset, block_point
from tests.unit.group_tasks_support import errors, ground_vehicle, state
from tests.unit.tasks_support import (
    air_vehicle,
    fly_plan,
    implementation_request,
    loc,
    ne,
    plan_options,
    start_task,
)


def spec_block_point(b, o, standoff, v):
    """§11 step 2 literally, in (x east, y north), the angle β and all: the oracle for
    :func:`block_point` (with the 10 m test moved first, as the service does)."""
    ex, ey = b[0] - o[0], b[1] - o[1]
    size = math.hypot(ex, ey)
    if size <= standoff:
        return o
    th = math.atan2(ey, ex)
    e = size - standoff
    dx, dy = v[0] - o[0], v[1] - o[1]
    vx, vy = dx * math.cos(th) + dy * math.sin(th), -dx * math.sin(th) + dy * math.cos(th)
    if math.hypot(e - vx, vy) < 10:  # first: the one change from the original's order
        f = 1.0
    elif math.hypot(vx, vy) > e:
        f = 0.0
    else:
        delta = abs(math.atan2(vy, vx - e))
        beta = math.pi - 2 * delta
        if abs(beta + math.pi / 2) < 1e-4:
            x = 0.0
        elif abs(math.tan(beta)) > 1e-4:
            x = abs(vy) / math.tan(beta)
        else:
            x = (e - vx) / 2
        f = max(0.0, x + vx) / e
    return o[0] + f * e * ex / size, o[1] + f * e * ey / size


def on_a_boundary(b, o, standoff, v, tol=1e-6):
    """A vehicle exactly 10 m from point e, or exactly e from O: the two constructions round
    differently there, and either answer is right. Or one where the spec's angle β is within
    its 1e-4 rad of −π/2: it then takes x = 0, off by up to |vy|·1e-4 (9 mm for a vehicle
    109 m abeam), which the closed form is not."""
    size = math.hypot(b[0] - o[0], b[1] - o[1])
    if size <= standoff:
        return False
    e = size - standoff
    ux, uy = (b[0] - o[0]) / size, (b[1] - o[1]) / size
    dx, dy = v[0] - o[0], v[1] - o[1]
    along, across = dx * ux + dy * uy, -dx * uy + dy * ux
    beta = math.pi - 2 * abs(math.atan2(across, along - e))
    return (
        abs(math.hypot(e - along, across) - 10) < tol
        or abs(math.hypot(dx, dy) - e) < tol
        or abs(beta + math.pi / 2) < 2e-4
    )


def en(p):
    """(north, east) ↔ (east, north)."""
    return p[1], p[0]


PROTECTED = (0.0, 0.0)  # O, the protected location (north, east)
B = (2000.0, 0.0)  # 2 km north of the protected location (north, east)


def test_block_point_cases():
    # the entity within the standoff of what it threatens: block right there
    assert block_point((150.0, 0.0), PROTECTED, 200.0, (900.0, 900.0)) == PROTECTED
    # a vehicle farther from O than the standoff point e (1800 m): O
    assert block_point(B, PROTECTED, 200.0, (0.0, 1900.0)) == PROTECTED
    # a vehicle off to the side gets the point of the segment it reaches as soon as the entity
    p = block_point(B, PROTECTED, 200.0, (0.0, 900.0))
    assert p[1] == pytest.approx(0.0, abs=1e-9) and 0.0 < p[0] < 1800.0
    assert math.dist(p, (0.0, 900.0)) == pytest.approx(1800.0 - p[0], abs=1e-6)
    assert p[0] == pytest.approx((1800.0**2 - 900.0**2) / 3600.0)  # 675 m
    # a vehicle already at e (within 10 m): e, also just past it (the original: O)
    assert block_point(B, PROTECTED, 200.0, (1795.0, 3.0)) == pytest.approx((1800.0, 0.0))
    assert block_point(B, PROTECTED, 200.0, (1805.0, 0.0)) == pytest.approx((1800.0, 0.0))
    # a vehicle on the path between O and e: halfway between it and e
    assert block_point(B, PROTECTED, 200.0, (600.0, 0.0)) == pytest.approx((1200.0, 0.0))


@settings(max_examples=300, deadline=None)
@given(
    st.tuples(st.floats(-3000, 3000), st.floats(-3000, 3000)),
    st.tuples(st.floats(-3000, 3000), st.floats(-3000, 3000)),
    st.floats(0, 800),
    st.tuples(st.floats(-4000, 4000), st.floats(-4000, 4000)),
)
def test_block_point_is_the_spec_construction(b, o, standoff, v):
    assume(not on_a_boundary(b, o, standoff, v))
    got = block_point(b, o, standoff, v)
    want = en(spec_block_point(en(b), en(o), standoff, en(v)))
    assert got == pytest.approx(want, abs=1e-3)


def test_abreast_offsets_are_symmetric_about_the_path():
    s = 200.0
    assert abreast_offset(s, 5, [5]) == 0.0
    assert abreast_offset(s, 5, []) == 0.0  # itself always counted
    assert [abreast_offset(s, v, [1, 2]) for v in (1, 2)] == [100.0, -100.0]  # not 0, -200
    assert [abreast_offset(s, v, [1, 2, 3]) for v in (1, 2, 3)] == [200.0, 0.0, -200.0]


def blockade(number=2, standoff=200.0, protected=PROTECTED):
    return impact.BlockadeTask(
        TaskID=8,
        BlockedEntityID=9,
        StandoffDistance=standoff,
        NumberVehicles=number,
        ProtectedLocation=None if protected is None else loc(*protected),
    )


def setup(task, configs=None, blocked=B):
    configs = configs or [air_vehicle(1), air_vehicle(2), air_vehicle(3), air_vehicle(9)]
    extra = [state(9, *blocked, heading=180.0)] if blocked is not None else []
    return start_task(BlockadeTaskService, task, configs, extra=extra)


def missions(rec):
    return [m for m in rec.of(cmasi.VehicleActionCommand) if isinstance(m, cmasi.MissionCommand)]


def test_options_and_teams_as_multi_vehicle_watch():
    bus, _, _, rec = setup(blockade(number=2))
    tpo = plan_options(bus, rec, 8, entities=(1, 2, 3, 9))
    assert tpo.Composition == "+(.(p1 p2) .(p11 p3) .(p12 p13))"
    assert sorted(o.EligibleEntities[0] for o in tpo.Options) == [1, 1, 2, 2, 3, 3]  # never 9
    for o in tpo.Options:
        assert ne(o.StartLocation) == pytest.approx(B, abs=0.01)
        assert (o.StartHeading, o.Cost) == (180.0, 0)
    assert errors(rec) == []


def test_no_blocked_entity_state_is_an_error_and_empty_options():
    bus, _, _, rec = setup(blockade(), blocked=None)
    tpo = plan_options(bus, rec, 8, entities=(1, 2))
    assert tpo.Options == [] and any("no EntityState of entity 9" in e for e in errors(rec))


def test_negative_standoff_is_rejected():
    with pytest.raises(ConfigError, match="negative"):
        BlockadeTaskService(task=blockade(standoff=-5.0)).configure()


def on_task(bus, rec, vehicles_=(1, 2), implement=True):
    """Plan, implement and announce the plan of each vehicle (option = its id); without
    ``implement``, a one-waypoint tagged plan stands in for the implementation."""
    plan_options(bus, rec, 8, entities=vehicles_)
    for k, vid in enumerate(vehicles_):
        if implement:
            bus.publish(implementation_request(8, vid, vid, (-3000.0, 0.0), rid=k + 1))
            bus.run_until_idle()
            resp = rec.of(uxtask.TaskImplementationResponse)[-1]
        else:
            wp = cmasi.Waypoint(Number=1, NextWaypoint=1, AssociatedTasks=[8])
            resp = uxtask.TaskImplementationResponse(VehicleID=vid, TaskWaypoints=[wp])
        fly_plan(bus, resp)


def test_block_missions_stand_abreast_symmetrically_and_only_when_the_point_moves():
    bus, _, _, rec = setup(blockade(number=2, standoff=200.0))
    on_task(bus, rec)
    far = (-3000.0, 0.0)  # farther from O than e = 1800 m: both block at O, abreast
    bus.publish(state(1, *far, tasks=[8], alt=700.0))
    bus.run_until_idle()
    bus.publish(state(2, *far, tasks=[8]))
    bus.run_until_idle()
    bus.publish(state(1, *far, tasks=[8], alt=700.0))
    bus.publish(state(2, *far, tasks=[8]))
    bus.publish(state(1, *far, tasks=[8], alt=700.0))
    bus.run_until_idle()
    sent = missions(rec)
    # 1 alone on task: on the path; with 2 there too: 1 at +100 m (east), 2 at −100 m
    assert [(m.VehicleID, *ne(m.WaypointList[0])) for m in sent] == [
        (1, pytest.approx(0.0, abs=0.01), pytest.approx(0.0, abs=0.01)),
        (2, pytest.approx(0.0, abs=0.01), pytest.approx(-100.0, abs=0.01)),
        (1, pytest.approx(0.0, abs=0.01), pytest.approx(100.0, abs=0.01)),
    ]
    assert len({m.CommandID for m in sent}) == 3
    assert [a.EntityID for a in rec.of(uxtask.TaskActive)] == [1, 2]
    m = sent[0]
    wp1, wp2 = m.WaypointList
    assert (m.FirstWaypoint, wp1.Number, wp1.NextWaypoint, wp2.Number, wp2.NextWaypoint) == (
        1,
        1,
        2,
        2,
        2,
    )
    assert wp1.AssociatedTasks == wp2.AssociatedTasks == [8]
    assert (wp1.Altitude, wp1.Speed, wp1.TurnType) == (700.0, 20.0, cmasi.TurnType.TurnShort)
    assert ne(wp2) == pytest.approx(ne(wp1))
    loiter, stare = wp2.VehicleActionList
    assert (loiter.LoiterType, loiter.Radius, loiter.Duration) == (
        cmasi.LoiterType.Circular,
        300.0,
        -1,
    )
    assert loiter.Direction == cmasi.LoiterDirection.CounterClockwise
    assert (loiter.Airspeed, loiter.AssociatedTaskList) == (20.0, [8])
    assert ne(loiter.Location) == pytest.approx(ne(wp1))
    assert isinstance(stare, cmasi.GimbalStareAction) and stare.PayloadID == 101
    assert ne(stare.Starepoint) == pytest.approx(B, abs=0.01)
    assert (stare.Duration, stare.AssociatedTaskList) == (-1, [8])
    assert errors(rec) == [] and bus.faults == []


def test_three_abreast_at_minus_zero_plus_standoff():
    bus, _, _, rec = setup(blockade(number=3, standoff=150.0))
    on_task(bus, rec, (1, 2, 3))
    for _ in range(2):
        for vid in (1, 2, 3):
            bus.publish(state(vid, -3000.0, 0.0, tasks=[8]))
        bus.run_until_idle()
    last = {m.VehicleID: ne(m.WaypointList[0]) for m in missions(rec)}
    assert [last[v][1] for v in (1, 2, 3)] == pytest.approx([150.0, 0.0, -150.0], abs=0.01)
    assert all(p[0] == pytest.approx(0.0, abs=0.01) for p in last.values())


def test_one_mission_per_50_m_of_block_point_movement():
    bus, _, _, rec = setup(blockade(number=1, standoff=0.0), blocked=(1000.0, 0.0))
    on_task(bus, rec, (1,))
    # the vehicle waits at O: its block point is halfway to the entity, which goes 30 m a
    # step, so the point moves 15 m a step: 500, 515, 530, 545, 560 (> 50 m: sent) …
    for k in range(12):
        bus.publish(state(9, 1000.0 + 30.0 * k, 0.0))
        bus.publish(state(1, 0.0, 0.0, tasks=[8]))
        bus.run_until_idle()
    norths = [ne(m.WaypointList[0])[0] for m in missions(rec)]
    assert norths == pytest.approx([500.0, 560.0, 620.0], abs=0.01)


def test_the_vehicle_stays_on_task_when_its_block_mission_is_served_back():
    bus, _, _, rec = setup(blockade(number=1))
    on_task(bus, rec, (1,))
    bus.publish(state(1, -3000.0, 0.0, tasks=[8]))
    bus.run_until_idle()
    (mission,) = missions(rec)
    bus.publish(mission)  # as the WaypointPlanManager re-serves it
    bus.publish(state(1, -2900.0, 0.0, tasks=[8]))
    bus.run_until_idle()
    assert len(rec.of(uxtask.TaskActive)) == 1 and rec.of(uxtask.TaskComplete) == []
    assert missions(rec) == [mission, mission]  # ours, and the one served back: no new one


def test_default_protected_location_is_100_m_west_of_the_entity():
    bus, _, _, rec = setup(blockade(number=1, standoff=0.0, protected=None))
    on_task(bus, rec, (1,))
    bus.publish(state(1, -3000.0, 0.0, tasks=[8]))
    bus.run_until_idle()
    (mission,) = missions(rec)
    assert ne(mission.WaypointList[0]) == pytest.approx((B[0], B[1] - 100.0), abs=0.01)


def test_ground_blocker_hovers_at_its_nominal_speed():
    configs = [ground_vehicle(4, speed=8.0), air_vehicle(9)]
    bus, _, _, rec = setup(blockade(number=1, standoff=0.0), configs=configs)
    on_task(bus, rec, (4,), implement=False)  # no road planner here
    bus.publish(state(4, -3000.0, 0.0, tasks=[8], cls=vehicles.GroundVehicleState))
    bus.run_until_idle()
    (mission,) = missions(rec)
    loiter = mission.WaypointList[1].VehicleActionList[0]
    assert (loiter.LoiterType, loiter.Radius, loiter.Airspeed) == (cmasi.LoiterType.Hover, 0.0, 8.0)
    assert mission.WaypointList[0].Speed == 8.0


def test_a_vehicle_abeam_where_the_spec_rounds_its_angle_gets_the_exact_point():
    """β within 1e-4 rad of −π/2 (found by the property test): the spec takes x = 0 there, the
    closed form is exactly equidistant from the vehicle and point e."""
    b, o, v = (-78.0, 1.0), (0.0, 78.0), (76.0, 0.0)  # (east, north)
    assert on_a_boundary(b, o, 0.0, v)
    p = en(block_point(en(b), en(o), 0.0, en(v)))
    assert math.dist(p, v) == pytest.approx(math.dist(p, b), abs=1e-9)
