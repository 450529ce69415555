"""Process algebra (uxas-services §4): parsing, task→option substitution and the next-set rule.

A formula is ``op "(" child* ")"`` or an atom ``p<digits>``; ``.`` is sequence, ``+`` is choice
(exactly one child is done) and ``|`` is parallel. The parser is a small recursive descent that
reports the position and what it expected, instead of the original's crash on a bad nested atom.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass

SEQ, ALT, PAR = ".", "+", "|"
OPERATORS = (SEQ, ALT, PAR)


class AlgebraError(ValueError):
    """A formula that cannot be used: a parse error, an unknown atom or a duplicated one."""


class AlgebraParseError(AlgebraError):
    """A syntax error at ``position`` (0-based) of ``text``; ``expected`` says what would fit."""

    def __init__(self, text: str, position: int, expected: str):
        found = repr(text[position]) if position < len(text) else "end of text"
        super().__init__(
            f"algebra parse error at position {position} of '{text}': "
            f"expected {expected}, found {found}"
        )
        self.text = text
        self.position = position
        self.expected = expected


@dataclass(frozen=True, slots=True)
class Atom:
    """``p<id>``; after substitution ``key`` is whatever the caller mapped the id to."""

    key: Hashable
    position: int = 0


@dataclass(frozen=True, slots=True)
class Op:
    kind: str
    children: tuple[Atom | Op, ...]
    position: int = 0


Node = Atom | Op


def parse(text: str) -> Node:
    """Parse a whole formula; anything after it but whitespace is an error."""
    parser = _Parser(text)
    parser.skip_space()
    node = parser.formula()
    parser.skip_space()
    if parser.i != len(text):
        raise AlgebraParseError(text, parser.i, "end of formula")
    return node


class _Parser:
    def __init__(self, text: str):
        self.text = text
        self.i = 0

    def peek(self) -> str:
        return self.text[self.i] if self.i < len(self.text) else ""

    def skip_space(self) -> None:
        while self.i < len(self.text) and self.text[self.i].isspace():
            self.i += 1

    def formula(self) -> Node:
        start, c = self.i, self.peek()
        if c in OPERATORS and c:
            self.i += 1
            if self.peek() != "(":
                raise AlgebraParseError(self.text, self.i, f"'(' right after operator '{c}'")
            self.i += 1
            children: list[Node] = []
            while True:
                self.skip_space()
                if self.peek() == ")":
                    self.i += 1
                    return Op(c, tuple(children), start)
                if not self.peek():
                    raise AlgebraParseError(self.text, self.i, f"')' closing '{c}(' at {start}")
                children.append(self.formula())
        if c == "p":
            self.i += 1
            digits_at = self.i
            while self.peek().isdigit():
                self.i += 1
            if self.i == digits_at:
                raise AlgebraParseError(self.text, self.i, "digits after 'p'")
            if self.peek() and not (self.peek().isspace() or self.peek() == ")"):
                raise AlgebraParseError(self.text, self.i, "a space or ')' after an atom")
            return Atom(int(self.text[digits_at : self.i]), start)
        raise AlgebraParseError(
            self.text, self.i, "an operator '.', '+', '|' followed by '(' or an atom 'p<id>'"
        )


def atoms(node: Node) -> list[Atom]:
    """Atoms in formula (left-to-right) order."""
    if isinstance(node, Atom):
        return [node]
    out: list[Atom] = []
    for child in node.children:
        out.extend(atoms(child))
    return out


def substitute(node: Node, replace: Callable[[Atom], Node]) -> Node:
    """A copy of ``node`` with every atom replaced by ``replace(atom)``."""
    if isinstance(node, Atom):
        return replace(node)
    return Op(node.kind, tuple(substitute(c, replace) for c in node.children), node.position)


def drop_alternatives(node: Node, drop: Callable[[Atom], bool]) -> Node:
    """A copy of ``node`` without the atoms ``drop`` picks that are children of a choice
    (``+``) with at least one child that stays; a choice all of whose children would go, and
    every atom outside a choice, stay as they are (so an impossible formula stays impossible,
    with its reasons)."""
    if isinstance(node, Atom):
        return node
    children = tuple(drop_alternatives(c, drop) for c in node.children)
    if node.kind == ALT:
        kept = tuple(c for c in children if not (isinstance(c, Atom) and drop(c)))
        if kept:
            children = kept
    return Op(node.kind, children, node.position)


def to_text(node: Node) -> str:
    """The formula back as text, in the spelling the original produces."""
    if isinstance(node, Atom):
        return f"p{node.key}"
    return f"{node.kind}(" + " ".join(to_text(c) for c in node.children) + ")"


@dataclass(frozen=True, slots=True)
class TaskComposition:
    """One task's answer: its Composition text over ``p<OptionID>`` and its option ids."""

    composition: str
    option_ids: tuple[int, ...]


def mission_formula(
    relationships: str, task_list: Sequence[int], tasks: Mapping[int, TaskComposition]
) -> Node:
    """The option-level mission formula whose atoms are ``(TaskID, OptionID)`` keys.

    Each ``p<TaskID>`` of ``relationships`` is replaced by that task's Composition; an empty
    ``relationships`` puts every task of ``task_list`` in parallel. An empty Composition means a
    choice of any one option. Raises :class:`AlgebraError` naming the task or atom at fault.
    """

    def task_formula(task_id: int) -> Node:
        plan = tasks.get(task_id)
        if plan is None or not plan.option_ids:
            raise AlgebraError(f"Composition not found for Task Id[{task_id}]")
        text = plan.composition.strip()
        if not text:
            text = "+(" + " ".join(f"p{o}" for o in plan.option_ids) + ")"
        try:
            local = parse(text)
        except AlgebraParseError as exc:
            raise AlgebraError(f"task {task_id} Composition: {exc}") from None
        known = set(plan.option_ids)

        def option_atom(a: Atom) -> Atom:
            if a.key not in known:
                raise AlgebraError(
                    f"task {task_id} Composition '{text}' names option p{a.key} "
                    f"(position {a.position}), which the task did not offer"
                )
            return Atom((task_id, a.key), a.position)

        return substitute(local, option_atom)

    if relationships.strip():
        top = parse(relationships)
        formula = substitute(top, lambda a: task_formula(a.key))
        seen_tasks: set[int] = set()
        for a in atoms(top):
            if a.key in seen_tasks:
                raise AlgebraError(f"task p{a.key} appears twice in '{relationships}'")
            seen_tasks.add(a.key)
    else:
        formula = Op(PAR, tuple(task_formula(t) for t in task_list))
    seen: set[Hashable] = set()
    for a in atoms(formula):
        if a.key in seen:
            raise AlgebraError(f"option p{a.key[1]} of task {a.key[0]} appears twice")
        seen.add(a.key)
    return formula
