"""The assignment problem as plain data, and its construction from the LMCP inputs.

The solver, the benchmark and the tests all work on :class:`Instance`; only
:func:`from_messages` knows about UniqueAutomationRequest, TaskPlanOptions and
AssignmentCostMatrix.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from services.assignment.algebra import (
    AlgebraError,
    Atom,
    Node,
    TaskComposition,
    atoms,
    drop_alternatives,
    mission_formula,
    substitute,
)
from services.assignment.formula import Formula
from services.assignment.travel import (
    START,
    TravelView,
    VehicleTravel,
    tables_from_dict,
    vehicle_tables,
)
from services.messages import uxtask
from services.messages.columns import StructColumns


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
    :data:`START`) to option index ``to``; a missing or negative entry means no route.
    ``travel_rows[vi]`` holds the same legs of ``vehicles[vi]`` as a dense table (built from
    ``travel`` when not given)."""

    vehicles: list[int]
    options: list[Option]
    root: Node
    travel: Mapping[tuple[int, int, int], int]
    travel_rows: list[VehicleTravel] | None = None
    formula: Formula = field(init=False)

    def __post_init__(self) -> None:
        self.formula = Formula(self.root, {i: i for i in range(len(self.options))})
        if self.travel_rows is None:
            self.travel_rows = tables_from_dict(self.vehicles, len(self.options), self.travel)


def _reached_options(
    options: Sequence[Option], root: Node, reached: set[tuple[int, int]]
) -> tuple[list[Option], dict[tuple[int, int], int], Node]:
    """The options kept (named by the formula, and not an alternative no vehicle has a leg
    into), their index by key, and the formula over those indices."""
    root = drop_alternatives(root, lambda a: a.key not in reached)
    used = {a.key for a in atoms(root)}
    kept = [o for o in options if (o.task, o.option) in used]
    index = {(o.task, o.option): i for i, o in enumerate(kept)}
    return kept, index, substitute(root, lambda a: Atom(index[a.key], a.position))


def build(
    vehicles: Sequence[int],
    options: Sequence[Option],
    root: Node,
    travel: Mapping[tuple[int, tuple[int, int] | None, tuple[int, int]], int],
) -> Instance:
    """An instance from option keys: ``root`` atoms and ``travel`` use ``(TaskID, OptionID)``
    (``None`` as "from" for the vehicle's start). Options the formula never names are left out
    (a task missing from TaskRelationships is never assigned), and so is an alternative no
    vehicle has a leg into (no vehicle can ever fly it): the cost matrix gives an option that
    only repeats another one (same ends, cost and vehicles) no entries. Legs of vehicles not
    in ``vehicles`` are left out too."""
    fleet = set(vehicles)
    reached = {b for (v, _, b), t in travel.items() if t >= 0 and v in fleet}
    kept, index, indexed = _reached_options(options, root, reached)
    legs: dict[tuple[int, int, int], int] = {}
    for (v, a, b), t in travel.items():
        if t < 0 or v not in fleet or b not in index or (a is not None and a not in index):
            continue
        legs[(v, START if a is None else index[a], index[b])] = int(t)
    return Instance(list(vehicles), kept, indexed, legs)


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
    cm = matrix.CostMatrix
    if not isinstance(cm, StructColumns):  # a plain list, e.g. read back from a log
        cm = StructColumns.from_objects(uxtask.TaskOptionCost, cm)
    return _from_columns(request, options, root, cm.columns)


def _from_columns(
    request: uxtask.UniqueAutomationRequest,
    options: list[Option],
    root: Node,
    cols: dict[str, np.ndarray],
) -> Instance:
    """The instance over the matrix's columns, with the same options, formula and legs that
    :func:`build` makes of the matrix as a dict (a later entry for the same leg wins)."""
    vid = cols["VehicleID"]
    # the collector writes each vehicle's entries together: work on runs of one vehicle
    change = np.flatnonzero(vid[1:] != vid[:-1]) + 1
    starts = np.concatenate([[0], change]) if len(vid) else change
    runs = vid[starts]
    seen, first = np.unique(runs, return_index=True)
    vehicles = seen[np.argsort(first)].tolist()
    requested = list(request.OriginalRequest.EntityList)
    if requested:
        vehicles = [v for v in vehicles if v in requested]
    if not vehicles:
        raise InputError("the AssignmentCostMatrix names no vehicle of the request")
    order = {v: i for i, v in enumerate(vehicles)}
    run_vi = np.array([order.get(v, -1) for v in runs.tolist()], dtype=np.int64)
    vi = np.repeat(run_vi, np.diff(np.append(starts, len(vid))))  # in vehicles; -1: not
    in_fleet = vi >= 0
    lookup = _KeyLookup(options)
    to = lookup(cols["DestinationTaskID"], cols["DestinationTaskOption"])
    from_start = (cols["IntialTaskID"] == 0) & (cols["IntialTaskOption"] == 0)
    frm = lookup(cols["IntialTaskID"], cols["IntialTaskOption"])
    ms = cols["TimeToGo"]
    hit = np.zeros(len(options) + 1, dtype=bool)  # the last: "no option" (-1)
    hit[to[in_fleet & (ms >= 0)]] = True
    hit = np.flatnonzero(hit[:-1])
    reached = {(options[k].task, options[k].option) for k in hit.tolist()}
    kept, index, indexed = _reached_options(options, root, reached)
    renumber = np.array([index.get((o.task, o.option), -1) for o in options] + [-1])
    to = renumber[to]  # position in options -> in kept (-1 stays -1: the appended entry)
    frm = np.where(from_start, START, np.where(frm >= 0, renumber[frm], -1))
    ok = in_fleet & (to >= 0) & (from_start | (frm >= 0))
    tables = vehicle_tables(len(kept), len(vehicles), vi[ok], frm[ok], to[ok], ms[ok])
    return Instance(vehicles, kept, indexed, TravelView(vehicles, tables), tables)


class _KeyLookup:
    """Vectorised ``(TaskID, OptionID) → position in options``, -1 where none."""

    def __init__(self, options: Sequence[Option]) -> None:
        tasks = np.array([o.task for o in options], dtype=np.int64)
        opts = np.array([o.option for o in options], dtype=np.int64)
        self.low = int(opts.min(initial=0))
        self.width = int(opts.max(initial=0)) - self.low + 1
        self.big = int(np.abs(tasks).max(initial=0)) >= 2**62 // self.width
        self.pairs = {(o.task, o.option): i for i, o in enumerate(options)}
        code = tasks * self.width + (opts - self.low)
        self.order = np.argsort(code)
        self.codes = code[self.order]

    def __call__(self, task: np.ndarray, option: np.ndarray) -> np.ndarray:
        if self.big:  # codes could overflow: look the distinct pairs up one by one
            pairs, back = np.unique(np.stack([task, option], 1), axis=0, return_inverse=True)
            found = [self.pairs.get((a, b), -1) for a, b in pairs.tolist()]
            return np.array(found, dtype=np.int64)[back.reshape(-1)]
        if not len(self.codes):
            return np.full(len(task), -1, dtype=np.int64)
        shifted = option - self.low
        fits = (shifted >= 0) & (shifted < self.width) & (np.abs(task) < 2**62 // self.width)
        code = np.where(fits, task * self.width + shifted, 0)
        at = np.searchsorted(self.codes, code).clip(0, len(self.codes) - 1)
        return np.where(fits & (self.codes[at] == code), self.order[at], -1)


__all__ = ["START", "AlgebraError", "Instance", "InputError", "Option", "build", "from_messages"]
