"""The assignment problem as plain data, and its construction from the LMCP inputs.

The solver, the benchmark and the tests all work on :class:`Instance`; only
:func:`from_messages` knows about UniqueAutomationRequest, TaskPlanOptions and
AssignmentCostMatrix.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from services.assignment.algebra import (
    AlgebraError,
    Atom,
    Node,
    TaskComposition,
    atoms,
    mission_formula,
    substitute,
)
from services.assignment.formula import Formula
from services.messages import uxtask

START = -1  # the "from" of a leg that leaves a vehicle's start (IntialTaskID/Option 0/0)


@dataclass(frozen=True, slots=True)
class Option:
    """One task option: its on-task time and the vehicles allowed to do it (empty = all)."""

    task: int
    option: int
    cost: int
    eligible: tuple[int, ...] = ()

    def allows(self, vehicle: int) -> bool:
        return not self.eligible or vehicle in self.eligible


@dataclass
class Instance:
    """Vehicles, options (indexed 0..n-1), the mission formula over option indices, and travel.

    ``travel[(vehicle, from, to)]`` is the time in ms from option index ``from`` (or
    :data:`START`) to option index ``to``; a missing or negative entry means no route."""

    vehicles: list[int]
    options: list[Option]
    root: Node
    travel: dict[tuple[int, int, int], int]
    formula: Formula = field(init=False)

    def __post_init__(self) -> None:
        self.formula = Formula(self.root, {i: i for i in range(len(self.options))})


def build(
    vehicles: Sequence[int],
    options: Sequence[Option],
    root: Node,
    travel: Mapping[tuple[int, tuple[int, int] | None, tuple[int, int]], int],
) -> Instance:
    """An instance from option keys: ``root`` atoms and ``travel`` use ``(TaskID, OptionID)``
    (``None`` as "from" for the vehicle's start). Options the formula never names are left out
    (a task missing from TaskRelationships is never assigned)."""
    used = {a.key for a in atoms(root)}
    options = [o for o in options if (o.task, o.option) in used]
    index = {(o.task, o.option): i for i, o in enumerate(options)}
    legs: dict[tuple[int, int, int], int] = {}
    for (v, a, b), t in travel.items():
        if t < 0 or b not in index or (a is not None and a not in index):
            continue
        legs[(v, START if a is None else index[a], index[b])] = int(t)
    indexed = substitute(root, lambda a: Atom(index[a.key], a.position))
    return Instance(list(vehicles), list(options), indexed, legs)


class InputError(ValueError):
    """Inputs that cannot make a problem (the message says which and why)."""


def from_messages(
    request: uxtask.UniqueAutomationRequest,
    plans: Mapping[int, uxtask.TaskPlanOptions],
    matrix: uxtask.AssignmentCostMatrix,
) -> Instance:
    """The problem of one request. Vehicles are those of the matrix in first-appearance order;
    options follow the request's TaskList order. Raises AlgebraError / InputError."""
    task_list = list(request.OriginalRequest.TaskList)
    compositions: dict[int, TaskComposition] = {}
    options: list[Option] = []
    for task_id in task_list:
        plan = plans.get(task_id)
        if plan is None:
            raise InputError(f"no TaskPlanOptions for task {task_id}")
        if not plan.Options:
            raise InputError(f"task {task_id} offered no options")
        ids: list[int] = []
        for o in plan.Options:
            if o.OptionID in ids:
                raise InputError(f"task {task_id} offered option {o.OptionID} twice")
            ids.append(o.OptionID)
            options.append(Option(task_id, o.OptionID, int(o.Cost), tuple(o.EligibleEntities)))
        compositions[task_id] = TaskComposition(plan.Composition, tuple(ids))
    root = mission_formula(request.OriginalRequest.TaskRelationships, task_list, compositions)
    vehicles: list[int] = []
    travel: dict[tuple[int, tuple[int, int] | None, tuple[int, int]], int] = {}
    for c in matrix.CostMatrix:
        if c.VehicleID not in vehicles:
            vehicles.append(c.VehicleID)
        start = c.IntialTaskID == 0 and c.IntialTaskOption == 0
        a = None if start else (c.IntialTaskID, c.IntialTaskOption)
        travel[(c.VehicleID, a, (c.DestinationTaskID, c.DestinationTaskOption))] = c.TimeToGo
    requested = list(request.OriginalRequest.EntityList)
    if requested:
        vehicles = [v for v in vehicles if v in requested]
    if not vehicles:
        raise InputError("the AssignmentCostMatrix names no vehicle of the request")
    return build(vehicles, options, root, travel)


__all__ = ["START", "AlgebraError", "Instance", "InputError", "Option", "build", "from_messages"]
