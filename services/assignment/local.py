"""Local search on complete assignments, and turning per-vehicle routes into a valid trace.

Branch and bound prunes only as well as its incumbent is good; polishing every new incumbent with
relocate / swap / option-switch moves gives it a much better one early. A move is kept only if
the result still satisfies the process algebra, which :func:`trace` decides.
"""

from __future__ import annotations

from collections.abc import Callable

from services.assignment.costs import INF, Tables

Routes = list[list[int]]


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
    """First-improvement descent on the lexicographic score (objective, other function)."""

    def __init__(self, tb: Tables, out_of_time: Callable[[], bool]):
        self.tb = tb
        self.out_of_time = out_of_time
        self.alts = [tb.inst.formula.alternatives(k) for k in range(tb.n)]
        self.check = not tb.inst.formula.order_free

    def improve(self, routes: Routes) -> Routes:
        routes = [list(r) for r in routes]
        fin = [self.tb.route_time(vi, r) for vi, r in enumerate(routes)]
        while not self.out_of_time():
            changed = self._relocate(routes, fin)
            changed = self._swap(routes, fin) or changed
            if not changed:
                break
        return routes

    def _better(self, fin: list[float], changes: dict[int, float]) -> bool:
        new = list(fin)
        for vi, f in changes.items():
            new[vi] = f
        return self.tb.score(new) < self.tb.score(fin)

    def _valid(self, routes: Routes) -> bool:
        return not self.check or trace(self.tb, routes) is not None

    def _relocate(self, routes: Routes, fin: list[float]) -> bool:
        """Move one option elsewhere (any vehicle, any position), possibly as an alternative."""
        tb, cost, start, changed = self.tb, self.tb.cost, self.tb.start, False
        for a in range(tb.V):
            i = 0
            while i < len(routes[a]):
                if self.out_of_time():
                    return changed
                ra, rows = routes[a], tb.tt[a]
                k = ra[i]
                p = ra[i - 1] if i else start
                q = ra[i + 1] if i + 1 < len(ra) else None
                removed = fin[a] - rows[p][k] - cost[k]
                if q is not None:
                    bridge = rows[p][q]
                    if bridge is None:
                        i += 1
                        continue
                    removed += bridge - rows[k][q]
                reduced = ra[:i] + ra[i + 1 :]
                move = self._best_insert(routes, fin, a, i, k, reduced, removed)
                if move is None:
                    i += 1
                    continue
                b, j, s = move
                trial = [list(r) for r in routes]
                trial[a] = reduced
                trial[b] = (reduced if b == a else routes[b])[:j] + [s]
                trial[b] += (reduced if b == a else routes[b])[j:]
                if not self._valid(trial):
                    i += 1
                    continue
                routes[a], routes[b] = trial[a], trial[b]
                fin[a] = tb.route_time(a, routes[a])
                fin[b] = tb.route_time(b, routes[b])
                changed = True
        return changed

    def _best_insert(
        self,
        routes: Routes,
        fin: list[float],
        a: int,
        i: int,
        k: int,
        reduced: list[int],
        removed: float,
    ) -> tuple[int, int, int] | None:
        tb, cost, start = self.tb, self.tb.cost, self.tb.start
        best: tuple[tuple[float, float], int, int, int] | None = None
        current = tb.score(fin)
        for b in range(tb.V):
            base = reduced if b == a else routes[b]
            fb = removed if b == a else fin[b]
            rows = tb.tt[b]
            for s in self.alts[k]:
                if tb.inmin[b][s] == INF:
                    continue
                c = cost[s]
                for j in range(len(base) + 1):
                    if b == a and j == i and s == k:
                        continue
                    p = base[j - 1] if j else start
                    into = rows[p][s]
                    if into is None:
                        continue
                    if j < len(base):
                        q = base[j]
                        out, old = rows[s][q], rows[p][q]
                        if out is None:
                            continue
                        nb = fb - old + into + c + out
                    else:
                        nb = fb + into + c
                    new = list(fin)
                    new[a] = removed
                    new[b] = nb
                    sc = tb.score(new)
                    if sc < current and (best is None or sc < best[0]):
                        best = (sc, b, j, s)
        return None if best is None else best[1:]

    def _swap(self, routes: Routes, fin: list[float]) -> bool:
        """Exchange two options between vehicles, each side taking its best alternative."""
        tb, changed = self.tb, False
        for a in range(tb.V):
            for b in range(a + 1, tb.V):
                for i in range(len(routes[a])):
                    if self.out_of_time():
                        return changed
                    for j in range(len(routes[b])):
                        ka, kb = routes[a][i], routes[b][j]
                        sa = self._best_replace(a, routes[a], i, kb, fin[a])
                        sb = self._best_replace(b, routes[b], j, ka, fin[b])
                        if sa is None or sb is None:
                            continue
                        if not self._better(fin, {a: sa[0], b: sb[0]}):
                            continue
                        trial = [list(r) for r in routes]
                        trial[a][i], trial[b][j] = sa[1], sb[1]
                        if not self._valid(trial):
                            continue
                        routes[a], routes[b] = trial[a], trial[b]
                        fin[a], fin[b] = sa[0], sb[0]
                        changed = True
        return changed

    def _best_replace(
        self, vi: int, route: list[int], i: int, k: int, finish: float
    ) -> tuple[float, int] | None:
        """Finish time of ``route`` with position ``i`` replaced by the best alternative of k."""
        tb = self.tb
        rows = tb.tt[vi]
        old = route[i]
        p = route[i - 1] if i else tb.start
        q = route[i + 1] if i + 1 < len(route) else None
        base = finish - rows[p][old] - tb.cost[old] - (rows[old][q] if q is not None else 0)
        best: tuple[float, int] | None = None
        for s in self.alts[k]:
            into = rows[p][s]
            if into is None:
                continue
            t = base + into + tb.cost[s]
            if q is not None:
                out = rows[s][q]
                if out is None:
                    continue
                t += out
            if best is None or t < best[0]:
                best = (t, s)
        return best


def perturbed_descent(
    ls: LocalSearch, routes: Routes, rounds: int | None = None, seed: int = 0
) -> Routes:
    """Iterated local search: move a few options (half from the longest route) to random
    feasible places, descend again, keep the result if it scores better. Seeded, so the rounds
    are the same every run; time (``ls.out_of_time``) or ``rounds`` ends it."""
    import random

    tb = ls.tb
    rng = random.Random(seed)
    best = [list(r) for r in routes]
    best_score = tb.score([tb.route_time(vi, r) for vi, r in enumerate(best)])
    done = 0
    while not ls.out_of_time() and (rounds is None or done < rounds):
        done += 1
        trial = [list(r) for r in best]
        fin = [tb.route_time(vi, r) for vi, r in enumerate(trial)]
        longest = max(range(tb.V), key=lambda vi: (fin[vi], -vi))
        picked: list[int] = []
        for n in range(rng.randint(2, 4)):
            pool = trial[longest] if n % 2 == 0 and trial[longest] else None
            if pool is None:
                nonempty = [r for r in trial if r]
                if not nonempty:
                    break
                pool = rng.choice(nonempty)
            picked.append(pool.pop(rng.randrange(len(pool))))
        ok = True
        for k in picked:
            places = [
                (vi, j)
                for vi in range(tb.V)
                if tb.inmin[vi][k] != INF
                for j in range(len(trial[vi]) + 1)
            ]
            rng.shuffle(places)
            for vi, j in places:
                candidate = trial[vi][:j] + [k] + trial[vi][j:]
                if tb.route_time(vi, candidate) != INF:
                    trial[vi] = candidate
                    break
            else:
                ok = False
                break
        if not ok or not ls._valid(trial):
            continue
        trial = ls.improve(trial)
        score = tb.score([tb.route_time(vi, r) for vi, r in enumerate(trial)])
        if score < best_score:
            best, best_score = trial, score
    return best
