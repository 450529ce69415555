"""Targets (gcs.targets): which vehicles no request names, and the cruise each is given; and the
gcs's task progress (gcs.task_progress): on task / left per vehicle, and the standing tasks that
never complete by design."""

from __future__ import annotations

import math

import pytest
from pymavlink.dialects.v20 import common as mav

from gcs.mission_items import mission_items
from gcs.targets import (
    MAP_MARGIN_M,
    cruise_command,
    cruise_commands,
    exit_point,
    map_box,
    target_ids,
)
from gcs.task_progress import OnTask, Progress, is_standing
from services.geometry.frame import LocalFrame
from services.geometry.move_out import r25
from services.messages import cmasi, impact, uxtask

FRAME = LocalFrame(45.0, -120.0)


def _loc(north: float, east: float, alt: float = 300.0) -> cmasi.Location3D:
    lat, lon = FRAME.to_latlon(north, east)
    return cmasi.Location3D(Latitude=lat, Longitude=lon, Altitude=alt)


def _state(vid: int, north: float, east: float, heading: float, airspeed: float = 0.0):
    return cmasi.AirVehicleState(
        ID=vid, Location=_loc(north, east), Heading=heading, Airspeed=airspeed
    )


def _config(vid: int, nominal: float = 22.0) -> cmasi.AirVehicleConfiguration:
    return cmasi.AirVehicleConfiguration(ID=vid, NominalSpeed=nominal)


def _ne(loc) -> tuple[float, float]:
    return FRAME.to_ne(loc.Latitude, loc.Longitude)


# -- which vehicles are targets -------------------------------------------------------------------
def test_a_vehicle_no_request_names_is_a_target():
    requests = [cmasi.AutomationRequest(EntityList=[1, 3], TaskList=[10])]
    assert target_ids(requests, [3, 1, 2, 4]) == [2, 4]


@pytest.mark.parametrize(
    "request_",
    [
        impact.ImpactAutomationRequest(TrialRequest=cmasi.AutomationRequest(EntityList=[1])),
        uxtask.TaskAutomationRequest(OriginalRequest=cmasi.AutomationRequest(EntityList=[1])),
        uxtask.CoordinatedAutomationRequest(
            OriginalRequest=cmasi.AutomationRequest(EntityList=[1])
        ),
    ],
    ids=["impact", "task", "coordinated"],
)
def test_the_inner_request_of_every_automation_request_names_vehicles(request_):
    assert target_ids([request_], [1, 2]) == [2]


def test_an_empty_entity_list_names_every_vehicle_and_no_request_names_none():
    named_all = [cmasi.AutomationRequest(EntityList=[1]), cmasi.AutomationRequest(EntityList=[])]
    assert target_ids(named_all, [1, 2, 3]) == []
    assert target_ids([cmasi.KeepInZone(ZoneID=1)], [2, 1]) == [1, 2]


# -- the map and where a course leaves it ---------------------------------------------------------
def test_the_map_is_every_location_in_the_messages_grown_by_two_km():
    zone = cmasi.KeepInZone(
        ZoneID=1,
        Boundary=cmasi.Polygon(BoundaryPoints=[_loc(-3000, 0), _loc(0, 5000), _loc(1000, -200)]),
    )
    task = cmasi.PointSearchTask(TaskID=5, SearchLocation=_loc(4000, 100))
    n_min, e_min, n_max, e_max = map_box([zone, task, _state(1, 0, -1000, 0)], FRAME)
    assert MAP_MARGIN_M == 2000.0
    assert n_min == pytest.approx(-5000, abs=0.5) and n_max == pytest.approx(6000, abs=0.5)
    assert e_min == pytest.approx(-3000, abs=0.5) and e_max == pytest.approx(7000, abs=0.5)


@pytest.mark.parametrize(
    ("heading", "expected"),
    [(0, (1000, 0)), (90, (0, 2000)), (45, (1000, 1000)), (225, (-1000, -1000)), (180, (-1000, 0))],
)
def test_a_course_leaves_the_box_where_its_ray_crosses_the_boundary(heading, expected):
    n, e = exit_point(0.0, 0.0, heading, (-1000.0, -1000.0, 1000.0, 2000.0))
    assert (n, e) == pytest.approx(expected, abs=1e-6)


# -- the cruise -----------------------------------------------------------------------------------
def test_the_cruise_flies_the_initial_heading_to_the_map_edge_then_loiters_there():
    state = _state(2, 500.0, -300.0, heading=60.0, airspeed=35.0)
    box = (-4000.0, -4000.0, 4000.0, 4000.0)
    cmd = cruise_command(state, _config(2), box, FRAME, command_id=77)
    assert (cmd.CommandID, cmd.VehicleID, cmd.FirstWaypoint) == (77, 2, 1)
    (wp,) = cmd.WaypointList
    n, e = _ne(wp)
    bearing = math.degrees(math.atan2(e + 300.0, n - 500.0))
    assert bearing == pytest.approx(60.0, abs=0.01)
    assert e == pytest.approx(4000.0, abs=0.5)  # at 60° the eastern edge comes first
    assert n == pytest.approx(500.0 + 4300.0 / math.tan(math.radians(60.0)), abs=0.5)
    assert wp.Altitude == 300.0 and wp.AltitudeType == cmasi.AltitudeType.MSL
    assert wp.Speed == 35.0 and wp.AssociatedTasks == []
    (loiter,) = wp.VehicleActionList
    assert isinstance(loiter, cmasi.LoiterAction)
    assert loiter.Duration == -1 and loiter.Radius == r25(35.0) == 300.0
    assert _ne(loiter.Location) == pytest.approx((n, e), abs=0.01)
    items = mission_items(cmd).items
    commands = [i.command for i in items]
    assert commands == [
        mav.MAV_CMD_DO_CHANGE_SPEED,
        mav.MAV_CMD_NAV_WAYPOINT,
        mav.MAV_CMD_NAV_LOITER_UNLIM,
    ]
    assert items[0].param2 == 35.0 and items[2].param3 == 300.0


def test_without_an_initial_airspeed_the_cruise_is_at_the_nominal_speed():
    cmd = cruise_command(_state(2, 0, 0, 0.0), _config(2, 22.0), (-1e4, -1e4, 1e4, 1e4), FRAME, 1)
    (wp,) = cmd.WaypointList
    assert wp.Speed == 22.0 and wp.VehicleActionList[0].Radius == 200.0


def test_cruise_commands_go_to_targets_only_by_vehicle_id_with_fresh_command_ids():
    objects = [
        _config(1),
        _config(2),
        _config(3),
        _state(3, 0, 1000, 270.0),
        _state(1, 0, 0, 0.0),
        _state(2, 200, 0, 180.0),
        cmasi.AutomationRequest(EntityList=[1], TaskList=[10]),
    ]
    ids = iter([501, 502, 503])
    cmds = cruise_commands(objects, [1, 2, 3], FRAME, lambda: next(ids))
    assert [(c.VehicleID, c.CommandID) for c in cmds] == [(2, 501), (3, 502)]
    n_min, e_min, _, _ = map_box(objects, FRAME)
    assert _ne(cmds[0].WaypointList[0]) == pytest.approx((n_min, 0.0), abs=0.5)  # due south
    assert _ne(cmds[1].WaypointList[0]) == pytest.approx((0.0, e_min), abs=0.5)  # due west


def test_a_target_without_an_initial_state_gets_no_cruise():
    objects = [
        _config(1),
        _config(2),
        _state(1, 0, 0, 0.0),
        cmasi.AutomationRequest(EntityList=[1]),
    ]
    assert cruise_commands(objects, [1, 2], FRAME, lambda: 1) == []


# -- task progress --------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "task",
    [
        impact.WatchTask(TaskID=1),
        impact.MultiVehicleWatchTask(TaskID=1),
        impact.EscortTask(TaskID=1),
        impact.CommRelayTask(TaskID=1),
        impact.BlockadeTask(TaskID=1),
        impact.CordonTask(TaskID=1),
        cmasi.LoiterTask(TaskID=1, DesiredAction=cmasi.LoiterAction(Duration=-1)),
        cmasi.LoiterTask(TaskID=1, DesiredAction=cmasi.LoiterAction(Duration=0)),
    ],
    ids=lambda t: f"{t.LMCP_NAME}",
)
def test_tasks_that_never_complete_by_design_are_standing(task):
    assert is_standing(task)


@pytest.mark.parametrize(
    "task",
    [
        cmasi.LoiterTask(TaskID=1, DesiredAction=cmasi.LoiterAction(Duration=60_000)),
        cmasi.PointSearchTask(TaskID=1),
        cmasi.AreaSearchTask(TaskID=1),
        uxtask.RendezvousTask(TaskID=1),
    ],
    ids=lambda t: f"{t.LMCP_NAME}",
)
def test_tasks_with_an_end_are_not_standing(task):
    assert not is_standing(task)


def _carrying(vid: int, *tasks: int) -> cmasi.AirVehicleState:
    return cmasi.AirVehicleState(ID=vid, AssociatedTasks=list(tasks))


def test_on_task_records_the_first_carry_and_the_first_leave_per_task_and_vehicle():
    p = Progress()
    p.see_state(_carrying(2), 0)
    p.see_state(_carrying(2, 7), 1000)
    p.see_state(_carrying(1, 7, 5), 1500)
    p.see_state(_carrying(2, 7), 2000)
    p.see_state(_carrying(2), 3000)  # vehicle 2 leaves 7 (e.g. arrived at a rendezvous)
    p.see_state(_carrying(2, 7), 4000)  # back on it: the first times stand
    p.see_state(_carrying(1, 5), 5000)
    assert p.on_task == {
        (7, 2): OnTask(7, 2, 1000, 3000),
        (7, 1): OnTask(7, 1, 1500, 5000),
        (5, 1): OnTask(5, 1, 1500, None),
    }
    assert p.on_task_json() == [
        {"TaskID": 5, "VehicleID": 1, "Start_ms": 1500, "Left_ms": None},
        {"TaskID": 7, "VehicleID": 1, "Start_ms": 1500, "Left_ms": 5000},
        {"TaskID": 7, "VehicleID": 2, "Start_ms": 1000, "Left_ms": 3000},
    ]


def test_a_standing_task_is_done_once_active_for_the_standing_time_a_completable_one_when_complete():
    p = Progress()
    p.tasks = {1: impact.WatchTask(TaskID=1), 2: cmasi.PointSearchTask(TaskID=2)}
    assert p.take_plan({1: 5, 2: 6}) == [1]
    assert p.standing() == [1]
    p.active[1] = 10_000
    p.active[2] = 12_000
    assert p.hold(129_999, 120_000) == [] and not p.all_done()
    assert p.hold(130_000, 120_000) == [1] and p.done(1) and not p.done(2)
    assert p.hold(200_000, 120_000) == []  # newly held once
    assert not p.all_done()
    p.completed[2] = 150_000
    assert p.all_done() and p.done_text().endswith("tasks done 2/2")


def test_a_standing_task_never_active_is_never_done():
    p = Progress()
    p.tasks = {1: impact.EscortTask(TaskID=1)}
    p.take_plan({1: 5})
    assert p.hold(10**9, 120_000) == [] and not p.all_done()


def test_a_new_plan_for_a_vehicle_supersedes_its_unfinished_tasks():
    p = Progress()
    p.take_plan({1: 5, 2: 5, 3: 6})
    p.completed[1] = 100
    p.take_plan({4: 5})
    assert p.assigned == {1: 5, 3: 6, 4: 5}
    assert p.plans == [{1: 5, 2: 5, 3: 6}, {4: 5}]
