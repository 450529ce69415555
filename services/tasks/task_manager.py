"""TaskManagerService (§2.2): one task service per Task message, built through the ServiceManager.

It remembers what a new task needs to start planning at once (vehicles, states, zones, regions,
areas/lines/points of interest, current missions) and bundles it into CreateNewService.
"""

from __future__ import annotations

import itertools
import xml.etree.ElementTree as ET

from services.messages import cmasi, impact, uxnative, write_xml
from services.service import SERVICE_TYPES, Service, register
from services.tasks.service_manager import ServiceManager

Error = cmasi.ServiceStatusType.Error
Warning_ = cmasi.ServiceStatusType.Warning


@register
class TaskManagerService(Service):
    """Task → CreateNewService; RemoveTasks (or a re-sent Task) → KillService."""

    TYPE_NAME = "TaskManagerService"

    def __init__(self, context=None, name: str | None = None):
        super().__init__(context, name)
        self.configs: dict[int, cmasi.EntityConfiguration] = {}
        self.states: dict[int, cmasi.EntityState] = {}
        self.missions: dict[int, cmasi.MissionCommand] = {}
        self.keep_in: dict[int, cmasi.KeepInZone] = {}
        self.keep_out: dict[int, cmasi.KeepOutZone] = {}
        self.regions: dict[int, cmasi.OperatingRegion] = {}
        self.areas: dict[int, impact.AreaOfInterest] = {}
        self.lines: dict[int, impact.LineOfInterest] = {}
        self.points: dict[int, impact.PointOfInterest] = {}
        self.services: dict[int, int] = {}  # TaskID -> ServiceID
        self.global_options: list[tuple[str, str]] = []
        self.id_options: dict[int, list[tuple[str, str]]] = {}
        self.type_options: dict[str, list[tuple[str, str]]] = {}
        self._service_ids = itertools.count(1)

    def configure(self, element: ET.Element | None = None, **attrs: str) -> None:
        """``<TaskOptions TaskId=… | TaskType=…><Option OptionName= Value=/></TaskOptions>``."""
        super().configure(element, **attrs)
        for block in element.findall("TaskOptions") if element is not None else ():
            opts = [
                (o.get("OptionName", ""), o.get("Value", ""))
                for o in block.findall("Option")
                if o.get("OptionName")
            ]
            if block.get("TaskId"):
                self.id_options.setdefault(int(block.get("TaskId")), []).extend(opts)
            elif block.get("TaskType"):
                self.type_options.setdefault(block.get("TaskType"), []).extend(opts)
            else:
                self.global_options.extend(opts)

    def start(self) -> None:
        self.on(cmasi.EntityConfiguration, lambda m: self.configs.__setitem__(m.ID, m))
        self.on(cmasi.EntityState, lambda m: self.states.__setitem__(m.ID, m))
        self.on(cmasi.MissionCommand, lambda m: self.missions.__setitem__(m.VehicleID, m))
        self.on(cmasi.AutomationResponse, self._on_automation_response)
        self.on(cmasi.FollowPathCommand, self._on_follow_path)
        self.on(cmasi.KeepInZone, lambda m: self.keep_in.__setitem__(m.ZoneID, m))
        self.on(cmasi.KeepOutZone, lambda m: self.keep_out.__setitem__(m.ZoneID, m))
        self.on(cmasi.OperatingRegion, lambda m: self.regions.__setitem__(m.ID, m))
        self.on(impact.AreaOfInterest, lambda m: self.areas.__setitem__(m.AreaID, m))
        self.on(impact.LineOfInterest, lambda m: self.lines.__setitem__(m.LineID, m))
        self.on(impact.PointOfInterest, lambda m: self.points.__setitem__(m.PointID, m))
        self.on(cmasi.Task, self._on_task)
        self.on(cmasi.RemoveTasks, self._on_remove)

    def _on_automation_response(self, msg: cmasi.AutomationResponse) -> None:
        for mission in msg.MissionCommandList:
            self.missions[mission.VehicleID] = mission

    def _on_follow_path(self, msg: cmasi.FollowPathCommand) -> None:
        self.missions[msg.VehicleID] = cmasi.MissionCommand(
            CommandID=msg.CommandID,
            VehicleID=msg.VehicleID,
            WaypointList=list(msg.WaypointList),
            FirstWaypoint=msg.FirstWaypoint,
        )

    def options_for(self, task: cmasi.Task) -> list[tuple[str, str]]:
        """Global options, then the task id's own, else its type's (the original's order)."""
        specific = self.id_options.get(task.TaskID)
        if specific is None:
            specific = self.type_options.get(task.LMCP_FULL_NAME, [])
        return self.global_options + specific

    def _on_task(self, task: cmasi.Task) -> None:
        type_name = task.LMCP_FULL_NAME
        if type_name not in SERVICE_TYPES:
            self.status(
                Error, "TaskManager", f"task {task.TaskID}: no service implements {type_name}"
            )
            return
        old = self.services.pop(task.TaskID, None)
        if old is not None:
            self.publish(uxnative.KillService(ServiceID=old))
        service_id = next(self._service_ids)
        self.services[task.TaskID] = service_id
        self._ensure_service_manager()
        self.publish(
            uxnative.CreateNewService(
                ServiceID=service_id,
                XmlConfiguration=self.xml_configuration(task),
                EntityConfigurations=_values(self.configs),
                EntityStates=_values(self.states),
                MissionCommands=_values(self.missions),
                Areas=_values(self.areas),
                Lines=_values(self.lines),
                Points=_values(self.points),
                KeepInZones=_values(self.keep_in),
                KeepOutZones=_values(self.keep_out),
                OperatingRegions=_values(self.regions),
            )
        )

    def xml_configuration(self, task: cmasi.Task) -> str:
        """``<Service Type="afrl.cmasi.X"><TaskRequest>…</TaskRequest><TaskOptions>…`` closed."""
        # the task's own XML goes in as written: parsing it into the tree only to write it
        # out again cost ~0.5 ms a task
        parts = [f'<Service Type="{task.LMCP_FULL_NAME}"><TaskRequest>', write_xml(task)]
        parts.append("</TaskRequest>")
        options = self.options_for(task)
        if options:
            block = ET.Element("TaskOptions")
            for name, value in options:
                ET.SubElement(block, name).text = value or None
            parts.append(ET.tostring(block, encoding="unicode"))
        return "".join(parts) + "</Service>"

    def _on_remove(self, msg: cmasi.RemoveTasks) -> None:
        for task_id in msg.TaskList:
            service_id = self.services.pop(task_id, None)
            if service_id is None:
                self.status(Warning_, "TaskManager", f"RemoveTasks: task {task_id} is not known")
                continue
            self.publish(uxnative.KillService(ServiceID=service_id))

    def _ensure_service_manager(self) -> None:
        """UxAS always runs a ServiceManager, but cfg files never list it: add one if absent."""
        if not any(isinstance(s, ServiceManager) for s in self.bus.services.values()):
            self.bus.add(ServiceManager(self.context))


def _values(store: dict) -> list:
    return [store[k] for k in sorted(store)]
