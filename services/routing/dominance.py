"""Options a vehicle never needs: dominated alternatives of one task.

In a task whose options are pure alternatives, option o of a vehicle is dominated by option q
of the same task that the vehicle may also fly when

    Cost(q) + T(start_o → start_q) + T(end_q → end_o) + 3 <= Cost(o)

(T: the planned route time in ms). Flying q in o's place reaches q's start no later than o's
start plus T(start_o → start_q) and leaves q's end for the next place no later than o's end
would, plus T(end_q → end_o), by the triangle inequality of shortest paths; the 3 ms cover
the truncation of the three legs to whole ms. So no vehicle is ever later and the optimum is
kept. A dominator has strictly less Cost, so options are taken cheapest first and one is only
dropped for a dominator that stays: every dropped option has a kept one to stand for it.

The legs T come from a first round of cost-only RoutePlanRequests per planning group, asked
only for tasks whose options start or end at several places.
"""

from __future__ import annotations

from collections.abc import Callable

from services.messages import route, uxtask
from services.routing.cost_matrix import MatrixJob, VehicleLegs

MARGIN_MS = 3


def _pure_tasks(job: MatrixJob, v: VehicleLegs) -> dict[int, list[int]]:
    """Indices of the vehicle's options per pure-alternatives task with several of them."""
    by_task: dict[int, list[int]] = {}
    for k, o in enumerate(v.options):
        if o.TaskID not in job.chained:
            by_task.setdefault(o.TaskID, []).append(k)
    return {t: ks for t, ks in by_task.items() if len(ks) > 1}


def dominance_requests(job: MatrixJob, next_id: Callable[[], int]) -> list[route.RoutePlanRequest]:
    """The legs between the starts, and between the ends, of each task's options (once per
    group and pair of distinct places), as unclaimed cost-only requests of the group's first
    vehicle; their RouteIDs go to ``job.near``."""
    ar = job.request.OriginalRequest
    requests = []
    for group in job.members:
        needed: set[tuple[int, int]] = set()
        for v in group:
            for ks in _pure_tasks(job, v).values():
                keys = [(v.options[k].TaskID, v.options[k].OptionID) for k in ks]
                for places in ({job.starts[x] for x in keys}, {job.ends[x] for x in keys}):
                    needed.update((p, q) for p in places for q in places if p != q)
        near = {pq: next_id() for pq in sorted(needed)}
        job.near.append(near)
        if not near:
            continue
        legs = [
            route.RouteConstraints(
                RouteID=rid,
                StartLocation=job.places[p][0],
                StartHeading=job.places[p][1],
                EndLocation=job.places[q][0],
                EndHeading=job.places[q][1],
            )
            for (p, q), rid in near.items()
        ]
        requests.append(
            route.RoutePlanRequest(
                VehicleID=group[0].vehicle,
                OperatingRegion=ar.OperatingRegion,
                RouteRequests=legs,
                IsCostOnlyRequest=True,
            )
        )
    return requests


def drop_dominated(job: MatrixJob) -> int:
    """Take the dominated options out of every vehicle's options (order kept); how many went."""
    dropped = 0
    for group, near in zip(job.members, job.near, strict=True):
        keys: dict[int, set[tuple[int, int]]] = {}  # per task, the group's options before any go
        for v in group:
            for o in v.options:
                keys.setdefault(o.TaskID, set()).add((o.TaskID, o.OptionID))
        tables: dict[int, _TaskLegs] = {}
        for v in group:
            gone: set[int] = set()
            for task, ks in _pure_tasks(job, v).items():
                legs = tables.get(task)
                if legs is None:
                    legs = tables[task] = _TaskLegs(job, near, keys[task])
                opts = [v.options[k] for k in ks]
                gone.update(ks[i] for i in legs.dominated(job, opts))
            if gone:
                dropped += len(gone)
                v.options = [o for k, o in enumerate(v.options) if k not in gone]
    return dropped


class _TaskLegs:
    """The answered legs between the starts, and between the ends, of one task's options
    in one group: ms, 0 from a place to itself, -1 where there is no route."""

    def __init__(
        self, job: MatrixJob, near: dict[tuple[int, int], int], keys: set[tuple[int, int]]
    ) -> None:
        self.starts, self.to_start = self._table(job, near, {job.starts[k] for k in keys})
        self.ends, self.to_end = self._table(job, near, {job.ends[k] for k in keys})

    @staticmethod
    def _table(
        job: MatrixJob, near: dict[tuple[int, int], int], places: set[int]
    ) -> tuple[dict[int, int], list[list[int]]]:
        order = sorted(places)
        got = job.costs
        times = [[0 if p == q else got.get(near.get((p, q), -1), -1) for q in order] for p in order]
        return {p: i for i, p in enumerate(order)}, times

    def dominated(self, job: MatrixJob, opts: list[uxtask.TaskOption]) -> list[int]:
        """Positions in ``opts`` of the options a kept cheaper option of the list dominates.
        Plain loops: a task has a few options (a line two), where array operations cost more
        than they save (12 ms of 2 x 72 lines' plan)."""
        keys = [(o.TaskID, o.OptionID) for o in opts]
        s = [self.starts[job.starts[k]] for k in keys]
        e = [self.ends[job.ends[k]] for k in keys]
        cost = [int(o.Cost) for o in opts]
        kept: list[int] = []
        out = []
        for o in sorted(range(len(opts)), key=cost.__getitem__):  # cheapest first, stable
            from_start, into_end = self.to_start[s[o]], e[o]
            for q in kept:
                # o's place in a route taken by q instead, o's own time included
                to_q, back = from_start[s[q]], self.to_end[e[q]][into_end]
                if to_q >= 0 and back >= 0 and cost[q] + to_q + back + MARGIN_MS <= cost[o]:
                    out.append(o)
                    break
            else:
                kept.append(o)
        return out
