"""Iterated local search by ruin and recreate, for the budget the tree cannot use well.

Half the rounds remove a cluster of options (around one of the longest route's, or anywhere;
now and then a third of the plan) and put them back one by one where each scores best; the
other half scatter 2-4 options to random places. Either way the round then descends from the
options it moved (:meth:`LocalSearch.improve` with a focus); with ``smooth``, a share of the
rounds descend first on a blend of longest finish and total (:meth:`LocalSearch.smooth`), then
on the real score, which lets a MINMAX walk leave basins whose total is poor. Record-to-record
acceptance: the result becomes the current plan if its objective is within ``deviation`` of the
best found, so the walk can cross plateaus and shallow ridges; after ``_PATIENCE`` rounds
without a new best it goes back to the best, after ``_GIVE_UP`` it ends (and the search starts
another walk). Seeded and counted in rounds, never in wall time, so the walk is the same on
every run the clock stops at the same reading. The constants were tuned against OR-Tools on the
benchmark families (tools/bench/assignment.py) and the scale bench's captured instances.
"""

from __future__ import annotations

import random
from typing import TYPE_CHECKING

from services.assignment.costs import INF
from services.assignment.local_moves import insertion_finish

_RUIN_MAX = 8  # options a cluster ruin removes at most
_BIG_RUIN = 0.15  # of the cluster ruins: those that take a third of the plan
_PATIENCE = 10  # rounds without a new best before the walk goes back to the best
_GIVE_UP = 300  # rounds without a new best after which the walk ends
# Of the rounds, with a smoothed score: those that descend on it first. 0.3 looked better
# with a counting clock (mean ratio to OR-Tools 0.9694 against 0.9709 over 10 seed offsets of
# the 2-vehicle instances), but in real time it lost 2-5 % on 2 x 72 lines and left 2 x 32
# lines seed 1 4 % over OR-Tools in a third of the runs, where 0.5 never is.
_SMOOTH_SHARE = 0.5

if TYPE_CHECKING:
    from services.assignment.local import LocalSearch, Routes


def insert_best(ls: LocalSearch, routes: Routes, fin: list[float], k: int) -> bool:
    """Put option ``k`` (or an alternative) where the score is least; False if nowhere fits."""
    tb, start, cost = ls.tb, ls.tb.start, ls.tb.cost
    best_sc, best = None, None
    for b in range(tb.V):
        rb, rows, fb = routes[b], tb.tt[b], fin[b]
        rest = ls.rest(fin, b, b)
        for s in ls.variants[k][b]:
            c = cost[s]
            for j in ls.places(b, s, rb):
                nb = insertion_finish(rows, start, rb, j, s, c, fb)
                if nb is None:
                    continue
                sc = ls.key(rest, 0, nb)
                if best_sc is None or sc < best_sc:
                    best_sc, best = sc, (b, j, s, nb)
    if best is None:
        return False
    b, j, s, nb = best
    routes[b].insert(j, s)
    fin[b] = nb
    return True


def _ruin(ls: LocalSearch, routes: Routes, fin: list[float], rng: random.Random) -> list[int]:
    """Remove a cluster: a seed option and those nearest it (from their own vehicle's view)."""
    tb = ls.tb
    placed = [(k, vi) for vi, r in enumerate(routes) for k in r]
    if not placed:
        return []
    if rng.random() < 0.5:
        longest = max(range(tb.V), key=lambda vi: (fin[vi], -vi))
        seed = rng.choice(routes[longest]) if routes[longest] else rng.choice(placed)[0]
    else:
        seed = rng.choice(placed)[0]
    if rng.random() < _BIG_RUIN:
        size = max(3, len(placed) // 3)
    else:
        size = rng.randint(2, max(3, min(_RUIN_MAX, len(placed) // 4)))
    near = []
    for k, vi in placed:
        here = ls.same[seed][vi]
        leg = tb.tt[vi][here][k] if here >= 0 and here != k else None
        near.append((0 if k == seed else INF if leg is None else leg, k, vi))
    near.sort()
    out = [k for _, k, _ in near[:size]]
    gone = set(out)
    for vi, r in enumerate(routes):
        if any(k in gone for k in r):
            routes[vi] = [k for k in r if k not in gone]
            fin[vi] = tb.route_time(vi, routes[vi])
    return out


def _scatter(ls: LocalSearch, routes: Routes, fin: list[float], rng: random.Random) -> bool:
    """Take 2-4 options (every other one from the longest route) and put each at a random
    place some vehicle can fly: a bigger jump than a cluster rebuilt greedily."""
    tb = ls.tb
    longest = max(range(tb.V), key=lambda vi: (fin[vi], -vi))
    picked: list[int] = []
    for n in range(rng.randint(2, 4)):
        pool = routes[longest] if n % 2 == 0 and routes[longest] else None
        if pool is None:
            nonempty = [r for r in routes if r]
            if not nonempty:
                break
            pool = rng.choice(nonempty)
        picked.append(pool.pop(rng.randrange(len(pool))))
    for k in picked:
        places = [
            (vi, j, s)
            for vi in range(tb.V)
            for s in ls.variants[k][vi]
            for j in range(len(routes[vi]) + 1)
        ]
        rng.shuffle(places)
        for vi, j, s in places:
            candidate = routes[vi][:j] + [s] + routes[vi][j:]
            if tb.route_time(vi, candidate) != INF:
                routes[vi] = candidate
                break
        else:
            return False
    for vi in range(tb.V):
        fin[vi] = tb.route_time(vi, routes[vi])
    return True


def _moved(old: Routes, new: Routes) -> list[int]:
    """Options of ``new`` whose vehicle, predecessor or successor differ from ``old``."""

    def around(routes: Routes) -> dict[int, tuple[int, int | None, int | None]]:
        return {
            k: (vi, r[i - 1] if i else None, r[i + 1] if i + 1 < len(r) else None)
            for vi, r in enumerate(routes)
            for i, k in enumerate(r)
        }

    before = around(old)
    return [k for k, here in around(new).items() if before.get(k) != here]


def ruin_recreate(
    ls: LocalSearch,
    routes: Routes,
    rounds: int | None = None,
    seed: int = 0,
    deviation: float = 0.003,
    scatter: float = 0.5,
    smooth: float | None = None,
    smooth_share: float = _SMOOTH_SHARE,
) -> Routes:
    """The best routes found from ``routes`` in ``rounds`` rounds or until ``ls.out_of_time``;
    a share ``scatter`` of the rounds scatter a few options at random instead of rebuilding
    a cluster, and a share ``smooth_share`` descend on the score blended with weight ``smooth``
    first (None: never). Or-opt is left out of the rounds' descents (in them it costs more time
    than it wins; the tree's incumbents get it)."""
    tb = ls.tb
    rng = random.Random(seed)
    best = [list(r) for r in routes]
    best_score = tb.score(tb.finishes(best))
    current = [list(r) for r in best]
    done = since = stale = 0
    chains, ls.chains = ls.chains, False  # or-opt costs more than it wins inside the rounds
    while not ls.out_of_time() and (rounds is None or done < rounds):
        done += 1
        trial = [list(r) for r in current]
        fin = tb.finishes(trial)
        if rng.random() < scatter:
            ok = _scatter(ls, trial, fin, rng)
        else:
            removed = _ruin(ls, trial, fin, rng)
            rng.shuffle(removed)
            ok = all(insert_best(ls, trial, fin, k) for k in removed)
        if not ok or not ls.valid(trial):
            continue
        if smooth is None or rng.random() >= smooth_share:
            trial = ls.improve(trial, _moved(current, trial))
        else:
            ls.smooth(smooth)
            rough = ls.improve(trial, _moved(current, trial))
            ls.smooth(None)
            trial = ls.improve(rough, _moved(trial, rough) or None)
        score = tb.score(tb.finishes(trial))
        if score < best_score:
            best, best_score, since, stale = [list(r) for r in trial], score, 0, 0
        else:
            since, stale = since + 1, stale + 1
            if stale >= _GIVE_UP:
                break
        if score[0] <= best_score[0] * (1 + deviation):
            current = trial
        if since >= _PATIENCE:
            current, since = [list(r) for r in best], 0
    ls.chains = chains
    return best
