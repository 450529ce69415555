"""RendezvousTask: options and compositions, and the detour that makes vehicles arrive together
(unit, and through the real pipeline); the speed trim is in test_tasks_rendezvous_speed."""

import pytest
from shapely.geometry import LineString

from services.assignment.algebra import Atom, Op, parse
from services.geometry.zones import zone_polygon
from services.messages import cmasi, uxtask
from services.service import ConfigError
from services.tasks.rendezvous import RendezvousTask
from tests.unit.rendezvous_support import (
    MEET,
    SPEED,
    TASK,
    air_state,
    aircraft,
    assignment,
    cost,
    errors,
    matrix,
    neighbours,
    pipeline,
    rendezvous_task,
    send_all,
    summary,
    time_to_rendezvous,
)
from tests.unit.tasks_support import (
    FRAME,
    FakePlanner,
    fly_plan,
    implementation_request,
    loc,
    ne,
    plan_options,
    start_task,
    unique_request,
)


def setup(task, vehicles=(1, 2), states=(), options=None, before=()):
    configs = [aircraft(v) for v in vehicles]
    return start_task(RendezvousTask, task, configs, extra=states, options=options, before=before)


def warnings(rec):
    return [
        s.Info[0].Value
        for s in rec.of(cmasi.ServiceStatus)
        if s.StatusType == cmasi.ServiceStatusType.Warning
    ]


def alternatives(text):
    node = parse(text)
    return [[a.key for a in alt.children] for alt in node.children]


# -- options and compositions ------------------------------------------------------------------
def test_one_option_per_vehicle_and_its_state_in_sequence():
    bus, svc, _, rec = setup(rendezvous_task(MEET, entities=[1, 2]))
    tpo = plan_options(bus, rec, TASK)
    assert [(o.OptionID, o.EligibleEntities, o.Cost) for o in tpo.Options] == [
        (10, [1], 0),
        (11, [2], 0),
    ]
    for o, point in zip(tpo.Options, MEET, strict=True):
        assert ne(o.StartLocation) == pytest.approx(point, abs=1e-3)
        assert o.EndLocation == o.StartLocation and o.StartHeading == o.EndHeading == 0.0
        assert o.StartLocation.Altitude == 500.0
    assert tpo.Composition == ".( p10 p11 ) "
    assert parse(tpo.Composition) == Op(".", (Atom(10, 3), Atom(11, 7)))
    assert errors(rec) == [] and bus.faults == []


def test_states_for_any_vehicle_give_permutations_times_vehicle_subsets():
    bus, _, _, rec = setup(rendezvous_task(MEET, participants=2), vehicles=(1, 2, 3))
    tpo = plan_options(bus, rec, TASK, entities=(1, 2, 3))
    # vehicle 1: p10 (state 0), p11 (state 1); vehicle 2: p12, p13; vehicle 3: p14, p15; an
    # option used again is offered again: p16 = p10, p17 = p15, p18 = p12, p19 = p11, ...
    assert [o.EligibleEntities for o in tpo.Options[:6]] == [[1], [1], [2], [2], [3], [3]]
    assert tpo.Composition == (
        "+( .( p10 p13 ) .( p16 p15 ) .( p12 p17 ) .( p11 p18 ) .( p19 p14 ) .( p20 p21 ) ) "
    )
    same = {16: 10, 17: 15, 18: 12, 19: 11, 20: 13, 21: 14}
    options = {o.OptionID: o for o in tpo.Options}
    assert sorted(options) == list(range(10, 22))
    for copy_id, original in same.items():
        a, b = options[copy_id], options[original]
        assert (a.EligibleEntities, a.StartLocation) == (b.EligibleEntities, b.StartLocation)
    vehicle = {k: o.EligibleEntities[0] for k, o in options.items()}
    state = {k: ne(o.StartLocation) for k, o in options.items()}
    alts = alternatives(tpo.Composition)
    for alt in alts:  # two vehicles, the two states, every time
        assert len({vehicle[k] for k in alt}) == 2
        assert sorted(state[k] for k in alt) == [pytest.approx(p, abs=1e-3) for p in MEET]
    pairs = [tuple((vehicle[k], state[k][1]) for k in alt) for alt in alts]
    assert len(set(pairs)) == 6  # every (vehicles, states) pairing once


def test_at_most_64_alternatives():
    points = [(3000.0, 200.0 * k) for k in range(4)]
    bus, _, _, rec = setup(rendezvous_task(points), vehicles=(1, 2, 3, 4, 5))
    tpo = plan_options(bus, rec, TASK, entities=(1, 2, 3, 4, 5))
    alts = alternatives(tpo.Composition)
    assert len(alts) == 64  # of 4! × C(5, 4) = 120
    # only the options the composition uses are offered, each once
    assert sorted(k for alt in alts for k in alt) == [o.OptionID for o in tpo.Options]


def test_a_vehicle_without_a_state_of_its_own_is_no_candidate():
    bus, _, _, rec = setup(rendezvous_task(MEET, entities=[1, 2]), vehicles=(1, 2, 3))
    tpo = plan_options(bus, rec, TASK, entities=(1, 2, 3))
    assert [o.EligibleEntities for o in tpo.Options] == [[1], [2]]
    assert tpo.Composition == ".( p10 p11 ) "


@pytest.mark.parametrize(
    ("entities", "participants", "why"),
    [
        ([1, 0], 2, "different numbers"),  # vehicle 1: 2 options, vehicle 2: 1
        ([1, 2], 3, "NumberOfParticipants 3"),  # sizes 1 with K ≠ N: the original crashes
        ([0, 0], 3, "NumberOfParticipants 3"),  # K states wanted, 2 given
        ([1, 2], 0, "NumberOfParticipants 0"),
    ],
)
def test_inconsistent_options_are_an_error_and_no_options(entities, participants, why):
    task = rendezvous_task(MEET, entities=entities, participants=participants)
    bus, _, _, rec = setup(task)
    tpo = plan_options(bus, rec, TASK)
    assert tpo.Options == [] and tpo.Composition == ""
    assert any(why in e for e in errors(rec))
    assert bus.faults == []


def test_a_task_without_states_is_rejected_at_configuration():
    svc = RendezvousTask(task=uxtask.RendezvousTask(TaskID=3, NumberOfParticipants=1))
    with pytest.raises(ConfigError, match="no RendezvousStates"):
        svc.configure()


def test_states_at_sea_level_fly_at_the_nominal_altitude_with_one_warning():
    """RendezvousTask_100.xml puts its states at 0 m MSL: an aircraft must not go there."""
    bus, _, _, rec = setup(rendezvous_task(MEET, entities=[1, 2], altitude=0.0))
    tpo = plan_options(bus, rec, TASK)
    assert [o.StartLocation.Altitude for o in tpo.Options] == [500.0, 500.0]
    assert [o.EndLocation.AltitudeType for o in tpo.Options] == [cmasi.AltitudeType.MSL] * 2
    assert len([w for w in warnings(rec) if "altitude" in w]) == 1
    bus.publish(implementation_request(TASK, 10, 1, (0.0, 0.0)))
    bus.run_until_idle()
    resp = rec.of(uxtask.TaskImplementationResponse)[-1]
    assert {w.Altitude for w in resp.TaskWaypoints} == {500.0}


def test_a_new_request_while_on_task_still_gets_options():
    """§1.3 restart quirk: the original publishes nothing for a vehicle active on the task."""
    bus, _, _, rec = setup(rendezvous_task(MEET, entities=[1, 2]))
    plan_options(bus, rec, TASK)
    bus.publish(implementation_request(TASK, 10, 1, (0.0, 0.0)))
    bus.run_until_idle()
    fly_plan(bus, rec.of(uxtask.TaskImplementationResponse)[-1])
    bus.publish(air_state(1, 100.0, 0.0, tasks=[TASK], wp=2))
    bus.run_until_idle()
    assert rec.of(uxtask.TaskActive)
    bus.publish(unique_request(2, [TASK], [1, 2]))
    bus.run_until_idle()
    latest = rec.of(uxtask.TaskPlanOptions)[-1]
    assert latest.CorrespondingAutomationRequestID == 2 and len(latest.Options) == 2


# -- implementation: arriving together -----------------------------------------------------------
NEAR, FAR = (0.0, 0.0), (-5000.0, 200.0)  # 3 km and 8 km from their states


def planned_pair(prefer=None, states=None):
    """Vehicles 1 (3 km out) and 2 (8 km out) assigned by hand, as the pipeline would."""
    options = {"PreferSpeedOnly": prefer} if prefer is not None else None
    states = states or [air_state(1, *NEAR), air_state(2, *FAR)]
    bus, svc, planner, rec = setup(rendezvous_task(MEET, entities=[1, 2]), states=states,
                                   options=options)  # fmt: skip
    plan_options(bus, rec, TASK)
    bus.publish(matrix(cost(1, 10, 150000), cost(2, 11, 400000)))
    bus.publish(summary(assignment(1, 10, 150000), assignment(2, 11, 400000)))
    bus.run_until_idle()
    return bus, svc, planner, rec


def implement(bus, rec, vid, rid, start, others=()):
    req = implementation_request(TASK, 9 + vid, vid, start, rid=rid, first_wp=1)
    req.NeighborLocations = neighbours(*others)
    bus.publish(req)
    bus.run_until_idle()
    return rec.of(uxtask.TaskImplementationResponse)[-1]


def test_the_nearer_vehicle_implemented_first_waits_with_a_detour():
    bus, svc, planner, rec = planned_pair()
    near = implement(bus, rec, 1, 1, NEAR, others=[(2, *FAR)])
    # the far vehicle's transition was routed ahead, then the near one's
    assert [(r.VehicleID, r.IsCostOnlyRequest) for r in planner.requests[-2:]] == [
        (2, False),
        (1, False),
    ]
    assert time_to_rendezvous(near.TaskWaypoints) == pytest.approx(400.0, abs=0.01)
    far = implement(bus, rec, 2, 2, FAR)
    assert len(far.TaskWaypoints) == 3  # straight there: it is the latest
    assert time_to_rendezvous(far.TaskWaypoints) == pytest.approx(400.0, abs=0.01)
    assert near.FinalTime == pytest.approx(far.FinalTime, abs=20)  # the detour counts
    wps = near.TaskWaypoints
    assert [w.Number for w in wps] == list(range(1, len(wps) + 1))
    assert [w.NextWaypoint for w in wps] == [w.Number for w in wps[1:]] + [len(wps)]
    assert [w.AssociatedTasks for w in wps] == [[TASK]] * (len(wps) - 1) + [[]]
    assert ne(wps[-2]) == pytest.approx(MEET[0], abs=0.01)  # arrival, then its terminal copy
    assert all(w.Speed == SPEED and w.SpeedType == cmasi.SpeedType.Airspeed for w in wps)
    assert errors(rec) == [] and warnings(rec) == [] and bus.faults == []


def test_the_farther_vehicle_implemented_first_makes_the_nearer_one_wait():
    bus, _, _, rec = planned_pair()
    far = implement(bus, rec, 2, 1, FAR, others=[(1, *NEAR)])
    near = implement(bus, rec, 1, 2, NEAR)
    assert len(far.TaskWaypoints) == 3
    assert time_to_rendezvous(near.TaskWaypoints) == pytest.approx(
        time_to_rendezvous(far.TaskWaypoints), abs=0.01
    )


def test_a_participant_with_a_task_still_to_implement_is_timed_from_the_cost_matrix():
    """Vehicle 2 first flies task 99 (option 1, done after 100 s), then 300 s to its state."""
    bus, svc, planner, rec = setup(
        rendezvous_task(MEET, entities=[1, 2]),
        states=[air_state(1, *NEAR, time=5000), air_state(2, *FAR, time=5000)],
    )
    plan_options(bus, rec, TASK)
    bus.publish(matrix(cost(1, 10, 150000), cost(2, 11, 300000, from_task=99, from_option=1)))
    bus.publish(
        summary(
            assignment(1, 10, 150000),
            assignment(2, 1, 100000, task=99),
            assignment(2, 11, 400000),
        )
    )
    bus.run_until_idle()
    near = implement(bus, rec, 1, 1, NEAR, others=[(2, *FAR)])
    assert [r.VehicleID for r in planner.requests[-1:]] == [1]  # nothing to route ahead
    # 5 s (state time) + 100 s (task 99) + 300 s, the near vehicle starting at 0 s
    assert time_to_rendezvous(near.TaskWaypoints) == pytest.approx(405.0, abs=0.01)


def test_without_the_assignment_messages_the_route_is_left_as_planned():
    bus, _, _, rec = setup(rendezvous_task(MEET, entities=[1, 2]))
    plan_options(bus, rec, TASK)
    near = implement(bus, rec, 1, 1, NEAR)
    assert len(near.TaskWaypoints) == 3
    assert any("arrival not synchronised" in w for w in warnings(rec))
    assert errors(rec) == []


def test_a_vehicle_already_at_its_state_still_gets_a_route_and_a_terminal_copy():
    class NoWaypoints(FakePlanner):
        def _plan(self, req):
            super()._plan(req)  # answers, then the answer loses its waypoints
            req_answer = self.bus._queue[-1].msg
            for plan in req_answer.RouteResponses:
                plan.Waypoints = []

    bus, svc, _, rec = setup(
        rendezvous_task(MEET, entities=[1, 2]), before=[lambda ctx: NoWaypoints(ctx)]
    )
    plan_options(bus, rec, TASK)
    resp = implement(bus, rec, 1, 1, (2900.0, 0.0))
    wps = resp.TaskWaypoints
    assert [w.Number for w in wps] == [1, 2, 3]
    assert ne(wps[0]) == pytest.approx((2900.0, 0.0), abs=0.01)  # from the planned start
    assert ne(wps[1]) == pytest.approx(MEET[0], abs=0.01)
    assert [w.AssociatedTasks for w in wps] == [[TASK], [TASK], []]
    assert wps[-1].NextWaypoint == 3


def test_prefer_speed_only_skips_a_detour_that_slowing_down_absorbs():
    near_far = [air_state(1, *NEAR), air_state(2, -600.0, 200.0)]  # 30 s apart
    for prefer, detour in (("TRUE", False), ("false", True), (None, True)):
        bus, _, _, rec = planned_pair(prefer, states=near_far)
        near = implement(bus, rec, 1, 1, NEAR, others=[(2, -600.0, 200.0)])
        # 3000 m at 15 m/s instead of 20 m/s takes 50 s longer: enough for 30 s
        assert (len(near.TaskWaypoints) > 3) == detour, prefer
    bus, _, _, rec = planned_pair("true")  # 250 s late: slowing cannot absorb that
    assert len(implement(bus, rec, 1, 1, NEAR, others=[(2, *FAR)]).TaskWaypoints) > 3


def test_the_request_is_forgotten_with_its_response():
    bus, svc, _, rec = planned_pair()
    near = implement(bus, rec, 1, 1, NEAR, others=[(2, *FAR)])
    assert 1 in svc.meetings
    fly_plan(bus, near)
    assert svc.meetings == {}


# -- through the real pipeline --------------------------------------------------------------------
def hill():
    corners = [(-2600.0, 0.0), (-2600.0, 600.0), (-2200.0, 600.0), (-2200.0, 0.0)]
    return cmasi.KeepOutZone(
        ZoneID=5, Boundary=cmasi.Polygon(BoundaryPoints=[loc(n, e) for n, e in corners])
    )


@pytest.mark.parametrize("far_id", [1, 2])
def test_pipeline_vehicles_3_and_8_km_out_arrive_together(far_id):
    near_id = 3 - far_id
    bus, rec = pipeline(uxtask.TaskPlanOptions, uxtask.UniqueAutomationResponse)
    starts = {near_id: (0.0, 0.0), far_id: (-5000.0, 200.0)}
    points = {near_id: MEET[0], far_id: MEET[1]}
    task = rendezvous_task([points[1], points[2]], entities=[1, 2])
    send_all(
        bus,
        [
            aircraft(1),
            aircraft(2),
            air_state(1, *starts[1], heading=90.0),
            air_state(2, *starts[2], heading=90.0),
            hill(),  # in the far vehicle's straight way
            cmasi.OperatingRegion(ID=100, KeepOutAreas=[5]),
            task,
            cmasi.AutomationRequest(EntityList=[1, 2], TaskList=[TASK], OperatingRegion=100),
        ],
    )
    assert errors(rec) == [] and bus.faults == []
    (tpo,) = rec.of(uxtask.TaskPlanOptions)
    assert parse(tpo.Composition).kind == "."
    (response,) = rec.of(uxtask.UniqueAutomationResponse)
    missions = {m.VehicleID: m for m in response.OriginalResponse.MissionCommandList}
    assert sorted(missions) == [1, 2]
    times = {v: time_to_rendezvous(m.WaypointList, start=starts[v]) for v, m in missions.items()}
    assert times[near_id] == pytest.approx(times[far_id], abs=2.0)
    assert times[far_id] > 400.0  # around the hill
    assert len(missions[near_id].WaypointList) > len(missions[far_id].WaypointList) + 10
    keep_out = zone_polygon(hill(), FRAME)
    for v, m in missions.items():
        wps = m.WaypointList
        assert ne([w for w in wps if TASK in w.AssociatedTasks][-1]) == pytest.approx(
            points[v], abs=0.01
        )
        assert wps[-1].NextWaypoint == wps[-1].Number and wps[-1].AssociatedTasks == []
        line = LineString([(e, n) for n, e in (ne(w) for w in wps)])
        assert not line.intersects(keep_out)


def test_pipeline_assigns_two_of_three_vehicles_to_the_two_states():
    bus, rec = pipeline(uxtask.TaskAssignmentSummary, uxtask.UniqueAutomationResponse)
    starts = {1: (0.0, 0.0), 2: (-5000.0, 200.0), 3: (-9000.0, 0.0)}
    send_all(
        bus,
        [
            *[aircraft(v) for v in starts],
            *[air_state(v, n, e) for v, (n, e) in starts.items()],
            rendezvous_task(MEET, participants=2),
            cmasi.AutomationRequest(EntityList=[1, 2, 3], TaskList=[TASK]),
        ],
    )
    assert errors(rec) == [] and bus.faults == []
    (s,) = rec.of(uxtask.TaskAssignmentSummary)
    assert len({a.AssignedVehicle for a in s.TaskList}) == 2
    (response,) = rec.of(uxtask.UniqueAutomationResponse)
    missions = response.OriginalResponse.MissionCommandList
    ends = sorted(
        ne([w for w in m.WaypointList if TASK in w.AssociatedTasks][-1]) for m in missions
    )
    assert ends == [pytest.approx(p, abs=0.01) for p in MEET]
    times = [time_to_rendezvous(m.WaypointList, start=starts[m.VehicleID]) for m in missions]
    assert times[0] == pytest.approx(times[1], abs=2.0)


def test_pipeline_a_participant_flying_another_task_first_still_arrives_together():
    bus, rec = pipeline(uxtask.TaskAssignmentSummary, uxtask.UniqueAutomationResponse)
    starts = {1: (0.0, 0.0), 2: (-3000.0, 200.0)}
    send_all(
        bus,
        [
            aircraft(1),
            aircraft(2),
            *[air_state(v, n, e) for v, (n, e) in starts.items()],
            cmasi.MustFlyTask(TaskID=7, Position=loc(-2000.0, 3000.0, 500.0), EligibleEntities=[2]),
            rendezvous_task(MEET, entities=[1, 2]),
            cmasi.AutomationRequest(
                EntityList=[1, 2], TaskList=[7, TASK], TaskRelationships=f".( p7 p{TASK} )"
            ),
        ],
    )
    assert errors(rec) == [] and bus.faults == []
    (s,) = rec.of(uxtask.TaskAssignmentSummary)
    assert [(a.TaskID, a.AssignedVehicle) for a in s.TaskList] == [(7, 2), (TASK, 1), (TASK, 2)]
    (response,) = rec.of(uxtask.UniqueAutomationResponse)
    missions = {m.VehicleID: m for m in response.OriginalResponse.MissionCommandList}
    times = {v: time_to_rendezvous(m.WaypointList, start=starts[v]) for v, m in missions.items()}
    assert times[1] == pytest.approx(times[2], abs=2.0)
    assert times[2] > 3000.0 / SPEED + 100.0  # the detour by the must-fly point
