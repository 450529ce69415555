"""Local search on complete assignments, and turning per-vehicle routes into a valid trace.

Branch and bound prunes only as well as its incumbent is good; polishing every new incumbent
gives it a much better one early, and the iterated local search of :mod:`local_ils` descends
with the same moves (:mod:`local_moves`). A move is kept only if the result still satisfies the
process algebra, which :func:`trace` decides.
"""

from __future__ import annotations

import heapq
from collections import deque
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING

from services.assignment.costs import INF, MINMAX, Tables
from services.assignment.local_moves import Change, or_opt_at, relocate_at, swap_at
from services.assignment.local_reverse import reverse_stretch
from services.assignment.local_tails import tail_exchange

if TYPE_CHECKING:
    from services.assignment.local_tails import DenseTables

Routes = list[list[int]]
_NEAR = 12  # neighbours per option next to which insertions are tried
# MINMAX fleets at least this big rank plans by (longest, second longest, total): see rest()
_SECOND_FLEET = 5


def trace(tb: Tables, routes: Routes) -> list[tuple[int, int]] | None:
    """An order of all ``(option, vehicle)`` pairs that the formula allows, or None.

    Each step takes, among the vehicles whose next option is allowed, the one that finishes it
    first, so the order is as close to time order as the algebra permits. Taking any allowed
    option never blocks another option of the same consistent plan (assigning only completes
    sequences and commits choices the plan makes anyway), so this greedy walk is exact."""
    formula = tb.inst.formula
    pos = [0] * tb.V
    t = [0] * tb.V
    prev = [tb.start] * tb.V
    x, out = 0, []
    total = sum(len(r) for r in routes)
    while len(out) < total:
        allowed = 0
        for k in formula.next(x):
            allowed |= 1 << k
        best: tuple[float, int, int] | None = None
        for vi, route in enumerate(routes):
            if pos[vi] < len(route):
                k = route[pos[vi]]
                if allowed >> k & 1:
                    leg = tb.tt[vi][prev[vi]][k]
                    if leg is None:
                        return None
                    fin = t[vi] + leg + tb.cost[k]
                    if best is None or fin < best[0]:
                        best = (fin, vi, k)
        if best is None:
            return None
        fin, vi, k = best
        t[vi], prev[vi] = fin, k
        pos[vi] += 1
        x |= 1 << k
        out.append((k, vi))
    return out if not formula.next(x) else None


class LocalSearch:
    """First-improvement descent on the lexicographic score (objective, other function); on a
    MINMAX fleet of at least ``_SECOND_FLEET`` vehicles, (longest, second longest, total).

    Holds what the moves of :mod:`services.assignment.local_moves` share: the alternatives of
    each option per vehicle, each option's nearest neighbours per vehicle (insertions are tried
    next to those only: a granular neighbourhood, so a pass grows ~linearly with the instance),
    and the scoring of a change to one or two routes."""

    def __init__(self, tb: Tables, out_of_time: Callable[[], bool], neighbours: int = _NEAR):
        self.tb = tb
        self.out_of_time = out_of_time
        self.minmax = tb.function == MINMAX
        self.blend: float | None = None  # see smooth()
        self.prune = self.minmax  # a move that lengthens a route past the longest loses
        self.second = self.minmax and tb.V >= _SECOND_FLEET  # see rest()
        self.ranked = self.second  # the score is (longest, second longest, total) now
        self.alts = [tb.inst.formula.alternatives(k) for k in range(tb.n)]
        self.check = not tb.inst.formula.order_free
        self.deep = True  # False: relocate and swap only (a cheaper descent)
        # or-opt in the descent: off by default, as on the benchmark families (tools/bench/
        # assignment.py) it cost more search time than it won at the default budgets
        self.chains = False
        self.k_near = neighbours
        self._near: dict[tuple[int, int], frozenset[int]] = {}
        self._near_rows: dict[int, tuple[int, ...]] = {}  # near(), by vi * n + s, to iterate
        self.dense: DenseTables | None = None  # built by the first dense 2-opt* (local_tails)
        # during improve(): option -> (vehicle, index) of the routes it descends (may be stale
        # for options no longer placed; checked against the routes before use)
        self.where: dict[int, tuple[int, int]] | None = None
        self._rest_of: list[float] | None = None  # rest(): the finishes its cache is for
        self._rest_key: list[float] = []
        self._top: list[int] = []
        self._sum = 0.0
        # per option and vehicle: the alternatives it may do, the one standing in for the option
        # (itself if allowed, e.g. a line; else the vehicle's own, e.g. an area pass; -1 none)
        # and the one flown the other way (a line's reverse)
        self.variants = [
            [[s for s in self.alts[k] if tb.inmin[vi][s] != INF] for vi in range(tb.V)]
            for k in range(tb.n)
        ]
        self.same = [
            [k if k in vs else (vs[0] if vs else -1) for vs in self.variants[k]]
            for k in range(tb.n)
        ]
        self.reverse = [
            [
                (vs[1] if vs[0] == k else vs[0]) if len(vs) == 2 else same
                for vs, same in zip(self.variants[k], self.same[k], strict=True)
            ]
            for k in range(tb.n)
        ]

    def improve(
        self, routes: Routes, focus: Iterable[int] | None = None, sweep: bool = False
    ) -> Routes:
        """Descend until no move improves or time is up.

        Options are looked at from a queue (don't-look bits): each in turn tries relocate, swap
        and (if ``deep``) or-opt; a change queues the options whose neighbours it changed.
        When the queue is empty, 2-opt on each changed route and 2-opt* on each pair with a
        changed route may queue more. ``focus`` (default: all) are the options queued, e.g.
        those a perturbation moved. A change can make moves elsewhere pay (it changes the
        longest route or the total), so only with ``sweep`` is the result a local optimum of
        all the moves (a last sweep over everything found nothing); the search does without,
        as the time that sweep takes wins less than the rounds it costs."""
        tb = self.tb
        routes = [list(r) for r in routes]
        fin = tb.finishes(routes)
        placed = [k for r in routes for k in r]
        queue = deque(placed if focus is None else [k for k in focus if k in set(placed)])
        queued = set(queue)
        touched = (
            set(range(tb.V))
            if focus is None
            else {vi for vi, r in enumerate(routes) if queued & set(r)}
        )
        where = {k: (vi, i) for vi, r in enumerate(routes) for i, k in enumerate(r)}
        changed = [False]  # since the last full sweep

        def apply(change: Change) -> bool:
            if change is None:
                return False
            trial = list(routes)
            for vi, r in change.items():
                trial[vi] = r
            if not self.valid(trial):
                return False
            changed[0] = True
            for vi, r in change.items():
                old = routes[vi]
                # each option's neighbours before and after: those whose changed are queued
                was_prev = dict(zip(old, [None, *old], strict=False))
                was_next = dict(zip(old, [*old[1:], None], strict=False))
                routes[vi] = r
                fin[vi] = tb.route_time(vi, r)
                touched.add(vi)
                for i, (k, p, q) in enumerate(zip(r, [None, *r], [*r[1:], None], strict=False)):
                    where[k] = (vi, i)
                    if k in queued:
                        continue
                    if k not in was_prev or was_prev[k] != p or was_next[k] != q:
                        queued.add(k)
                        queue.append(k)
            return True

        self.where = where  # places_without reads it
        try:
            while not self.out_of_time():
                while queue:
                    if self.out_of_time():
                        return routes
                    k = queue.popleft()
                    queued.discard(k)
                    at = where.get(k)
                    if at is None or at[1] >= len(routes[at[0]]) or routes[at[0]][at[1]] != k:
                        continue
                    a, i = at
                    if apply(relocate_at(self, routes, fin, a, i)):
                        continue
                    if apply(swap_at(self, routes, fin, a, i)):
                        continue
                    if self.deep and self.chains and apply(or_opt_at(self, routes, fin, a, i)):
                        continue
                if self.deep:
                    pending, touched = sorted(touched), set()
                    for vi in pending:
                        apply(reverse_stretch(self, routes, fin, vi))
                    for a in pending:
                        for b in range(tb.V):
                            if b != a and (b not in pending or a < b) and not self.out_of_time():
                                lo, hi = min(a, b), max(a, b)
                                apply(tail_exchange(self, routes, fin, lo, hi))
                if queue:
                    continue
                if not sweep or not changed[0]:
                    break
                changed[0] = False
                queue.extend(k for r in routes for k in r)
                queued.update(queue)
                touched = set(range(tb.V))
        finally:
            self.where = None
        return routes

    def valid(self, routes: Routes) -> bool:
        """True if the routes still satisfy the process algebra (always, if order-free)."""
        return not self.check or trace(self.tb, routes) is not None

    # -- scoring -----------------------------------------------------------------------------
    def rest(self, fin: list[float], a: int, b: int) -> tuple[float, ...]:
        """Longest finish and total of the routes other than ``a`` and ``b``; when ``ranked``,
        longest, second longest and total.

        On a big MINMAX fleet the total as the only tie-break keeps the routes other than the
        longest short, not balanced, so a move that would take an option off the longest route
        finds no room on the others (and an idle vehicle stays idle: its first leg adds to the
        total). Ranking ties by the second longest route first makes that room. On the 8 x 16
        points benchmark (2 instances x 15 seed offsets) it took the runs over OR-Tools' answer
        from 10 to none; on the 4-vehicle family it was no better on the whole (worse on 5
        offsets, better on the other 10), so it is left to bigger fleets; with 2 vehicles it is
        the lexicographic score itself."""
        if self._rest_of is not fin or self._rest_key != fin:
            self._rest_of, self._rest_key = fin, list(fin)
            self._top = sorted(range(len(fin)), key=lambda vi: -fin[vi])[:4]
            self._sum = sum(fin)
        total = self._sum - fin[a] - (fin[b] if b != a else 0)
        if self.ranked:
            top = [fin[vi] for vi in self._top if vi != a and vi != b]
            top += [0, 0]
            return top[0], top[1], total
        mx = next((fin[vi] for vi in self._top if vi != a and vi != b), 0)
        return mx, total

    def smooth(self, weight: float | None) -> None:
        """Score MINMAX plans by ``weight`` x longest finish + total (None: lexicographic, the
        objective's own order). On a lexicographic MINMAX score a move that saves much flying
        but lengthens the longest route a little never pays, so the descent stays in basins
        whose total is poor; the blend trades the two, and a lexicographic descent after it
        brings the plan back to a local optimum of the real score."""
        self.blend = weight if self.minmax else None
        self.prune = self.minmax and self.blend is None
        self.ranked = self.second and self.blend is None

    def score(self, fin: list[float]) -> tuple[float, ...]:
        """The score of routes finishing at ``fin``, as :meth:`key` ranks it."""
        if self.ranked:
            top = sorted(fin, reverse=True) + [0, 0]
            return (top[0], top[1], sum(fin))
        return self._of(max(fin, default=0), sum(fin))

    def key(self, rest: tuple[float, ...], fa: float, fb: float) -> tuple[float, ...]:
        """The score with routes ``a``, ``b`` finishing at ``fa``, ``fb`` (pass fa=0 if a==b),
        ``rest`` being :meth:`rest` of the other routes."""
        mx = rest[0]
        if self.ranked:
            second = rest[1]
            for f in (fa, fb):
                if f > mx:
                    mx, second = f, mx
                elif f > second:
                    second = f
            return (mx, second, rest[2] + fa + fb)
        if fa > mx:
            mx = fa
        if fb > mx:
            mx = fb
        total = rest[1] + fa + fb
        if self.blend is not None:
            return (self.blend * mx + total, mx)
        return (mx, total) if self.minmax else (total, mx)

    def _of(self, mx: float, total: float) -> tuple[float, float]:
        if self.blend is not None:
            return (self.blend * mx + total, mx)
        return (mx, total) if self.minmax else (total, mx)

    # -- neighbourhoods ----------------------------------------------------------------------
    def near(self, vi: int, s: int) -> frozenset[int]:
        """The options vehicle ``vi`` may do that lie nearest ``s`` (either way), by its travel."""
        got = self._near.get((vi, s))
        if got is None:
            rows, n = self.tb.tt[vi], self.tb.n
            d = [
                INF
                if a is None and b is None
                else b
                if a is None
                else a
                if b is None or a < b
                else b
                for a, b in zip([rows[m][s] for m in range(n)], rows[s], strict=True)
            ]
            d[s] = INF
            got = frozenset(
                m for m in heapq.nsmallest(self.k_near, range(n), key=d.__getitem__) if d[m] != INF
            )
            self._near[(vi, s)] = got
        return got

    def places(self, vi: int, s: int, route: list[int]) -> list[int]:
        """Insertion positions of ``s`` in ``route`` worth trying: next to its neighbours, and
        first and last; every position if the route is short."""
        if len(route) <= self.k_near:
            return list(range(len(route) + 1))
        out = {0, len(route)}
        for m in self.near(vi, s).intersection(route):
            j = route.index(m)
            out.add(j)
            out.add(j + 1)
        return sorted(out)

    def places_without(
        self, routes: Routes, vi: int, s: int, route: list[int], a: int, i: int
    ) -> list[int]:
        """:meth:`places` of ``s`` in ``route``: vehicle ``vi``'s route of ``routes``, or, if
        ``vi == a``, that route without its option ``i``; read from :attr:`where` during a
        descent (the neighbours' positions, not a scan of the route), the same list."""
        where = self.where
        if where is None or len(route) <= self.k_near:
            return self.places(vi, s, route)
        near = self._near_rows.get(vi * self.tb.n + s)
        if near is None:
            near = self._near_rows[vi * self.tb.n + s] = tuple(self.near(vi, s))
        own, cut = routes[vi], vi == a
        n_own = len(own)
        out = {0, len(route)}
        for m in near:
            at = where.get(m)
            if at is None or at[0] != vi:
                continue
            j = at[1]
            if j >= n_own or own[j] != m:
                continue
            if cut:
                if j == i:
                    continue
                if j > i:
                    j -= 1
            out.add(j)
            out.add(j + 1)
        return sorted(out)
