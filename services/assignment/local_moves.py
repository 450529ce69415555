"""The moves of :class:`~services.assignment.local.LocalSearch`.

Between vehicles: relocate (one option), swap (two options), or-opt (a chain of 2-3, possibly
reversed); 2-opt* (exchange route tails) is in :mod:`services.assignment.local_tails`. Within
one: 2-opt (reverse a stretch). Wherever an
option changes place, vehicle or direction it takes the alternative that fits there: a line
flown the other way, the new vehicle's own pass over an area.

Each move looks at one place (an option, a route, a pair of routes) and returns the best change
of its kind there that lowers the score (objective, then the other function) as the new routes
of the vehicles it changes, or None; :class:`LocalSearch` applies it if the process algebra
still holds.
"""

from __future__ import annotations

import itertools
from typing import TYPE_CHECKING

from services.assignment.costs import INF

if TYPE_CHECKING:
    from services.assignment.local import LocalSearch, Routes

Change = dict[int, list[int]] | None  # the new routes of the vehicles a move changes


def prefix(ls: LocalSearch, vi: int, route: list[int]) -> list[float]:
    """``out[i]``: time vehicle ``vi`` has completed the first ``i`` options of ``route``."""
    tb, rows, prev, t = ls.tb, ls.tb.tt[vi], ls.tb.start, 0.0
    out = [0.0]
    for k in route:
        leg = rows[prev][k]
        t = INF if leg is None or t == INF else t + leg + tb.cost[k]
        out.append(t)
        prev = k
    return out


# -- relocate and swap -----------------------------------------------------------------------
def relocate_at(ls: LocalSearch, routes: Routes, fin: list[float], a: int, i: int) -> Change:
    """Move option ``routes[a][i]`` elsewhere (any vehicle, next to its neighbours), possibly
    switched to an alternative, or switch it in place."""
    tb, cost, start = ls.tb, ls.tb.cost, ls.tb.start
    ra, rows = routes[a], tb.tt[a]
    k = ra[i]
    p = ra[i - 1] if i else start
    q = ra[i + 1] if i + 1 < len(ra) else None
    removed = fin[a] - rows[p][k] - cost[k]
    if q is not None:
        bridge = rows[p][q]
        if bridge is None:
            return None
        removed += bridge - rows[k][q]
    reduced = ra[:i] + ra[i + 1 :]
    move = _best_insert(ls, routes, fin, a, i, k, reduced, removed)
    if move is None:
        return None
    b, j, s = move
    base = reduced if b == a else routes[b]
    new = {a: reduced} if b != a else {}
    new[b] = base[:j] + [s] + base[j:]
    return new


def insertion_finish(
    rows: list[list[int | None]],
    start: int,
    route: list[int],
    j: int,
    s: int,
    on_task: int,
    finish: float,
) -> float | None:
    """Finish time of ``route`` (finishing at ``finish``) with option ``s`` put at position
    ``j``, from the vehicle's travel ``rows``; None when a leg it needs has no route."""
    p = route[j - 1] if j else start
    into = rows[p][s]
    if into is None:
        return None
    if j == len(route):
        return finish + into + on_task
    q = route[j]
    out, old = rows[s][q], rows[p][q]
    if out is None or old is None:
        return None
    return finish - old + into + on_task + out


def _best_insert(
    ls: LocalSearch,
    routes: Routes,
    fin: list[float],
    a: int,
    i: int,
    k: int,
    reduced: list[int],
    removed: float,
) -> tuple[int, int, int] | None:
    tb, cost, start = ls.tb, ls.tb.cost, ls.tb.start
    best_sc, best = ls.score(fin), None
    bound = best_sc[0]
    # the common score, (longest, total) of a MINMAX plan, compared here without building
    # key()'s tuples: the same order, the same float sums
    plain = ls.minmax and ls.blend is None and not ls.ranked
    best_mx, best_tot = best_sc[0], best_sc[-1]
    for b in range(tb.V):
        base = reduced if b == a else routes[b]
        fb = removed if b == a else fin[b]
        rest = ls.rest(fin, a, b)
        fa = 0 if b == a else removed
        floor = rest[0] if rest[0] > fa else fa
        tot0 = rest[-1] + fa
        rows = tb.tt[b]
        for s in ls.variants[k][b]:
            c, out_s, m = cost[s], rows[s], len(base)
            for j in ls.places_without(routes, b, s, base, a, i):
                if b == a and j == i and s == k:
                    continue
                # insertion_finish, inlined: this is the search's innermost loop
                p = base[j - 1] if j else start
                into = rows[p][s]
                if into is None:
                    continue
                if j == m:
                    nb = fb + into + c
                else:
                    q = base[j]
                    out, old = out_s[q], rows[p][q]
                    if out is None or old is None:
                        continue
                    nb = fb - old + into + c + out
                if plain:
                    if nb > best_mx:  # the longest would be at least nb
                        continue
                    mx = nb if nb > floor else floor
                    total = tot0 + nb
                    if mx < best_mx or (mx == best_mx and total < best_tot):
                        best_mx, best_tot, best = mx, total, (b, j, s)
                    continue
                if ls.prune and nb > bound:
                    continue
                sc = ls.key(rest, fa, nb)
                if sc < best_sc:
                    best_sc, best = sc, (b, j, s)
    return best


def swap_at(ls: LocalSearch, routes: Routes, fin: list[float], a: int, i: int) -> Change:
    """Exchange option ``routes[a][i]`` with one of its neighbours (from the other vehicle's
    view) on another vehicle, each side taking its best alternative."""
    tb = ls.tb
    current = ls.score(fin)
    ka = routes[a][i]
    best_sc, best = current, None
    for b in range(tb.V):
        if b == a or not routes[b]:
            continue
        rest = ls.rest(fin, a, b)
        near = ls.near(b, ls.same[ka][b]) if ls.same[ka][b] >= 0 else frozenset()
        for j, kb in enumerate(routes[b]):
            if kb not in near:
                continue
            sa = _best_replace(ls, a, routes[a], i, kb, fin[a])
            if sa is None or (ls.prune and sa[0] > current[0]):
                continue
            sb = _best_replace(ls, b, routes[b], j, ka, fin[b])
            if sb is None:
                continue
            sc = ls.key(rest, sa[0], sb[0])
            if sc < best_sc:
                best_sc, best = sc, (b, j, sa[1], sb[1])
    if best is None:
        return None
    b, j, sa_k, sb_k = best
    ra, rb = list(routes[a]), list(routes[b])
    ra[i], rb[j] = sa_k, sb_k
    return {a: ra, b: rb}


def _best_replace(
    ls: LocalSearch, vi: int, route: list[int], i: int, k: int, finish: float
) -> tuple[float, int] | None:
    """Finish time of ``route`` with position ``i`` replaced by the best alternative of k."""
    tb = ls.tb
    rows = tb.tt[vi]
    old = route[i]
    p = route[i - 1] if i else tb.start
    q = route[i + 1] if i + 1 < len(route) else None
    base = finish - rows[p][old] - tb.cost[old] - (rows[old][q] if q is not None else 0)
    best: tuple[float, int] | None = None
    for s in ls.variants[k][vi]:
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


# -- or-opt ----------------------------------------------------------------------------------
def _chain_variants(
    ls: LocalSearch, chain: list[int], vi: int
) -> list[tuple[int, int, float, list[int]]]:
    """For each (first, last) option pair, the quickest choice of alternatives for ``chain``
    on vehicle ``vi`` and its time from arriving at the first to completing the last."""
    tb, rows = ls.tb, ls.tb.tt[vi]
    choices = [ls.variants[k][vi] for k in chain]
    out: dict[tuple[int, int], tuple[float, list[int]]] = {}
    if any(not c for c in choices):
        return []
    for combo in itertools.product(*choices):
        t = tb.cost[combo[0]]
        for x, y in zip(combo, combo[1:], strict=False):
            leg = rows[x][y]
            if leg is None:
                t = INF
                break
            t += leg + tb.cost[y]
        if t == INF:
            continue
        key = (combo[0], combo[-1])
        if key not in out or t < out[key][0]:
            out[key] = (t, list(combo))
    return [(f, last, t, combo) for (f, last), (t, combo) in out.items()]


def or_opt_at(ls: LocalSearch, routes: Routes, fin: list[float], a: int, i: int) -> Change:
    """Move the chain of 2 or 3 options starting at ``routes[a][i]`` to another place (any
    vehicle), forward or reversed, each option switched to its best alternative there."""
    best: tuple[tuple[float, float], dict[int, list[int]]] | None = None
    for m in (2, 3):
        if i + m <= len(routes[a]):
            got = _move_chain(ls, routes, fin, a, i, m)
            if got is not None and (best is None or got[0] < best[0]):
                best = got
    return None if best is None else best[1]


def _move_chain(
    ls: LocalSearch, routes: Routes, fin: list[float], a: int, i: int, m: int
) -> tuple[tuple[float, float], dict[int, list[int]]] | None:
    tb, start = ls.tb, ls.tb.start
    ra = routes[a]
    chain = ra[i : i + m]
    reduced = ra[:i] + ra[i + m :]
    removed = tb.route_time(a, reduced)
    if removed == INF:
        return None
    best_sc, best = ls.score(fin), None
    for b in range(tb.V):
        base = reduced if b == a else routes[b]
        fb = removed if b == a else fin[b]
        rest = ls.rest(fin, a, b)
        fa = 0 if b == a else removed
        rows = tb.tt[b]
        pre = prefix(ls, b, base)
        for seq in (chain, chain[::-1]):
            for first, last, inner, combo in _chain_variants(ls, seq, b):
                places = set(ls.places(b, first, base)) | set(ls.places(b, last, base))
                for j in sorted(places):
                    if pre[j] == INF or (b == a and j == i and combo == chain):
                        continue
                    into = rows[base[j - 1] if j else start][first]
                    if into is None:
                        continue
                    nb = pre[j] + into + inner
                    if j < len(base):
                        q = base[j]
                        out = rows[last][q]
                        if out is None:
                            continue
                        # q onwards is unchanged: q's own time, then what followed it
                        nb += out + tb.cost[q] + fb - pre[j + 1]
                    sc = ls.key(rest, fa, nb)
                    if sc < best_sc:
                        best_sc, best = sc, (b, j, combo)
    if best is None:
        return None
    b, j, combo = best
    base = reduced if b == a else routes[b]
    new = {a: reduced} if b != a else {}
    new[b] = base[:j] + combo + base[j:]
    return best_sc, new


# -- 2-opt -----------------------------------------------------------------------------------
def two_opt_at(ls: LocalSearch, routes: Routes, fin: list[float], vi: int) -> Change:
    """Reverse a stretch r[i..j] of route ``vi``, each option switched to its reverse
    alternative (a line flown the other way)."""
    tb, cost, start = ls.tb, ls.tb.cost, ls.tb.start
    r = routes[vi]
    if len(r) < 2:
        return None
    rows = tb.tt[vi]
    pre = prefix(ls, vi, r)
    if pre[-1] == INF:
        return None
    rev = [ls.reverse[k][vi] for k in r]
    # sums over stretches of: leg rev[t+1] -> rev[t], plus rev[t]'s time
    sums, nones = [0.0], [0]
    for t in range(len(r) - 1):
        leg = rows[rev[t + 1]][rev[t]]
        sums.append(sums[-1] + (0 if leg is None else leg + cost[rev[t]]))
        nones.append(nones[-1] + (leg is None))
    rest = ls.rest(fin, vi, vi)
    best_sc, best = ls.score(fin), None
    at = {k: j for j, k in enumerate(rev)}
    short = len(r) <= ls.k_near
    for i in range(len(r) - 1):
        p = r[i - 1] if i else start
        if short or not i:
            ends = range(i + 1, len(r))
        else:  # the new arc p -> rev[j] joins neighbours
            ends = sorted(at[m] for m in ls.near(vi, p) if m in at and at[m] > i)
        for j in ends:
            if nones[j] - nones[i]:
                continue
            into = rows[p][rev[j]]
            if into is None:
                continue
            t = pre[i] + into + cost[rev[j]] + sums[j] - sums[i]
            if j + 1 < len(r):
                q = r[j + 1]
                out = rows[rev[i]][q]
                if out is None:
                    continue
                t += out + cost[q] + (fin[vi] - pre[j + 2])
            sc = ls.key(rest, 0, t)
            if sc < best_sc:
                best_sc, best = sc, (i, j)
    if best is None:
        return None
    i, j = best
    return {vi: r[:i] + rev[i : j + 1][::-1] + r[j + 1 :]}
