"""LoiterTask (§6.4): go to the loiter point and fly the task's LoiterAction there."""

from __future__ import annotations

import copy

from services.messages import cmasi, uxtask
from services.tasks import task_geometry as geo
from services.tasks.task_service import OptionPlan, TaskService, register_task


@register_task
class LoiterTaskService(TaskService):
    """One option at the loiter centre; its cost is the loiter's Duration when it has one."""

    TYPE_NAME = "LoiterTaskService"
    TASK_TYPE = cmasi.LoiterTask

    def check_task(self, task: cmasi.LoiterTask) -> str | None:
        if task.DesiredAction is None or geo.missing(task.DesiredAction.Location):
            return "no DesiredAction with a Location"
        return None

    def build_options(self, configs: list[cmasi.EntityConfiguration]) -> None:
        where = self.task.DesiredAction.Location
        duration = max(int(self.task.DesiredAction.Duration), 0)  # -1 = forever: no known end
        self.add_option(where, 0.0, where, 0.0, [c.ID for c in configs], duration)

    def adjust_waypoints(
        self,
        waypoints: list[cmasi.Waypoint],
        plan: OptionPlan,
        req: uxtask.TaskImplementationRequest,
    ) -> None:
        """The arrival waypoint carries the loiter, at the altitude the vehicle flies there."""
        if not waypoints:
            return
        last = waypoints[-1]
        action = copy.deepcopy(self.task.DesiredAction)
        action.Location.Altitude = last.Altitude
        action.Location.AltitudeType = last.AltitudeType
        if self.task_id not in action.AssociatedTaskList:
            action.AssociatedTaskList.append(self.task_id)
        last.VehicleActionList.append(action)
        last.AssociatedTasks = [self.task_id]
