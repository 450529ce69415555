"""Dense cost tables for one instance and the two cost functions.

Lists of lists indexed by vehicle position and option index are several times faster than the
instance's dict in the search's inner loop; ``None`` marks a leg with no route.
"""

from __future__ import annotations

from collections.abc import Sequence

from services.assignment.problem import START, Instance

MINMAX = "MINMAX"
CUMULATIVE = "CUMULATIVE"
INF = float("inf")


def cost_function(name: str) -> str:
    """The original's rule: ``CUMULATIVE`` if so spelled, anything else is MINMAX."""
    return CUMULATIVE if name.strip().upper() == CUMULATIVE else MINMAX


class Tables:
    """``tt[v][frm][k]`` travel (``frm == n`` is the start), ``cost[k]``, eligibility, minima."""

    def __init__(self, inst: Instance, function: str = MINMAX):
        self.inst = inst
        self.function = cost_function(function)
        self.V = len(inst.vehicles)
        self.n = n = len(inst.options)
        self.start = n
        self.cost = [o.cost for o in inst.options]
        self.tt: list[list[list[int | None]]] = []
        for v in inst.vehicles:
            rows: list[list[int | None]] = [[None] * n for _ in range(n + 1)]
            for k, o in enumerate(inst.options):
                if not o.allows(v):
                    continue
                for frm in range(-1, n):
                    t = inst.travel.get((v, frm, k))
                    if t is not None and frm != k:
                        rows[n if frm == START else frm][k] = t
            self.tt.append(rows)
        # least time a vehicle can add by doing k (travel in from anywhere, plus on-task time)
        self.inmin: list[list[float]] = []
        for vi in range(self.V):
            row = []
            for k in range(n):
                ins = [r[k] for r in self.tt[vi] if r[k] is not None]
                row.append(min(ins) + self.cost[k] if ins else INF)
            self.inmin.append(row)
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
