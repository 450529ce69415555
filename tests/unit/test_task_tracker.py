"""TaskTrackerService (§14): TaskComplete from a vehicle's CurrentWaypoint in its mission."""

import pytest

from services.bus import Bus
from services.clock import Clock
from services.context import ScenarioContext
from services.messages import cmasi, impact, uxtask
from services.tasks.task_tracker import TaskTrackerService
from tests.unit.tasks_support import FRAME, Recorder, loc


def setup(*tasks):
    ctx = ScenarioContext(frame=FRAME)
    bus = Bus(Clock())
    rec = Recorder(ctx, uxtask.TaskComplete, cmasi.ServiceStatus)
    bus.add(TaskTrackerService(ctx))
    bus.add(rec)
    for task in tasks:
        bus.publish(task)
    bus.run_until_idle()
    return bus, rec


def waypoint(number, tasks=(), north=0.0, next_wp=None):
    lat_lon = loc(north, 100.0 * number)
    return cmasi.Waypoint(
        Number=number,
        NextWaypoint=number + 1 if next_wp is None else next_wp,
        Latitude=lat_lon.Latitude,
        Longitude=lat_lon.Longitude,
        AssociatedTasks=list(tasks),
    )


def mission(vid, spec, north=0.0):
    """``spec``: (Number, tasks) pairs; the last waypoint loops on itself."""
    wps = [waypoint(n, t, north) for n, t in spec]
    wps[-1].NextWaypoint = wps[-1].Number
    return cmasi.MissionCommand(VehicleID=vid, CommandID=1, WaypointList=wps)


def fly(bus, vid, *numbers, step_ms=1000):
    for n in numbers:
        bus.run_until(bus.clock.now_ms() + step_ms)
        bus.publish(cmasi.AirVehicleState(ID=vid, CurrentWaypoint=n))
        bus.run_until_idle()


def completed(rec):
    return [
        (m.TaskID, m.EntitiesInvolved, m.TimeTaskCompleted) for m in rec.of(uxtask.TaskComplete)
    ]


def point(task_id):
    return cmasi.PointSearchTask(TaskID=task_id, SearchLocation=loc(0.0, 0.0))


def test_leaving_a_tasks_waypoints_completes_it_once():
    bus, rec = setup(point(11))
    bus.publish(mission(1, [(1, []), (2, [11]), (3, [11]), (4, [])]))
    fly(bus, 1, 1, 2, 3)
    assert completed(rec) == []  # on task, not yet done
    fly(bus, 1, 4)
    assert completed(rec) == [(11, [1], 4000)]
    fly(bus, 1, 4, 4)
    assert len(completed(rec)) == 1
    assert bus.faults == []


def test_a_vehicle_that_never_was_on_the_task_does_not_complete_it():
    bus, rec = setup(point(11))
    bus.publish(mission(1, [(1, []), (2, [11]), (3, [])]))
    fly(bus, 1, 1, 3)  # jumped over the task (e.g. a skipped waypoint)
    assert completed(rec) == []
    fly(bus, 2, 2, 3)  # another vehicle, with no mission known
    assert completed(rec) == []


def test_task_numbers_encoded_in_waypoint_numbers_count_when_the_task_is_known():
    bus, rec = setup(point(11))
    bus.publish(mission(1, [(1, []), (110001, []), (110002, []), (50001, []), (5, [])]))
    fly(bus, 1, 1, 110001, 110002)
    assert completed(rec) == []
    fly(bus, 1, 50001)  # 5 is no known task: that number is only a number
    assert completed(rec) == [(11, [1], 4000)]
    fly(bus, 1, 5)
    assert len(completed(rec)) == 1


def test_reaching_the_self_looping_end_of_the_mission_completes_its_task():
    must_fly = cmasi.MustFlyTask(TaskID=12, Position=loc(0.0, 0.0))
    bus, rec = setup(must_fly)
    bus.publish(mission(1, [(1, []), (2, [12]), (3, [12])]))  # no untagged terminal copy
    fly(bus, 1, 1, 2)
    assert completed(rec) == []
    fly(bus, 1, 3)
    assert completed(rec) == [(12, [1], 3000)]


def _loiter(task_id, duration):
    action = cmasi.LoiterAction(Duration=duration, Location=loc(0.0, 0.0), Radius=200.0)
    return cmasi.LoiterTask(TaskID=task_id, DesiredAction=action)


def _impact_point(task_id, duration):
    action = None if duration is None else cmasi.LoiterAction(Duration=duration, Radius=200.0)
    return impact.ImpactPointSearchTask(
        TaskID=task_id, SearchLocation=loc(0.0, 0.0), DesiredAction=action
    )


@pytest.mark.parametrize(
    ("task", "expected"),
    [
        (_loiter(20, 60000), True),
        (_loiter(20, -1), False),  # loiters for ever: passing on is not finishing
        (_impact_point(20, 30000), True),
        (_impact_point(20, 0), False),
        (_impact_point(20, None), False),
        (cmasi.AreaSearchTask(TaskID=20), True),
        (cmasi.LineSearchTask(TaskID=20), True),
        (impact.WatchTask(TaskID=20, WatchedEntityID=9), False),
        (impact.MultiVehicleWatchTask(TaskID=20, WatchedEntityID=9), False),
        (impact.BlockadeTask(TaskID=20, BlockedEntityID=9), False),
        (impact.CordonTask(TaskID=20), False),
        (impact.EscortTask(TaskID=20, SupportedEntityID=9), False),
        (impact.CommRelayTask(TaskID=20, SupportedEntityID=9), False),
    ],
    ids=lambda v: type(v).__name__ if not isinstance(v, bool) else str(v),
)
def test_only_tasks_that_end_by_themselves_are_completed(task, expected):
    bus, rec = setup(task)
    bus.publish(mission(3, [(1, []), (2, [20]), (3, [])]))
    fly(bus, 3, 1, 2, 3)
    assert completed(rec) == ([(20, [3], 3000)] if expected else [])


def test_unknown_and_removed_tasks_are_not_tracked():
    bus, rec = setup(point(11))
    bus.publish(cmasi.RemoveTasks(TaskList=[11]))
    bus.publish(mission(1, [(1, []), (2, [11, 12]), (3, [])]))  # 12 never announced
    fly(bus, 1, 1, 2, 3)
    assert completed(rec) == []


def test_tasks_left_together_complete_in_task_id_order():
    bus, rec = setup(point(12), point(11))
    bus.publish(mission(1, [(1, []), (2, [12, 11]), (3, [])]))
    fly(bus, 1, 1, 2, 3)
    assert [t for t, _, _ in completed(rec)] == [11, 12]


def test_segments_of_a_plan_keep_its_progress_and_a_new_plan_starts_afresh():
    bus, rec = setup(point(11), point(13))
    spec = [(1, []), (2, [11]), (3, [11]), (4, []), (5, [13]), (6, [])]
    full = mission(1, spec)
    bus.publish(cmasi.AutomationResponse(MissionCommandList=[full]))
    fly(bus, 1, 1, 2)
    segment = cmasi.MissionCommand(VehicleID=1, CommandID=2, WaypointList=full.WaypointList[2:])
    bus.publish(segment)  # the WaypointPlanManager serving the rest of the same plan
    fly(bus, 1, 3, 4)
    assert [t for t, _, _ in completed(rec)] == [11]
    fly(bus, 1, 5)
    replan = mission(1, [(1, []), (2, [11]), (3, [])], north=500.0)  # elsewhere: a new plan
    bus.publish(replan)
    assert [t for t, _, _ in completed(rec)] == [11]  # 13 was left by the re-plan, not flown
    fly(bus, 1, 1, 2, 3)
    assert [t for t, _, _ in completed(rec)] == [11, 11]
    assert bus.faults == []
