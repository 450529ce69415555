"""Reference optima by brute force, for tests and the benchmark (tiny instances only).

Neither uses the search's bounds, tree reduction or local search, so agreeing with them is
evidence that those are sound.
"""

from __future__ import annotations

from collections.abc import Iterator

from services.assignment.costs import INF, MINMAX, Tables
from services.assignment.problem import Instance


def by_traces(inst: Instance, function: str = MINMAX) -> float:
    """Least cost over every order the algebra allows, each option to every vehicle (INF if
    none completes): the original's tree with no pruning at all."""
    tb = Tables(inst, function)
    T = [0] * tb.V
    last = [tb.start] * tb.V
    best = INF

    def walk(x: int) -> None:
        nonlocal best
        nxt = inst.formula.next(x)
        if not nxt:
            best = min(best, tb.objective(T))
            return
        for k in nxt:
            for vi in range(tb.V):
                leg = tb.tt[vi][last[vi]][k]
                if leg is None:
                    continue
                old_t, old_last = T[vi], last[vi]
                T[vi], last[vi] = old_t + leg + tb.cost[k], k
                walk(x | 1 << k)
                T[vi], last[vi] = old_t, old_last

    walk(0)
    return best


def by_partitions(inst: Instance, function: str = MINMAX) -> float:
    """Least cost over every choice of options and every split into ordered per-vehicle lists,
    keeping those the algebra allows (checked by a search over interleavings)."""
    tb = Tables(inst, function)
    best = INF
    for chosen in _option_sets(inst):
        for routes in _ordered_partitions(chosen, tb.V):
            fin = tb.finishes(routes)
            cost = tb.objective(fin)
            if cost < best and _interleaves(inst, routes):
                best = cost
    return best


def _option_sets(inst: Instance) -> Iterator[list[int]]:
    """Every set of options some complete trace uses (found by walking the algebra)."""
    seen: set[int] = set()
    stack = [0]
    visited: set[int] = set()
    while stack:
        x = stack.pop()
        if x in visited:
            continue
        visited.add(x)
        nxt = inst.formula.next(x)
        if not nxt:
            if x not in seen:
                seen.add(x)
                yield [k for k in range(len(inst.options)) if x >> k & 1]
            continue
        stack.extend(x | 1 << k for k in nxt)


def _ordered_partitions(items: list[int], n: int) -> Iterator[list[list[int]]]:
    """Every way to deal ``items`` into ``n`` ordered lists (insertion at every position)."""
    routes: list[list[int]] = [[] for _ in range(n)]

    def place(i: int) -> Iterator[list[list[int]]]:
        if i == len(items):
            yield [list(r) for r in routes]
            return
        for r in routes:
            for j in range(len(r) + 1):
                r.insert(j, items[i])
                yield from place(i + 1)
                del r[j]

    yield from place(0)


def _interleaves(inst: Instance, routes: list[list[int]]) -> bool:
    """True if some interleaving of ``routes`` is a complete trace of the formula."""
    formula = inst.formula
    seen: set[tuple[int, ...]] = set()

    def walk(pos: tuple[int, ...], x: int) -> bool:
        if pos in seen:
            return False
        seen.add(pos)
        nxt = formula.next(x)
        if all(p == len(r) for p, r in zip(pos, routes, strict=True)):
            return not nxt
        for vi, r in enumerate(routes):
            if pos[vi] < len(r) and r[pos[vi]] in nxt:
                k = r[pos[vi]]
                if walk(pos[:vi] + (pos[vi] + 1,) + pos[vi + 1 :], x | 1 << k):
                    return True
        return False

    return walk(tuple(0 for _ in routes), 0)


__all__ = ["by_partitions", "by_traces"]
