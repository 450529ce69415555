"""A parsed mission formula compiled over option indices, evaluated on bitmasks.

``X`` (the options assigned so far) is an int bitmask, so "is this subtree started" is one AND;
the search asks the same ``X`` many times (other vehicle choices), so answers are cached per ``X``.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping

from services.assignment.algebra import ALT, SEQ, Atom, Node

_ATOM = "p"
_CACHE_LIMIT = 200_000


class Formula:
    """Next-set semantics of uxas-services §4 over atoms numbered 0..n-1."""

    def __init__(self, root: Node, index: Mapping[Hashable, int]):
        self.kind: list[str] = []
        self.children: list[tuple[int, ...]] = []
        self.atom: list[int] = []
        self.mask: list[int] = []
        self.parent: list[int] = []
        self._add(root, index, -1)
        self.order_free = not any(
            k == SEQ and len(c) > 1 for k, c in zip(self.kind, self.children, strict=True)
        )
        self.atom_node = {a: i for i, a in enumerate(self.atom) if a >= 0}
        self._cache: dict[int, tuple[int, ...]] = {}

    def _add(self, node: Node, index: Mapping[Hashable, int], parent: int) -> int:
        i = len(self.kind)
        self.parent.append(parent)
        if isinstance(node, Atom):
            a = index[node.key]
            self.kind.append(_ATOM)
            self.children.append(())
            self.atom.append(a)
            self.mask.append(1 << a)
            return i
        self.kind.append(node.kind)
        self.children.append(())
        self.atom.append(-1)
        self.mask.append(0)
        kids = tuple(self._add(c, index, i) for c in node.children)
        self.children[i] = kids
        m = 0
        for c in kids:
            m |= self.mask[c]
        self.mask[i] = m
        return i

    # -- next set ----------------------------------------------------------------------------
    def next(self, x: int) -> tuple[int, ...]:
        """Options allowed next, in formula order; empty means the formula is complete."""
        got = self._cache.get(x)
        if got is None:
            out: list[int] = []
            self._next(0, x, out)
            got = tuple(out)
            if len(self._cache) >= _CACHE_LIMIT:
                self._cache.clear()
            self._cache[x] = got
        return got

    def _next(self, i: int, x: int, out: list[int]) -> None:
        if not self.mask[i] & ~x:
            return
        kind = self.kind[i]
        if kind == _ATOM:
            out.append(self.atom[i])
        elif kind == SEQ:
            for c in self.children[i]:
                before = len(out)
                self._next(c, x, out)
                if len(out) > before:
                    return
        elif kind == ALT:
            for c in self.children[i]:
                if self.mask[c] & x:
                    self._next(c, x, out)
                    return
            for c in self.children[i]:
                self._next(c, x, out)
        else:
            for c in self.children[i]:
                self._next(c, x, out)

    # -- bounds ------------------------------------------------------------------------------
    def remaining_sum(self, x: int, inc: list[int]) -> int:
        """Least total of ``inc`` over the options still needed to complete from ``x``."""
        return self._sum(0, x, inc)

    def _sum(self, i: int, x: int, inc: list[int]) -> int:
        if not self.mask[i] & ~x:
            return 0
        kind = self.kind[i]
        if kind == _ATOM:
            return inc[self.atom[i]]
        kids = self.children[i]
        if kind == ALT:
            for c in kids:
                if self.mask[c] & x:
                    return self._sum(c, x, inc)
            return min(self._sum(c, x, inc) for c in kids)
        return sum(self._sum(c, x, inc) for c in kids)

    def required_groups(self, x: int) -> list[int]:
        """Bitmasks of option groups of which at least one member must still be assigned."""
        out: list[int] = []
        self._groups(0, x, out)
        return out

    def _groups(self, i: int, x: int, out: list[int]) -> None:
        if not self.mask[i] & ~x:
            return
        kind = self.kind[i]
        if kind == _ATOM:
            out.append(self.mask[i])
            return
        kids = self.children[i]
        if kind == ALT:
            for c in kids:
                if self.mask[c] & x:
                    self._groups(c, x, out)
                    return
            if all(self._needs_one(c, x) for c in kids):
                out.append(self.mask[i] & ~x)
            return
        for c in kids:
            self._groups(c, x, out)

    def _needs_one(self, i: int, x: int) -> bool:
        """True if completing subtree ``i`` from ``x`` needs at least one more option."""
        if not self.mask[i] & ~x:
            return False
        kind = self.kind[i]
        if kind == _ATOM:
            return True
        kids = self.children[i]
        if kind == ALT:
            return all(self._needs_one(c, x) for c in kids) if kids else False
        return any(self._needs_one(c, x) for c in kids)

    # -- structure ---------------------------------------------------------------------------
    def alternatives(self, a: int) -> list[int]:
        """Options that may stand in for ``a`` in any solution (choice-only ancestry), ``a`` first.

        Used by local search to switch e.g. a line search's forward and reverse options."""
        top = self.atom_node[a]
        while True:
            p = self.parent[top]
            if p < 0 or not (self.kind[p] == ALT or len(self.children[p]) == 1):
                break
            top = p
        out: list[int] = []
        stack = [top]
        while stack:
            i = stack.pop()
            if self.kind[i] == _ATOM:
                if self.atom[i] != a:
                    out.append(self.atom[i])
            elif self.kind[i] == ALT or len(self.children[i]) == 1:
                stack.extend(self.children[i])
        return [a, *sorted(out)]
