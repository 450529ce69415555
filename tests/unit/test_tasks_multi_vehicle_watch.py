"""MultiVehicleWatchTask: options at the watched entity, NumberVehicles teams (quirk fixed), the
watched entity never a watcher (quirk fixed), base implementation, loiter commands per 50 m of
target movement (quirk fixed), and a whole pipeline run assigning exactly N vehicles."""

import math

import pytest

from services.assignment.algebra import TaskComposition, atoms, mission_formula, parse
from services.geometry.move_out import r25
from services.messages import cmasi, impact, uxtask
from services.tasks.multi_vehicle_watch import (
    MultiVehicleWatchTaskService,
    team_option_ids,
    teams,
)
from tests.unit.group_tasks_support import errors, pipeline, plan_through, state
from tests.unit.tasks_support import (
    air_vehicle,
    fly_plan,
    implementation_request,
    ne,
    plan_options,
    start_task,
)

WATCHED = (3000.0, 2000.0)


def watch_task(number=1, eligible=(), watched=9):
    return impact.MultiVehicleWatchTask(
        TaskID=7, WatchedEntityID=watched, NumberVehicles=number, EligibleEntities=list(eligible)
    )


def setup(task, n_vehicles=3, watched_state=True):
    configs = [air_vehicle(v) for v in range(1, n_vehicles + 1)] + [air_vehicle(9)]
    extra = [state(9, *WATCHED, heading=45.0)] if watched_state else []
    return start_task(MultiVehicleWatchTaskService, task, configs, extra=extra)


def check_formula(tpo):
    """The composition is one the assignment accepts (parsed, every atom offered, none twice)."""
    ids = tuple(o.OptionID for o in tpo.Options)
    root = mission_formula("", [7], {7: TaskComposition(tpo.Composition, ids)})
    assert sorted(a.key[1] for a in atoms(root)) == sorted(ids)
    return root


def test_every_vehicle_watching_gets_its_own_option_at_the_watched_entity():
    bus, svc, _, rec = setup(watch_task(number=3))
    tpo = plan_options(bus, rec, 7, entities=())  # empty EntityList: every known vehicle
    assert [o.OptionID for o in tpo.Options] == [1, 2, 3]  # the entity ids; 9 is not a watcher
    assert [o.EligibleEntities for o in tpo.Options] == [[1], [2], [3]]
    for o in tpo.Options:
        assert ne(o.StartLocation) == pytest.approx(WATCHED, abs=0.01)
        assert ne(o.EndLocation) == pytest.approx(WATCHED, abs=0.01)
        assert (o.StartHeading, o.EndHeading, o.Cost) == (45.0, 45.0, 0)
    assert tpo.Composition == ".(p1 p2 p3)"
    check_formula(tpo)
    assert errors(rec) == [] and bus.faults == []


def test_number_vehicles_one_of_three_is_a_choice_of_one():
    bus, _, _, rec = setup(watch_task(number=1))
    tpo = plan_options(bus, rec, 7, entities=(1, 2, 3))
    assert [o.OptionID for o in tpo.Options] == [1, 2, 3]
    assert tpo.Composition == "+(.(p1) .(p2) .(p3))"
    check_formula(tpo)


def test_number_vehicles_two_of_three_offers_every_pair_without_repeating_an_option():
    bus, _, _, rec = setup(watch_task(number=2))
    tpo = plan_options(bus, rec, 7, entities=(1, 2, 3))
    # pairs (1,2) (1,3) (2,3); a vehicle's later teams get its id + 10, + 20 …
    assert tpo.Composition == "+(.(p1 p2) .(p11 p3) .(p12 p13))"
    vehicle_of = {o.OptionID: o.EligibleEntities for o in tpo.Options}
    assert vehicle_of == {1: [1], 2: [2], 11: [1], 3: [3], 12: [2], 13: [3]}
    root = check_formula(tpo)
    assert root.children[0].kind == "+" and len(root.children[0].children) == 3


def test_more_vehicles_asked_than_requested_means_all_of_them():
    bus, _, _, rec = setup(watch_task(number=5), n_vehicles=2)
    tpo = plan_options(bus, rec, 7, entities=(1, 2))
    assert tpo.Composition == ".(p1 p2)"


def test_teams_are_capped_at_64_with_a_warning():
    assert teams([3, 1, 2], 2) == [(1, 2), (1, 3), (2, 3)]
    assert team_option_ids([(5, 40), (5, 41), (40, 41)]) == [[5, 40], [105, 41], [140, 141]]
    bus, _, _, rec = setup(watch_task(number=4), n_vehicles=8)  # C(8, 4) = 70 teams
    tpo = plan_options(bus, rec, 7, entities=range(1, 9))
    assert len(parse(tpo.Composition).children) == 64
    assert len(tpo.Options) == 64 * 4
    check_formula(tpo)
    warnings = [s.Info[0].Value for s in rec.of(cmasi.ServiceStatus)]
    assert any("70 teams of 4 possible; the first 64 offered" in w for w in warnings)
    assert errors(rec) == []


def test_watched_entity_is_never_a_watcher_even_when_requested():
    bus, _, _, rec = setup(watch_task(number=1))
    tpo = plan_options(bus, rec, 7, entities=(1, 9))
    assert [o.EligibleEntities for o in tpo.Options] == [[1]]
    warnings = [s.Info[0].Value for s in rec.of(cmasi.ServiceStatus)]
    assert any("entity 9 is the tracked entity" in w for w in warnings)


def test_no_watched_state_is_an_error_and_empty_options_not_a_silent_timeout():
    bus, _, _, rec = setup(watch_task(), watched_state=False)
    tpo = plan_options(bus, rec, 7, entities=(1, 2))
    assert tpo.Options == [] and tpo.Composition == ""
    assert any("no EntityState of entity 9" in e for e in errors(rec))
    assert bus.faults == []


def test_options_follow_the_watched_entity_between_requests():
    bus, _, _, rec = setup(watch_task(number=2), n_vehicles=2)
    bus.publish(state(9, 100.0, -200.0, heading=270.0))
    bus.run_until_idle()
    tpo = plan_options(bus, rec, 7, entities=(1, 2))
    assert all(ne(o.StartLocation) == pytest.approx((100.0, -200.0), abs=0.01) for o in tpo.Options)
    assert all(o.StartHeading == 270.0 for o in tpo.Options)


def implemented(bus, rec, option=2, vehicle=2):
    bus.publish(implementation_request(7, option, vehicle, (0.0, 0.0), 0.0, 4))
    bus.run_until_idle()
    return rec.of(uxtask.TaskImplementationResponse)[-1]


def test_implementation_is_the_transition_with_only_the_arrival_tagged():
    bus, _, planner, rec = setup(watch_task(number=2))
    plan_options(bus, rec, 7, entities=(1, 2))
    resp = implemented(bus, rec)
    (req,) = planner.requests
    assert [c.RouteID for c in req.RouteRequests] == [1] and req.VehicleID == 2
    wps = resp.TaskWaypoints
    assert [w.Number for w in wps] == [4, 5, 6]
    assert [w.NextWaypoint for w in wps] == [5, 6, 6]
    assert [w.AssociatedTasks for w in wps] == [[], [7], []]  # then the untagged copy
    assert ne(wps[1]) == pytest.approx(WATCHED, abs=0.01)
    # the arrival holds the vehicle on task until the loiter command comes (quirk fix: the
    # original flies on to the untagged copy and the task 'completes' first)
    (hold,) = [a for a in wps[1].VehicleActionList if isinstance(a, cmasi.LoiterAction)]
    assert (
        hold.Duration == -1 and hold.AssociatedTaskList == [7] and hold.Radius == 100.0
    )  # r25(20)
    assert ne(hold.Location) == pytest.approx(WATCHED, abs=0.01)
    assert not any(isinstance(a, cmasi.LoiterAction) for a in wps[2].VehicleActionList)
    assert resp.FinalTime == int(math.dist((0, 0), WATCHED) / 20.0 * 1000)
    assert errors(rec) == []


def test_loiter_command_once_per_50_m_of_watched_movement():
    bus, _, _, rec = setup(watch_task(number=2))
    plan_options(bus, rec, 7, entities=(1, 2))
    fly_plan(bus, implemented(bus, rec))
    # the watched entity drifts east 20 m between watcher states: 0, 20, … 200 m
    for k in range(11):
        bus.publish(state(9, WATCHED[0], WATCHED[1] + 20.0 * k))
        bus.publish(state(2, 2900.0, 2000.0, tasks=[7], alt=650.0))
        bus.run_until_idle()
    commands = rec.of(cmasi.VehicleActionCommand)
    # on activation (0 m), then at 60, 120, 180 m: each > 50 m from the last one sent
    centres = [ne(c.VehicleActionList[0].Location)[1] - WATCHED[1] for c in commands]
    assert centres == pytest.approx([0.0, 60.0, 120.0, 180.0], abs=0.01)
    assert [a.TaskID for a in rec.of(uxtask.TaskActive)] == [7]
    cmd = commands[0]
    assert cmd.VehicleID == 2 and len({c.CommandID for c in commands}) == 4
    loiter, stare = cmd.VehicleActionList
    assert isinstance(loiter, cmasi.LoiterAction)
    assert loiter.LoiterType == cmasi.LoiterType.Circular
    assert loiter.Radius == r25(20.0) == 100.0  # not the original's overwritten 300 m
    assert loiter.Direction == cmasi.LoiterDirection.CounterClockwise
    assert (loiter.Duration, loiter.Airspeed, loiter.AssociatedTaskList) == (-1, 20.0, [7])
    assert loiter.Location.Altitude == 650.0  # the watcher's own altitude
    assert isinstance(stare, cmasi.GimbalStareAction)
    assert (stare.PayloadID, stare.Duration, stare.AssociatedTaskList) == (101, -1, [7])
    assert ne(stare.Starepoint) == pytest.approx(WATCHED, abs=0.01)
    assert errors(rec) == [] and bus.faults == []


def test_a_vehicle_not_on_the_task_is_not_commanded():
    bus, _, _, rec = setup(watch_task(number=2))
    plan_options(bus, rec, 7, entities=(1, 2))
    fly_plan(bus, implemented(bus, rec))
    bus.publish(state(2, 0.0, 0.0, tasks=[]))  # still in transit
    bus.publish(state(1, 0.0, 0.0, tasks=[7]))  # not assigned
    bus.run_until_idle()
    assert rec.of(cmasi.VehicleActionCommand) == []


@pytest.mark.parametrize(("number", "expected"), [(1, [2]), (2, [1, 2]), (3, [1, 2, 3])])
def test_pipeline_assigns_exactly_number_vehicles(number, expected):
    task = watch_task(number=number)
    configs = [air_vehicle(v) for v in (1, 2, 3, 9)]
    states = [
        state(1, 0.0, 0.0),
        state(2, 500.0, 0.0),  # the nearest
        state(3, -8000.0, 0.0),  # far behind: the last choice
        state(9, *WATCHED, heading=45.0),
    ]
    bus, _, rec = pipeline(MultiVehicleWatchTaskService, task, configs, states)
    response = plan_through(bus, rec, (1, 2, 3), 7)
    (summary,) = rec.of(uxtask.TaskAssignmentSummary)
    assert sorted(a.AssignedVehicle for a in summary.TaskList) == expected
    assert all(a.TaskID == 7 for a in summary.TaskList)
    assert sorted(m.VehicleID for m in response.MissionCommandList) == expected
    for mission in response.MissionCommandList:
        tagged = [w for w in mission.WaypointList if 7 in w.AssociatedTasks]
        assert len(tagged) == 1
        assert ne(tagged[0]) == pytest.approx(WATCHED, abs=0.5)
    assert errors(rec) == [] and response.Info == [] and bus.faults == []
