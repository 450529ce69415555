"""TaskManagerService + ServiceManager: Task → CreateNewService → a live task; RemoveTasks → gone."""

import xml.etree.ElementTree as ET

from services.messages import cmasi, uxnative, uxtask
from services.tasks.point_search import CmasiPointSearchTaskService
from services.tasks.service_manager import ServiceManager
from services.tasks.task_manager import TaskManagerService
from tests.unit.tasks_support import (
    Recorder,
    air_vehicle,
    loc,
    make_bus,
    unique_request,
    vehicle_state,
)


def point_task(task_id=7):
    return cmasi.PointSearchTask(TaskID=task_id, SearchLocation=loc(1000.0, 0.0))


def manager_bus(element=None):
    bus, ctx, planner, rec = make_bus()
    seen = Recorder(ctx, uxnative.CreateNewService, uxnative.KillService)
    bus.add(seen)
    tm = TaskManagerService(ctx)
    tm.configure(element)
    bus.add(tm)
    return bus, tm, seen, rec


def task_services(bus):
    return [s for s in bus.services.values() if isinstance(s, CmasiPointSearchTaskService)]


def test_task_creates_a_service_that_knows_what_was_sent_before():
    bus, tm, seen, rec = manager_bus()
    zone = cmasi.KeepOutZone(ZoneID=4, Boundary=cmasi.Circle(CenterPoint=loc(0, 0), Radius=50))
    for msg in (
        air_vehicle(1),
        vehicle_state(1),
        zone,
        cmasi.OperatingRegion(ID=3, KeepOutAreas=[4]),
    ):
        bus.publish(msg)
    bus.publish(point_task())
    bus.run_until_idle()
    (create,) = seen.of(uxnative.CreateNewService)
    assert create.ServiceID == 1
    assert [c.ID for c in create.EntityConfigurations] == [1]
    assert [s.ID for s in create.EntityStates] == [1]
    assert [z.ZoneID for z in create.KeepOutZones] == [4]
    assert [r.ID for r in create.OperatingRegions] == [3]
    root = ET.fromstring(create.XmlConfiguration)
    assert root.get("Type") == "afrl.cmasi.PointSearchTask"
    assert root.find("TaskRequest/PointSearchTask") is not None
    (task,) = task_services(bus)
    assert task.task == point_task()
    assert sorted(task.configs) == [1] and sorted(task.states) == [1] and sorted(task.zones) == [4]
    assert any(isinstance(s, ServiceManager) for s in bus.services.values())
    assert rec.of(uxtask.TaskInitialized) == [uxtask.TaskInitialized(TaskID=7)]
    # and it plans with what it was given
    bus.publish(unique_request(1, [7], [1]))
    bus.run_until_idle()
    assert len(rec.of(uxtask.TaskPlanOptions)[0].Options) == 16
    assert bus.faults == []


def test_remove_tasks_kills_the_service():
    bus, tm, seen, rec = manager_bus()
    bus.publish(point_task(7))
    bus.publish(point_task(8))
    bus.run_until_idle()
    assert sorted(t.task_id for t in task_services(bus)) == [7, 8]
    bus.publish(cmasi.RemoveTasks(TaskList=[7, 42]))
    bus.run_until_idle()
    assert seen.of(uxnative.KillService) == [uxnative.KillService(ServiceID=1)]
    assert [t.task_id for t in task_services(bus)] == [8]
    warnings = [s.Info[0].Value for s in rec.of(cmasi.ServiceStatus)]
    assert any("task 42 is not known" in w for w in warnings)
    # the removed task no longer answers requests
    bus.publish(unique_request(1, [7, 8], []))
    bus.run_until_idle()
    assert [o.TaskID for o in rec.of(uxtask.TaskPlanOptions)] == [8]
    assert bus.faults == []


def test_resent_task_replaces_its_service():
    bus, tm, seen, _ = manager_bus()
    bus.publish(point_task(7))
    bus.run_until_idle()
    changed = point_task(7)
    changed.StandoffDistance = 300.0
    bus.publish(changed)
    bus.run_until_idle()
    assert seen.of(uxnative.KillService) == [uxnative.KillService(ServiceID=1)]
    (task,) = task_services(bus)
    assert task.task.StandoffDistance == 300.0


def test_malformed_and_unimplemented_tasks_give_status_errors():
    bus, tm, seen, rec = manager_bus()
    bus.publish(cmasi.PointSearchTask(TaskID=9, SearchLocation=None))
    bus.publish(cmasi.Task(TaskID=10))
    bus.run_until_idle()
    assert task_services(bus) == []
    texts = [s.Info[0].Value for s in rec.of(cmasi.ServiceStatus)]
    assert any("no SearchLocation" in t for t in texts)
    assert any("task 10: no service implements afrl.cmasi.Task" in t for t in texts)
    assert bus.faults == []


def test_task_options_reach_the_task():
    cfg = ET.fromstring(
        '<Service Type="TaskManagerService">'
        '<TaskOptions><Option OptionName="Throttle_ms" Value="10"/></TaskOptions>'
        '<TaskOptions TaskId="7"><Option OptionName="LineSearchOneDirection"/></TaskOptions>'
        '<TaskOptions TaskType="afrl.cmasi.PointSearchTask"><Option OptionName="X" Value="1"/>'
        "</TaskOptions></Service>"
    )
    bus, tm, _, _ = manager_bus(cfg)
    bus.publish(point_task(7))
    bus.publish(point_task(8))
    bus.run_until_idle()
    by_id = {t.task_id: t.task_options for t in task_services(bus)}
    assert by_id[7] == {"Throttle_ms": "10", "LineSearchOneDirection": ""}
    assert by_id[8] == {"Throttle_ms": "10", "X": "1"}


def test_mission_commands_are_bundled_for_new_tasks():
    bus, tm, seen, _ = manager_bus()
    mission = cmasi.MissionCommand(
        VehicleID=1, WaypointList=[cmasi.Waypoint(Number=1, AssociatedTasks=[7])]
    )
    bus.publish(cmasi.AutomationResponse(MissionCommandList=[mission]))
    bus.publish(point_task(7))
    bus.run_until_idle()
    assert seen.of(uxnative.CreateNewService)[0].MissionCommands == [mission]
    (task,) = task_services(bus)
    assert task.assigned == {1}  # a vehicle already flying this task is tracked


def test_kill_all():
    bus, tm, _, _ = manager_bus()
    bus.publish(point_task(7))
    bus.publish(point_task(8))
    bus.run_until_idle()
    bus.publish(uxnative.KillService(ServiceID=-1))
    bus.run_until_idle()
    assert task_services(bus) == []
