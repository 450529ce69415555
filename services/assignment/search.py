"""Branch and bound over assignments (uxas-services §3), pure: no bus, no messages.

The tree is the original's: a node extends the shared list of assigned options by one option the
algebra allows, given to one vehicle; children are tried cheapest first, so the first dive is the
greedy answer. What differs:

- MINMAX and CUMULATIVE are both honoured (the C++ build always used MINMAX);
- nodes are pruned on a lower bound, not only on their own cost: for CUMULATIVE the time
  already flown plus the least added time of every option still needed; for MINMAX also that
  total shared over the vehicles, and for every still-needed option group the earliest any
  vehicle could finish it;
- two orders of the same per-vehicle plans are one plan: steps of different vehicles that
  commute are taken in order of the time each vehicle starts them (ties by vehicle), so after
  vehicle u's step from time t, another vehicle v with (T_v, v) < (t, u) may only take an
  option that was not already allowed before that step;
- the first dive is the original's (no reduction), so its greedy answer is the original's; if
  it meets only dead ends for a while it gives way to the reduced tree, which is complete;
- every new incumbent is polished by local search, which makes the bound bite early; with a
  time budget, a tree not exhausted in its first 5 % (small instances usually are, and then
  the search stops there, proven) gives way to iterated local search (ruin and recreate)
  until 95 %, then the tree is searched again with that incumbent (a proof needs this last
  search to finish); :func:`default_budget_s` scales the budget with the instance;
- ``node_limit > 0`` stops as the original does (once that many nodes exist and an assignment
  is known), 0 means no limit; ``time_budget_s`` bounds wall time via an injectable clock;
- with a ``walker`` (:mod:`services.assignment.walker`) a helper walks a second chain, seeded
  apart, from the same incumbent on another core for the same time, and the better answer wins
  (the search's own on a tie).

The search is deterministic but for where its clock says time is up. ``Result.cuts`` records
that: for each phase the budget ended, the count of clock readings at that moment and the phase's
limit (``Result.helper.cuts`` the same for the helper's chain). ``CutClock(cuts)`` replays them,
and ``replay_helper`` walks the helper's chain in-process after the search's own, so the same
search stops at the same points on any machine at any speed (``gcs replay`` uses it).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

from services.assignment.costs import INF, MINMAX, Tables
from services.assignment.cuts import Helper
from services.assignment.local import LocalSearch, trace
from services.assignment.problem import Instance
from services.assignment.walk_phase import WalkPhase
from services.assignment.walker import Walker

_INFO_CACHE_LIMIT = 200_000
_DIVE_NODES = 50_000  # a first dive that finds nothing in this many nodes gives way
TREE_SHARE, ILS_SHARE = 0.05, 0.95  # of the budget: tree until, then local search until
_BUDGET_PER_PAIR_S = 0.001  # default budget per (option, eligible vehicle) pair
_BUDGET_MIN_S, _BUDGET_MAX_S = 0.3, 10.0
_SMOOTH_FLEET = 2  # vehicles at most for which the walks use a smoothed score
_SMOOTH_WEIGHT = 1.0  # its weight of the longest finish against the total


def _bits(mask: int) -> list[int]:
    """The set bits of ``mask``, least first."""
    out = []
    while mask:
        low = mask & -mask
        out.append(low.bit_length() - 1)
        mask ^= low
    return out


def default_budget_s(inst: Instance) -> float:
    """A budget that grows with the instance: 1 ms per option and vehicle it may go to, between
    0.3 s and 10 s. Small instances usually finish the tree (and stop) well inside it. (On the
    scale benchmark's 2 x 72 lines, 2 ms a pair won 1-4 % more, both far under OR-Tools' 10 s,
    for a third of `gcs plan`'s time.)"""
    nv = len(inst.vehicles)
    pairs = sum(
        len(set(o.eligible) & set(inst.vehicles)) if o.eligible else nv for o in inst.options
    )
    return min(_BUDGET_MAX_S, max(_BUDGET_MIN_S, _BUDGET_PER_PAIR_S * pairs))


@dataclass(frozen=True, slots=True)
class Assigned:
    task: int
    option: int
    vehicle: int
    completed: int  # ms from plan start


@dataclass
class Result:
    """The best assignment found and how the search went.

    ``optimal`` is True only when the whole tree was explored (nothing stopped the search);
    then ``cost is None`` means proven infeasible."""

    cost: int | None
    optimal: bool
    nodes: int
    seconds: float
    greedy_cost: int | None = None
    complete: int = 0
    stopped: str = ""  # "", "nodes" or "time"
    sequence: list[Assigned] = field(default_factory=list)
    routes: dict[int, list[Assigned]] = field(default_factory=dict)
    reason: str = ""
    cuts: list[tuple[int, float]] = field(default_factory=list)  # (clock reading, limit s)
    helper: Helper | None = None  # the second chain of walks, if one ran


def solve(
    inst: Instance,
    function: str = MINMAX,
    node_limit: int = 0,
    time_budget_s: float | None = 1.0,
    time_source: Callable[[], float] = time.perf_counter,
    improve: bool = True,
    walker: Walker | None = None,
    replay_helper: Helper | None = None,
) -> Result:
    """Search ``inst``; ``time_budget_s`` None or ≤ 0 means no wall-time limit. ``walker`` may
    run a second chain of walks; ``replay_helper`` (a logged ``Result.helper``) walks that chain
    again in-process, where the logged run stopped it."""
    search = _Search(inst, function, node_limit, time_budget_s, time_source, improve)
    search.walker, search.replay_helper = walker, replay_helper
    return search.run()


class _Search(WalkPhase):
    def __init__(
        self,
        inst: Instance,
        function: str,
        node_limit: int,
        time_budget_s: float | None,
        time_source: Callable[[], float],
        improve: bool,
    ):
        self.tb = Tables(inst, function)
        self.minmax = self.tb.function == MINMAX
        self.formula = inst.formula
        self.node_limit = node_limit
        self.budget = time_budget_s if time_budget_s and time_budget_s > 0 else None
        self.clock = time_source
        self.readings = 0
        self.cuts: list[tuple[int, float]] = []
        self.t0 = self._read()
        self.limit = self.budget
        self.walker: Walker | None = None
        self.replay_helper: Helper | None = None
        self.helper: Helper | None = None
        self.local = LocalSearch(self.tb, self._out_of_time) if improve else None
        # two vehicles: a share of the walks' rounds descend on a blend of longest finish and total
        # first (LocalSearch.smooth); on the benchmark fleets of 4 and 8 it cost more than it won
        few = self.minmax and 1 < self.tb.V <= _SMOOTH_FLEET
        self.smooth = _SMOOTH_WEIGHT if few else None
        self.nodes = 0
        self.complete = 0
        self.stopped = ""
        self.best: float = INF
        self.greedy: float | None = None
        self.best_routes: list[list[int]] | None = None
        self.best_trace: list[tuple[int, int]] = []
        self.T = [0] * self.tb.V
        self.last = [self.tb.start] * self.tb.V
        self.path: list[tuple[int, int]] = []
        self.reduce = True
        self.dive_nodes = 0
        self._info: dict[int, tuple[tuple[int, ...], int, int, list[list[float]]]] = {}
        self._group_rows: dict[int, list[float]] = {}  # group mask -> least time per vehicle

    def _read(self) -> float:
        self.readings += 1
        return self.clock()

    def _out_of_time(self) -> bool:
        if self.limit is not None and not self.stopped and self._read() - self.t0 >= self.limit:
            self.stopped = "time" if self.limit == self.budget else "phase"
            self.cuts.append((self.readings, self.limit))
        return self.stopped in ("time", "phase")

    def run(self) -> Result:
        self.nodes = 1  # the root, counted as the original counts it
        self.reduce, self.dive_nodes = False, self.nodes + _DIVE_NODES
        self._dfs(0, 0, -1, 0)
        if self.stopped:
            return self._result()
        self.reduce, self.dive_nodes = True, 0
        if self.budget is not None and self.local is not None:
            self.limit = TREE_SHARE * self.budget
        self._dfs(0, 0, -1, 0)
        if self.stopped == "phase":
            self.stopped, self.limit = "", ILS_SHARE * self.budget
            self._iterate()
            self.stopped, self.limit = "", self.budget
            self._dfs(0, 0, -1, 0)
        return self._result()

    # -- per-X facts ---------------------------------------------------------------------------
    def _facts(self, x: int) -> tuple[tuple[int, ...], int, int, list[list[float]]]:
        got = self._info.get(x)
        if got is None:
            f, tb = self.formula, self.tb
            nxt = f.next(x)
            allowed = 0
            for k in nxt:
                allowed |= 1 << k
            lbsum = f.remaining_sum(x, tb.incmin) if nxt else 0
            groups: list[list[float]] = []
            if self.minmax and nxt:
                for g in f.required_groups(x):
                    row = self._group_rows.get(g)
                    if row is None:
                        members = _bits(g)
                        row = [min(r[k] for k in members) for r in tb.inmin]
                        self._group_rows[g] = row
                    groups.append(row)
            got = (nxt, allowed, lbsum, groups)
            if len(self._info) >= _INFO_CACHE_LIMIT:
                self._info.clear()
            self._info[x] = got
        return got

    def _bound(self, lbsum: float, groups: list[list[float]]) -> float:
        T = self.T
        if not self.minmax:
            return sum(T) + lbsum
        lb = max(max(T), (sum(T) + lbsum) / len(T))
        for g in groups:
            earliest = min(t + d for t, d in zip(T, g, strict=True))
            if earliest > lb:
                lb = earliest
        return lb

    # -- the tree ------------------------------------------------------------------------------
    def _halted(self) -> bool:
        if self.stopped:
            return True
        return not self.reduce and (self.best < INF or self.nodes >= self.dive_nodes)

    def _dfs(self, x: int, allowed_before: int, last_vi: int, last_t: float) -> None:
        if self._out_of_time() or self._halted():
            return
        nxt, allowed, lbsum, groups = self._facts(x)
        tb, T, last = self.tb, self.T, self.last
        if not nxt:
            self.complete += 1
            if tb.objective(T) < self.best:
                self._record()
            return
        if self._bound(lbsum, groups) >= self.best:
            return
        cost, tt = tb.cost, tb.tt
        curmax, total = max(T), sum(T)
        children: list[tuple[float, float, int, int, int]] = []
        if self.node_limit > 0:
            for k in nxt:
                for vi in range(tb.V):
                    if (
                        self.reduce
                        and vi != last_vi
                        and allowed_before >> k & 1
                        and (T[vi] < last_t or (T[vi] == last_t and vi < last_vi))
                    ):
                        continue
                    leg = tt[vi][last[vi]][k]
                    if leg is None:
                        continue
                    if self.nodes >= self.node_limit and self.best < INF:
                        self.stopped = "nodes"
                        return
                    self.nodes += 1
                    step = leg + cost[k]
                    new = T[vi] + step
                    c = max(new, curmax) if self.minmax else total + step
                    if c < self.best:
                        children.append((c, step, len(children), k, vi))
        else:
            # the same children in the same order (the third field ranks them as the loop
            # above does), vehicle-major so that each vehicle's row is looked up once
            nv, best, minmax = tb.V, self.best, self.minmax
            for vi in range(nv):
                row, tv = tt[vi][last[vi]], T[vi]
                reduced = (
                    self.reduce
                    and vi != last_vi
                    and (tv < last_t or (tv == last_t and vi < last_vi))
                )
                for ki, k in enumerate(nxt):
                    leg = row[k]
                    if leg is None or (reduced and allowed_before >> k & 1):
                        continue
                    self.nodes += 1
                    step = leg + cost[k]
                    c = (tv + step if tv + step > curmax else curmax) if minmax else total + step
                    if c < best:
                        children.append((c, step, ki * nv + vi, k, vi))
        children.sort()
        for c, step, _, k, vi in children:
            if self._halted():
                return
            if c >= self.best:
                continue
            old_t, old_last = T[vi], last[vi]
            T[vi], last[vi] = old_t + step, k
            self.path.append((k, vi))
            self._dfs(x | 1 << k, allowed, vi, old_t)
            self.path.pop()
            T[vi], last[vi] = old_t, old_last

    def _record(self) -> None:
        tb = self.tb
        routes = [[k for k, v in self.path if v == vi] for vi in range(tb.V)]
        found = tb.objective(self.T)
        if self.greedy is None:
            self.greedy = found
        order = list(self.path)
        if self.local is not None:
            polished = self.local.improve(routes)
            fin = tb.finishes(polished)
            if tb.score(fin) < tb.score(self.T):
                walked = trace(tb, polished)
                if walked is not None:
                    routes, order, found = polished, walked, tb.objective(fin)
        self.best, self.best_routes, self.best_trace = found, routes, order

    # -- result ------------------------------------------------------------------------------
    def _result(self) -> Result:
        tb, inst = self.tb, self.tb.inst
        seconds = self._read() - self.t0
        res = Result(
            cost=None if self.best_routes is None else int(self.best),
            optimal=not self.stopped,
            nodes=self.nodes,
            seconds=seconds,
            greedy_cost=None if self.greedy is None else int(self.greedy),
            complete=self.complete,
            stopped=self.stopped,
            cuts=list(self.cuts),
            helper=self.helper,
        )
        if self.best_routes is None:
            res.reason = self._why_none()
            return res
        done: dict[tuple[int, int], Assigned] = {}
        for vi, route in enumerate(self.best_routes):
            v = inst.vehicles[vi]
            plan = []
            for k, t in zip(route, tb.times(vi, route), strict=True):
                o = inst.options[k]
                a = Assigned(o.task, o.option, v, int(t))
                plan.append(a)
                done[(k, vi)] = a
            if plan:
                res.routes[v] = plan
        res.sequence = [done[step] for step in self.best_trace]
        return res

    def _why_none(self) -> str:
        if self.stopped == "time":
            return "no complete assignment found within the time budget"
        unreachable = [
            f"task {o.task} option {o.option}"
            for k, o in enumerate(self.tb.inst.options)
            if self.tb.incmin[k] == INF
        ]
        why = "no order of the options satisfies the process algebra with the routes available"
        if unreachable:
            why += "; no eligible vehicle has a route to " + ", ".join(unreachable)
        return why
