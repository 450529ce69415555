"""TaskTrackerService (uxas-tasks-extended §14): TaskComplete from where a vehicle is in its
mission, for planners and autopilots whose EntityStates do not carry AssociatedTasks.

It follows each vehicle's MissionCommand (alone, as WaypointPlanManager segments, or inside an
AutomationResponse) and its CurrentWaypoint: a vehicle that was on a waypoint of task T and is
now on a waypoint without T has done T; so has one that reaches the self-looping last waypoint
of its mission while on T. Tasks that never end by themselves (watch, escort, blockade, cordon,
relay, and loiters that last forever) are left alone, since flying past their waypoints does
not finish them.

Decisions where the spec is silent: a waypoint belongs to the tasks in its AssociatedTasks and,
as the older UxAS numbering does, to task Number // 10000 when that is a known task; each
(vehicle, task) completes once per mission; a task type never seen as a Task message is not
tracked (its kind is unknown); CommRelayTask counts as continuous, like Watch and Escort.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from services.messages import cmasi, impact, uxtask
from services.service import Service, register

NUMBER_ENCODING = 10000
CONTINUOUS = (
    impact.WatchTask,
    impact.MultiVehicleWatchTask,
    impact.EscortTask,
    impact.BlockadeTask,
    impact.CordonTask,
    impact.CommRelayTask,
    uxtask.AssignmentCoordinatorTask,
)


def completable(task: cmasi.Task) -> bool:
    """Whether flying past the task's waypoints means it is done."""
    if isinstance(task, CONTINUOUS):
        return False
    if isinstance(task, cmasi.LoiterTask | impact.ImpactPointSearchTask):
        action = task.DesiredAction
        return action is not None and action.Duration > 0
    return True


@dataclass
class VehiclePlan:
    """One vehicle's mission as far as the tracker knows it, and where it is in it."""

    waypoints: dict[int, cmasi.Waypoint] = field(default_factory=dict)
    on: frozenset[int] = frozenset()  # tasks of the waypoint it was last seen on
    done: set[int] = field(default_factory=set)


@register
class TaskTrackerService(Service):
    TYPE_NAME = "TaskTrackerService"

    def start(self) -> None:
        self.tasks: dict[int, cmasi.Task] = {}
        self.plans: dict[int, VehiclePlan] = {}
        self.on(cmasi.Task, lambda m: self.tasks.__setitem__(m.TaskID, m))
        self.on(cmasi.RemoveTasks, self._remove_tasks)
        self.on(cmasi.MissionCommand, self._mission)
        self.on(cmasi.AutomationResponse, self._automation_response)
        self.on(cmasi.EntityState, self._state)

    def _remove_tasks(self, msg: cmasi.RemoveTasks) -> None:
        for tid in msg.TaskList:
            self.tasks.pop(tid, None)

    def _automation_response(self, msg: cmasi.AutomationResponse) -> None:
        for mission in msg.MissionCommandList:
            if mission is not None:
                self._mission(mission, new_plan=True)

    def _mission(self, msg: cmasi.MissionCommand, new_plan: bool = False) -> None:
        """A MissionCommand that agrees with the known plan is a segment of it (as the
        WaypointPlanManager serves them); anything else, or an AutomationResponse, is a new plan."""
        if not msg.WaypointList:
            return
        plan = self.plans.get(msg.VehicleID)
        incoming = {w.Number: w for w in msg.WaypointList}
        if (
            not new_plan
            and plan is not None
            and all(self._same(plan.waypoints.get(n), w) for n, w in incoming.items())
        ):
            plan.waypoints.update(incoming)
            return
        self.plans[msg.VehicleID] = VehiclePlan(incoming)

    def _same(self, known: cmasi.Waypoint | None, waypoint: cmasi.Waypoint) -> bool:
        return (
            known is not None
            and (known.Latitude, known.Longitude) == (waypoint.Latitude, waypoint.Longitude)
            and self._tasks_of(known) == self._tasks_of(waypoint)
        )

    def _tasks_of(self, waypoint: cmasi.Waypoint) -> frozenset[int]:
        tasks = set(waypoint.AssociatedTasks)
        encoded = waypoint.Number // NUMBER_ENCODING
        if waypoint.Number >= NUMBER_ENCODING and encoded in self.tasks:
            tasks.add(encoded)
        return frozenset(tasks)

    def _state(self, msg: cmasi.EntityState) -> None:
        plan = self.plans.get(msg.ID)
        if plan is None:
            return
        here = plan.waypoints.get(msg.CurrentWaypoint)
        if here is None:
            return  # not on this mission (yet): neither on a task nor leaving one
        now = self._tasks_of(here)
        finished = set(plan.on - now)
        if here.NextWaypoint == here.Number:  # the end of the mission: whatever it is on is done
            finished |= now
        plan.on = now
        for tid in sorted(finished - plan.done):
            task = self.tasks.get(tid)
            if task is None or not completable(task):
                continue
            plan.done.add(tid)
            self.publish(
                uxtask.TaskComplete(
                    TaskID=tid, EntitiesInvolved=[msg.ID], TimeTaskCompleted=self.now_ms()
                )
            )
