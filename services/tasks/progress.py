"""How a task follows its vehicles once planned: which vehicles are assigned to it (from the
plan's tagged waypoints), and Active / Completed from their EntityStates (§2.4, §6).

A mixin of TaskService: it uses the task's stores and publishing, and keeps to that one job.
"""

from __future__ import annotations

from services.messages import cmasi, uxtask
from services.tasks.states import TaskState


class TaskProgress:
    """Assigned/active vehicles and the Active/Completed transitions of one task."""

    def _on_unique_response(self, msg: uxtask.UniqueAutomationResponse) -> None:
        """A new plan: vehicles with a mission in it are (re)assigned by its tagged waypoints."""
        req = self.requests.get(msg.ResponseID)
        if req is None or req.SandBoxRequest:
            return
        for mission in msg.OriginalResponse.MissionCommandList:
            self._take_plan(mission)

    def _on_mission(self, msg: cmasi.MissionCommand) -> None:
        self._remember_mission(msg)
        self._check_new_mission(msg)

    def _on_automation_response(self, msg: cmasi.AutomationResponse) -> None:
        for mission in msg.MissionCommandList:
            self._remember_mission(mission)
            self._check_new_mission(mission)

    def _tags(self, mission: cmasi.MissionCommand) -> dict[int, bool]:
        tid = self.task_id  # every task reads every mission's waypoints: keep this loop lean
        return {wp.Number: tid in wp.AssociatedTasks for wp in mission.WaypointList}

    def _take_plan(self, mission: cmasi.MissionCommand) -> None:
        vid = mission.VehicleID
        self._plans[vid] = self._tags(mission)
        self.active.discard(vid)
        if any(self._plans[vid].values()):
            self.assigned.add(vid)
        else:
            self.assigned.discard(vid)

    def _check_new_mission(self, mission: cmasi.MissionCommand) -> None:
        """A mission that is not (a segment of) the plan we know replaces it for that vehicle;
        segments of the same plan (WaypointPlanManager, AutomationResponse) change nothing."""
        known = self._plans.get(mission.VehicleID)
        tags = self._tags(mission)
        if known is not None and tags.items() <= known.items():  # each waypoint as known
            return
        if known is None and not any(tags.values()):
            return
        self._take_plan(mission)

    def _on_state(self, msg: cmasi.EntityState) -> None:
        self._remember_state(msg)
        vid = msg.ID
        if vid not in self.assigned:
            return
        if self.task_id in msg.AssociatedTasks:
            first = vid not in self.active
            self.current_waypoint[vid] = msg.CurrentWaypoint
            if first:
                self.active.add(vid)
                self._go(TaskState.Active)
                self.publish(
                    uxtask.TaskActive(
                        TaskID=self.task_id, EntityID=vid, TimeTaskActivated=self.now_ms()
                    )
                )
            self.while_active(msg, first)
        elif vid in self.active:
            self.active.discard(vid)
            self._go(TaskState.Completed)
            self.publish(
                uxtask.TaskComplete(
                    TaskID=self.task_id,
                    EntitiesInvolved=sorted(self.assigned),
                    TimeTaskCompleted=self.now_ms(),
                )
            )
            self._go(TaskState.Active if self.active else TaskState.Idle)

    def command(self, vehicle_id: int, actions: list[cmasi.VehicleAction]) -> None:
        """Publish a VehicleActionCommand (payload pointing while on task)."""
        self.publish(
            cmasi.VehicleActionCommand(
                CommandID=next(self._command_ids),
                VehicleID=vehicle_id,
                VehicleActionList=actions,
                Status=cmasi.CommandStatusType.Approved,
            )
        )
