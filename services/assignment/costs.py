"""Dense cost tables for one instance and the two cost functions.

Lists of lists indexed by vehicle position and option index are several times faster than the
instance's dict in the search's inner loop; ``None`` marks a leg with no route.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np

from services.assignment.problem import Instance

MINMAX = "MINMAX"
CUMULATIVE = "CUMULATIVE"
INF = float("inf")


def cost_function(name: str) -> str:
    """The original's rule: ``CUMULATIVE`` if so spelled, anything else is MINMAX."""
    return CUMULATIVE if name.strip().upper() == CUMULATIVE else MINMAX


def _legs_of_tables(tables: Sequence, n: int) -> Iterator[tuple[int, int, int, int]]:
    """``(vehicle position, from row, to, ms)`` of the per-vehicle dense tables (``-1``: no
    leg), a vehicle's start last."""
    for vi, tab in enumerate(tables):
        options = tab.options.tolist()
        frm_of = [*options, n]  # table row -> Tables row
        times = tab.times
        rows, cols = np.nonzero(times >= 0)
        for i, j, t in zip(rows.tolist(), cols.tolist(), times[rows, cols].tolist(), strict=True):
            yield vi, frm_of[i], options[j], t


class Tables:
    """``tt[v][frm][k]`` travel (``frm == n`` is the start), ``cost[k]``, eligibility, minima."""

    def __init__(self, inst: Instance, function: str = MINMAX):
        self.inst = inst
        self.function = cost_function(function)
        self.V = len(inst.vehicles)
        self.n = n = len(inst.options)
        self.start = n
        self.cost = [o.cost for o in inst.options]
        # one pass over the instance's per-vehicle tables (not n^2 x V lookups), the minima
        # taken on the way. A row stays the
        # shared all-None row until a leg from it exists (areas of other vehicles never get
        # one), which saves most of the memory on big fleets
        no_legs: list[int | None] = [None] * n
        self.tt: list[list[list[int | None]]] = [[no_legs] * (n + 1) for _ in inst.vehicles]
        into = [[INF] * n for _ in inst.vehicles]
        allowed = [[o.allows(v) for o in inst.options] for v in inst.vehicles]
        for vi, f, k, t in _legs_of_tables(inst.travel_rows, n):
            if f == k or not allowed[vi][k]:
                continue
            row = self.tt[vi][f]
            if row is no_legs:
                row = self.tt[vi][f] = [None] * n
            row[k] = t
            if t < into[vi][k]:
                into[vi][k] = t
        # least time a vehicle can add by doing k (travel in from anywhere, plus on-task time)
        self.inmin: list[list[float]] = [
            [m + c for m, c in zip(row, self.cost, strict=True)] for row in into
        ]
        self.incmin: list[float] = [
            min((self.inmin[vi][k] for vi in range(self.V)), default=INF) for k in range(n)
        ]

    # -- routes ------------------------------------------------------------------------------
    def route_time(self, vi: int, route: Sequence[int]) -> float:
        """Finish time of vehicle ``vi`` flying ``route`` (INF if a leg has no route)."""
        rows, t, prev = self.tt[vi], 0, self.start
        for k in route:
            leg = rows[prev][k]
            if leg is None:
                return INF
            t += leg + self.cost[k]
            prev = k
        return t

    def finishes(self, routes: Sequence[Sequence[int]]) -> list[float]:
        """Finish time of each vehicle flying its route of ``routes`` (in vehicle order)."""
        return [self.route_time(vi, r) for vi, r in enumerate(routes)]

    def times(self, vi: int, route: Sequence[int]) -> list[int]:
        """Completion time of each option of ``route`` (TaskAssignment.TimeTaskCompleted)."""
        rows, t, prev, out = self.tt[vi], 0, self.start, []
        for k in route:
            t += rows[prev][k] + self.cost[k]
            out.append(t)
            prev = k
        return out

    def objective(self, finish: Sequence[float]) -> float:
        if self.function == MINMAX:
            return max(finish, default=0)
        return sum(finish)

    def score(self, finish: Sequence[float]) -> tuple[float, float]:
        """Objective first, the other function second: ties on a MINMAX plateau go to the
        plan with less total flying, which local search needs to make progress."""
        mx, total = max(finish, default=0), sum(finish)
        return (mx, total) if self.function == MINMAX else (total, mx)
