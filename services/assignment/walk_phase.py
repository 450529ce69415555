"""The local-search phase of the assignment search: chains of ruin-and-recreate walks.

Mixed into :class:`services.assignment.search._Search`, whose tree gives way to it once the
tree's share of the budget is spent: the walks start from the tree's incumbent, or from a plan
built by best insertion where the tree found none; a helper (:mod:`services.assignment.walker`)
may walk a second chain beside the search's own, and a logged helper's chain is walked again
in-process (:meth:`WalkPhase._inline`) so that a replay plans the same.
"""

from __future__ import annotations

from collections.abc import Callable

from services.assignment.cuts import CutClock, Helper
from services.assignment.local import trace
from services.assignment.local_ils import insert_best, ruin_recreate

HELPER_SEED = 1 << 20  # the helper's walks are seeded from here, the search's own from 0


class WalkPhase:
    """The walks of a search; the attributes they use (tb, local, formula, best, best_routes,
    best_trace, readings, clock, cuts, stopped, limit, budget, smooth, walker, replay_helper,
    helper, _out_of_time) are the search's."""

    def _iterate(self) -> None:
        """Iterated local search from the incumbent, if there is one, with a helper's chain
        beside the search's own when a walker can run it (or a logged one is replayed)."""
        if self.best_routes is None:
            self._construct()
        if self.best_routes is None:
            return
        origin = (self.best, [list(r) for r in self.best_routes], list(self.best_trace))
        origin_readings = self.readings

        def helper_chain() -> tuple:
            before = len(self.cuts)
            self._walks(HELPER_SEED)
            return self.best, self.best_routes, self.best_trace, self.cuts[before:]

        logged = self.replay_helper
        forked = logged is None and self.walker is not None
        forked = forked and self.walker.start(helper_chain, self.limit)
        self._walks(0)
        got: object | None = None
        if forked:
            got = self.walker.result()
        elif logged is None:
            return  # walked alone
        elif not logged.lost:
            got = self._inline(helper_chain, origin, origin_readings, logged)
        self.helper = Helper(lost=got is None)
        if got is not None:
            best, routes, walked, cuts = got
            self.helper.cuts = list(cuts)
            tb = self.tb
            mine = tb.finishes(self.best_routes)
            theirs = tb.finishes(routes)
            if tb.score(theirs) < tb.score(mine):
                self.best, self.best_routes, self.best_trace = best, routes, walked

    def _construct(self) -> None:
        """An incumbent for the walks where the tree found none in its share of the budget: one
        option per group the formula still requires, each put where it scores best, then a
        descent. On big fleets a level of the tree has tens of thousands of children (4,660
        options x 20 vehicles), so its first dive takes seconds; without this the walks never
        ran there. Only for formulas without sequences, whose plans any order of insertion
        reaches."""
        tb, ls, formula = self.tb, self.local, self.formula
        if ls is None or not formula.order_free:
            return
        routes: list[list[int]] = [[] for _ in range(tb.V)]
        fin = [0.0] * tb.V
        placed = 0
        for _ in range(tb.n):
            groups = formula.required_groups(placed)
            if not groups:
                break
            first = (groups[0] & -groups[0]).bit_length() - 1  # the group's lowest option
            if self._out_of_time() or not insert_best(ls, routes, fin, first):
                return
            placed = 0
            for route in routes:
                for k in route:
                    placed |= 1 << k
        routes = ls.improve(routes)
        walked = trace(tb, routes)
        if walked is not None:
            finish = tb.finishes(routes)
            self.best, self.best_routes, self.best_trace = tb.objective(finish), routes, walked

    def _inline(self, chain: Callable[[], tuple], origin: tuple, readings: int, logged: Helper):
        """Walk a logged helper's chain here, from where it started, then put the search back."""
        saved = (self.best, self.best_routes, self.best_trace, self.readings, self.clock)
        saved_stop, saved_cuts = self.stopped, list(self.cuts)
        self.best, self.best_routes, self.best_trace = origin
        self.readings, self.clock, self.stopped = readings, CutClock(logged.cuts, readings), ""
        try:
            return chain()
        finally:
            self.best, self.best_routes, self.best_trace, self.readings, self.clock = saved
            self.stopped, self.cuts = saved_stop, saved_cuts

    def _walks(self, seed: int) -> None:
        """Walks seeded ``seed``, ``seed`` + 1, ... until time is up, each ending when it stops
        finding better plans; even-numbered walks start again from the tree's incumbent
        (another basin), odd ones from the best so far. A walk that ends without a better plan
        ends the chain (the tree may use the rest of the time to prove the plan optimal)."""
        tb = self.tb
        start = self.best_routes
        walk = 0
        while not self._out_of_time():
            origin = start if walk % 2 == 0 else self.best_routes
            routes = ruin_recreate(self.local, origin, seed=seed + walk, smooth=self.smooth)
            walk += 1
            fin = tb.finishes(routes)
            best = tb.finishes(self.best_routes)
            walked = trace(tb, routes) if tb.score(fin) < tb.score(best) else None
            if walked is None:
                return  # a walk that found nothing better: the tree may use the time (prove)
            self.best, self.best_routes, self.best_trace = tb.objective(fin), routes, walked
