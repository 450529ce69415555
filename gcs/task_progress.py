"""Task progress as the gcs sees it: the plans' assignments, TaskActive / TaskComplete, and per
(task, vehicle) when the vehicle went on task and when it left it, from the AirVehicleStates
the gcs publishes (AssociatedTasks).

Standing tasks (Watch, MultiVehicleWatch, Escort, CommRelay, Blockade, Cordon, and a Loiter
without an end) never complete by design; a flight counts one as done once it has been Active
for the standing time.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from services.messages import cmasi, impact

STANDING_TYPES = (
    impact.WatchTask,
    impact.MultiVehicleWatchTask,
    impact.EscortTask,
    impact.CommRelayTask,
    impact.BlockadeTask,
    impact.CordonTask,
)


def is_standing(task: cmasi.Task) -> bool:
    """Whether a task never completes by design."""
    if isinstance(task, STANDING_TYPES):
        return True
    return isinstance(task, cmasi.LoiterTask) and (
        task.DesiredAction is None or task.DesiredAction.Duration <= 0
    )


@dataclass
class OnTask:
    """One vehicle's time on one task (Left_ms None: still on it)."""

    task_id: int
    vehicle_id: int
    start_ms: int
    left_ms: int | None = None

    def to_json(self) -> dict:
        return {
            "TaskID": self.task_id,
            "VehicleID": self.vehicle_id,
            "Start_ms": self.start_ms,
            "Left_ms": self.left_ms,
        }


@dataclass
class Progress:
    """Task progress as the bus reports it."""

    assigned: dict[int, int] = field(default_factory=dict)  # task → vehicle (latest plan)
    plans: list[dict[int, int]] = field(default_factory=list)  # each summary's task → vehicle
    active: dict[int, int] = field(default_factory=dict)  # task → sim ms first active
    completed: dict[int, int] = field(default_factory=dict)  # task → sim ms completed
    tasks: dict[int, cmasi.Task] = field(default_factory=dict)  # every task seen, by id
    on_task: dict[tuple[int, int], OnTask] = field(default_factory=dict)  # (task, vehicle)
    held: dict[int, int] = field(default_factory=dict)  # standing task → sim ms it counted done

    def take_plan(self, plan: dict[int, int]) -> list[int]:
        """A new plan (task → vehicle) supersedes the earlier plans of the vehicles it gives
        tasks to: their unfinished tasks there are no longer expected to complete. Returns the
        plan's standing tasks."""
        self.plans.append(plan)
        vehicles = set(plan.values())
        for task, vid in list(self.assigned.items()):
            if vid in vehicles and task not in self.completed:
                del self.assigned[task]
        self.assigned.update(plan)
        return [t for t in self.standing() if t in plan]

    def see_state(self, state: cmasi.EntityState, now_ms: int) -> None:
        """Record the vehicle going on and leaving the tasks its state carries."""
        carried = set(state.AssociatedTasks)
        for task in sorted(carried):
            self.on_task.setdefault((task, state.ID), OnTask(task, state.ID, now_ms))
        for (task, vid), rec in self.on_task.items():
            if vid == state.ID and rec.left_ms is None and task not in carried:
                rec.left_ms = now_ms

    def standing(self) -> list[int]:
        """The assigned tasks that never complete by design, by id."""
        return sorted(t for t in self.assigned if t in self.tasks and is_standing(self.tasks[t]))

    def hold(self, now_ms: int, standing_ms: int) -> list[int]:
        """Count as done the assigned standing tasks Active for ``standing_ms``; the newly done."""
        new = []
        for task in self.standing():
            since = self.active.get(task)
            if task not in self.held and since is not None and now_ms - since >= standing_ms:
                self.held[task] = now_ms
                new.append(task)
        return new

    def done(self, task: int) -> bool:
        return task in self.completed or task in self.held

    def all_done(self) -> bool:
        """Every assigned task completed, or (standing) held Active long enough."""
        return all(self.done(t) for t in self.assigned)

    def done_text(self) -> str:
        """A progress bar of the assigned tasks done."""
        done = sum(1 for t in self.assigned if self.done(t))
        total = len(self.assigned)
        filled = round(20 * done / total) if total else 0
        return f"[{'#' * filled}{'.' * (20 - filled)}] tasks done {done}/{total}"

    def on_task_json(self) -> list[dict]:
        return [rec.to_json() for _, rec in sorted(self.on_task.items())]
