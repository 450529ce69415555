"""The collector's cost matrix: which legs to ask the planners for, and the AssignmentCostMatrix
built from their answers.

The search can only use legs between options a vehicle may fly, so only those are asked, and
each at most once:

- *Equivalent options share one column.* Our planners cost a leg by its end positions, the
  region and the vehicle's speed only; StartHeading / EndHeading are not read (see
  ``visibility_planner`` and ``osm_planner``; FastPlan is a straight line). So in a task whose
  options are pure alternatives (no "." or "|" in its Composition), options with the same start
  and end (lat, lon, alt, altitude type), Cost and EligibleEntities cost the same on every leg:
  the first of each such group (message order) stands for it and the others get no entries
  (the assignment leaves out options nothing reaches).
- *Vehicles that plan alike share legs.* Option→option legs depend on the vehicle only through
  what the planner reads of it (kind, NominalSpeed, MaxBankAngle), so vehicles with the same
  :func:`plan_key` form a group whose first vehicle's RoutePlanRequest carries the group's
  option→option legs, asked once per pair of places (options of many vehicles, or of one task,
  often share where they start and end); every vehicle's request carries its own start→option
  legs. Each vehicle's TaskOptionCost entries are read from its group's answers.
- *Dominated options* (``dominance``) may be dropped from a vehicle's options before the
  matrix legs are asked.

The matrix is built as columns (:class:`StructColumns`), vectorised over each vehicle's options.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass, field

import numpy as np

from services.distinct import distinct
from services.gc_pause import gc_paused
from services.messages import cmasi, route, uxtask
from services.messages.columns import StructColumns
from services.routing.leg_columns import RouteLegs

OptionKey = tuple[int, int]  # (TaskID, OptionID)


def pure_alternatives(plan: uxtask.TaskPlanOptions) -> bool:
    """True if no two options of the task are ever flown one after the other."""
    return not any(c in plan.Composition for c in ".|")


def _place(p: cmasi.Location3D) -> tuple:
    return (p.Latitude, p.Longitude, p.Altitude, p.AltitudeType)


def kept_options(plan: uxtask.TaskPlanOptions) -> list[uxtask.TaskOption]:
    """The options that get matrix entries: the first of each group of equivalent ones when
    the task's options are pure alternatives, else all of them."""
    if not pure_alternatives(plan):
        return list(plan.Options)
    seen: set[tuple] = set()
    kept = []
    for o in plan.Options:
        key = (
            _place(o.StartLocation),
            _place(o.EndLocation),
            o.Cost,
            frozenset(o.EligibleEntities),
        )
        if key not in seen:
            seen.add(key)
            kept.append(o)
    return kept


def plan_key(vid: int, cfg: cmasi.EntityConfiguration | None) -> Hashable:
    """What a route planner reads of a vehicle to cost a leg: equal keys, equal costs."""
    if cfg is None:
        return ("unknown", vid)  # the planner refuses it: keep its answer its own
    bank = None
    if isinstance(cfg, cmasi.AirVehicleConfiguration):
        bank = cfg.NominalFlightProfile.MaxBankAngle
    return (type(cfg).__name__, cfg.NominalSpeed, bank)


@dataclass
class VehicleLegs:
    """One vehicle's part of the matrix: where it starts, its options and its group."""

    vehicle: int
    group: int
    start: cmasi.Location3D
    heading: float
    options: list[uxtask.TaskOption]
    starts: list[int] = field(default_factory=list)  # RouteID of the leg start → options[k]


@dataclass
class GroupPairs:
    """The option→option legs of one group: ``keys`` (sorted) are ``end * places + start``
    place pairs, ``ids[i]`` the RouteID asked for ``keys[i]``."""

    keys: np.ndarray
    ids: np.ndarray


@dataclass
class MatrixJob:
    """A UniqueAutomationRequest whose legs are being planned."""

    request: uxtask.UniqueAutomationRequest
    chained: set[int] = field(default_factory=set)  # tasks whose options follow each other
    share: bool = True
    vehicles: list[VehicleLegs] = field(default_factory=list)
    members: list[list[VehicleLegs]] = field(default_factory=list)  # per group, in order
    pairs: list[GroupPairs] = field(default_factory=list)  # per group
    ends: dict[OptionKey, int] = field(default_factory=dict)  # place index of an option's end
    starts: dict[OptionKey, int] = field(default_factory=dict)  # ... and of its start
    places: list[tuple[cmasi.Location3D, float]] = field(default_factory=list)
    plan_ids: set[int] = field(default_factory=set)
    costs: dict[int, int] = field(default_factory=dict)
    pruning: bool = False  # the dominance legs are out; the matrix legs are not asked yet
    near: list[dict[tuple[int, int], int]] = field(default_factory=list)  # dominance legs

    def follows(self, a: uxtask.TaskOption, b: uxtask.TaskOption) -> bool:
        """Whether b may be flown right after a (options of one task only if it chains them)."""
        return a is not b and (a.TaskID != b.TaskID or a.TaskID in self.chained)


def prepare(
    job: MatrixJob,
    vehicles: Sequence[tuple[int, Hashable, cmasi.Location3D, float]],
    options: Sequence[uxtask.TaskOption],
    share: bool = True,
) -> None:
    """Give ``job`` its vehicles, given as (id, plan key, start, heading), each with the
    options it may fly, their groups and the places options start and end at. With ``share``
    off every vehicle is its own group."""
    job.share = share
    groups: dict[Hashable, int] = {}
    for vid, key, start, heading in vehicles:
        g = groups.setdefault(key if share else ("vehicle", vid), len(groups))
        if g == len(job.members):
            job.members.append([])
        mine = [o for o in options if not o.EligibleEntities or vid in o.EligibleEntities]
        legs = VehicleLegs(vid, g, start, heading, mine)
        job.vehicles.append(legs)
        job.members[g].append(legs)
    _index_places(job, options, share)


def plan_requests(
    job: MatrixJob,
    vehicles: Sequence[tuple[int, Hashable, cmasi.Location3D, float]],
    options: Sequence[uxtask.TaskOption],
    next_id: Callable[[], int],
    share: bool = True,
) -> list[route.RoutePlanRequest]:
    """:func:`prepare` then :func:`matrix_requests`: every leg of the matrix in one round."""
    prepare(job, vehicles, options, share)
    return matrix_requests(job, next_id)


def matrix_requests(job: MatrixJob, next_id: Callable[[], int]) -> list[route.RoutePlanRequest]:
    """The cost-only RoutePlanRequests (unclaimed) of the matrix legs of the vehicles' options,
    their RouteRequests as :class:`RouteLegs` over the job's places (plus, for each vehicle,
    its own start and its options' own starts, which its start legs end at)."""
    ar = job.request.OriginalRequest
    for v in job.vehicles:
        v.starts = [next_id() for _ in v.options]
    with gc_paused():
        pair_legs = [_group_pairs(job, group, next_id) for group in job.members]
    requests = []
    n_places = len(job.places)
    for v in job.vehicles:
        own = len(v.options)
        places = [*job.places, (v.start, v.heading)]
        places += [(o.StartLocation, o.StartHeading) for o in v.options]
        ids, start, end = [v.starts], [np.full(own, n_places)], [n_places + 1 + np.arange(own)]
        if job.members[v.group][0] is v:
            pair_ids, p, q = pair_legs[v.group]
            ids.append(pair_ids)
            start.append(p)
            end.append(q)
        legs = RouteLegs(places, *(np.concatenate(c) for c in (ids, start, end)))
        if len(legs):
            requests.append(
                route.RoutePlanRequest(
                    VehicleID=v.vehicle,
                    OperatingRegion=ar.OperatingRegion,
                    RouteRequests=legs,
                    IsCostOnlyRequest=True,  # the matrix needs costs only
                )
            )
    return requests


def _index_places(job: MatrixJob, options: Sequence[uxtask.TaskOption], share: bool) -> None:
    """Number the distinct places options start and end at (first location and heading seen
    stand for a place: planners read neither the heading nor anything but the position).
    Without ``share`` every option's start and end is a place of its own."""
    index: dict[tuple, int] = {}

    def place(p: cmasi.Location3D, h: float) -> int:
        key = _place(p) if share else (len(index),)
        i = index.get(key)
        if i is None:
            i = index[key] = len(job.places)
            job.places.append((p, h))
        return i

    for o in options:
        key = (o.TaskID, o.OptionID)
        job.ends[key] = place(o.EndLocation, o.EndHeading)
        job.starts[key] = place(o.StartLocation, o.StartHeading)


@dataclass
class _Columns:
    """A vehicle's options as arrays: task, option id, end place, start place."""

    task: np.ndarray
    option: np.ndarray
    end: np.ndarray
    start: np.ndarray


def _columns(job: MatrixJob, options: Sequence[uxtask.TaskOption]) -> _Columns:
    keys = [(o.TaskID, o.OptionID) for o in options]
    return _Columns(
        np.array([k[0] for k in keys], dtype=np.int64),
        np.array([k[1] for k in keys], dtype=np.int64),
        np.array([job.ends[k] for k in keys], dtype=np.int64),
        np.array([job.starts[k] for k in keys], dtype=np.int64),
    )


def _follow_pairs(job: MatrixJob, cols: _Columns) -> tuple[np.ndarray, np.ndarray]:
    """(a, b) index pairs of options where b may follow a, in a-major order."""
    same = cols.task[:, None] == cols.task[None, :]
    allow = ~same
    if job.chained:
        chained = np.isin(cols.task, np.fromiter(job.chained, dtype=np.int64))
        allow |= same & chained[:, None]
        np.fill_diagonal(allow, False)
    return np.nonzero(allow)


def _group_pairs(
    job: MatrixJob, group: list[VehicleLegs], next_id: Callable[[], int]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The legs between places the group's options end at and places they start at, once each
    for the group (options of many vehicles often share places: an area's sweep starts). Only
    place pairs some vehicle's own options join are asked, and their RouteIDs go to
    ``job.pairs``; the few that join only options of one task come along unused. Returns the
    legs as (RouteIDs, end place, start place) arrays."""
    n_places = len(job.places)
    shapes: dict[tuple[bytes, bytes], np.ndarray] = {}
    for v in group:
        cols = _columns(job, v.options)
        if not job.share:  # the full matrix: exactly the option pairs the vehicle may fly
            a, b = _follow_pairs(job, cols)
            shapes[(b"", b"")] = cols.end[a] * n_places + cols.start[b]
            continue
        ends, starts = distinct(cols.end), distinct(cols.start)
        shape = (ends.tobytes(), starts.tobytes())
        if shape not in shapes:
            shapes[shape] = (ends[:, None] * n_places + starts[None, :]).ravel()
    keys = distinct(np.concatenate([*shapes.values(), np.empty(0, dtype=np.int64)]))
    ids = np.fromiter((next_id() for _ in range(len(keys))), dtype=np.int64, count=len(keys))
    job.pairs.append(GroupPairs(keys, ids))
    width = max(n_places, 1)
    return ids, keys // width, keys % width


def answers(job: MatrixJob, ids: np.ndarray) -> np.ndarray:
    """The RouteCost answered for each RouteID of ``ids`` (-1 where none came back)."""
    got = job.costs
    return np.fromiter((got.get(r, -1) for r in ids.tolist()), dtype=np.int64, count=len(ids))


def cost_matrix(job: MatrixJob) -> tuple[uxtask.AssignmentCostMatrix, list[str]]:
    """The AssignmentCostMatrix of a finished job (per vehicle: its start legs, then its
    option→option legs in option order) and the legs without a route, as the status names them."""
    ar = job.request.OriginalRequest
    costs = _entries(job)
    cols = costs.columns
    no_route = np.flatnonzero(cols["TimeToGo"] < 0)
    fields = ("VehicleID", "IntialTaskID", "IntialTaskOption")
    fields += ("DestinationTaskID", "DestinationTaskOption")
    missing = [
        "V[{}]({},{})-({},{})\n".format(*row)
        for row in zip(*(cols[f][no_route].tolist() for f in fields), strict=True)
    ]
    matrix = uxtask.AssignmentCostMatrix(
        CorrespondingAutomationRequestID=job.request.RequestID,
        TaskLevelRelationship=ar.TaskRelationships,
        TaskList=list(ar.TaskList),
        OperatingRegion=ar.OperatingRegion,
        CostMatrix=costs,  # type: ignore[arg-type]  # a Sequence of TaskOptionCost
    )
    return matrix, missing


def _entries(job: MatrixJob) -> StructColumns[uxtask.TaskOptionCost]:
    """Every vehicle's TaskOptionCost entries, read from its group's answers."""
    n_places = len(job.places)
    group_costs = [answers(job, p.ids) for p in job.pairs]
    parts: dict[str, list[np.ndarray]] = {
        k: []
        for k in ("VehicleID", "IntialTaskID", "IntialTaskOption")
        + ("DestinationTaskID", "DestinationTaskOption", "TimeToGo")
    }
    for v in job.vehicles:
        cols = _columns(job, v.options)
        a, b = _follow_pairs(job, cols)
        pairs = job.pairs[v.group]
        at = np.searchsorted(pairs.keys, cols.end[a] * n_places + cols.start[b])
        zeros = np.zeros(len(v.options), dtype=np.int64)
        parts["VehicleID"].append(np.full(len(v.options) + len(a), v.vehicle, dtype=np.int64))
        parts["IntialTaskID"] += [zeros, cols.task[a]]
        parts["IntialTaskOption"] += [zeros, cols.option[a]]
        parts["DestinationTaskID"] += [cols.task, cols.task[b]]
        parts["DestinationTaskOption"] += [cols.option, cols.option[b]]
        starts = answers(job, np.array(v.starts, dtype=np.int64))
        parts["TimeToGo"] += [starts, group_costs[v.group][at]]
    return StructColumns(
        uxtask.TaskOptionCost,
        **{k: np.concatenate([*c, np.empty(0, dtype=np.int64)]) for k, c in parts.items()},
    )
