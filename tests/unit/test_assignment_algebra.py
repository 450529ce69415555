"""Process algebra: parsing, rejection of bad strings, option substitution and the next-set rule."""

from __future__ import annotations

import pytest

from services.assignment.algebra import (
    AlgebraError,
    AlgebraParseError,
    Atom,
    Op,
    TaskComposition,
    atoms,
    mission_formula,
    parse,
    to_text,
)
from services.assignment.formula import Formula

ASSIGN_TASKS = "|(.(p1 +(p3 p5)) .(p2 p4 p6))"


def test_parse_atom_and_nested_formulas() -> None:
    assert parse("p7") == Atom(7, 0)
    node = parse(ASSIGN_TASKS)
    assert isinstance(node, Op) and node.kind == "|"
    seq1, seq2 = node.children
    assert seq1.kind == "." and [a.key for a in atoms(seq1)] == [1, 3, 5]
    assert seq1.children[1].kind == "+"
    assert [a.key for a in atoms(seq2)] == [2, 4, 6]
    assert to_text(node) == ASSIGN_TASKS


@pytest.mark.parametrize(
    "text, keys",
    [
        ("+(+(p10 p11 ) +(p12 p13 ) )", [10, 11, 12, 13]),  # LineSearch composition, spaces
        ("  |( p1   p2 )  ", [1, 2]),
        ("|(.(p1)+(p2))", [1, 2]),  # a nested operator may follow ')' directly
        ("+()", []),
        (".(|(+(p1 p2) p3) .(p4 +(p5 .(p6 p7))))", [1, 2, 3, 4, 5, 6, 7]),
    ],
)
def test_parse_valid_forms(text: str, keys: list[int]) -> None:
    assert [a.key for a in atoms(parse(text))] == keys


@pytest.mark.parametrize(
    "text, position, expected",
    [
        ("+ (p1 p2)", 1, "'(' right after operator '+'"),
        ("+(p1 p2", 7, "')' closing '+(' at 0"),
        ("+(px)", 3, "digits after 'p'"),
        ("+(p1p2)", 4, "a space or ')' after an atom"),
        ("|(.(p1 q3) p2)", 7, "an operator"),
        ("+(p1) p2", 6, "end of formula"),
        ("", 0, "an operator"),
        ("|(.(p1 +(p3 p5) .(p2 p4 p6))", 28, "')' closing '|(' at 0"),
    ],
)
def test_bad_strings_are_rejected_with_position(text: str, position: int, expected: str) -> None:
    with pytest.raises(AlgebraParseError) as err:
        parse(text)
    assert err.value.position == position
    assert err.value.expected.startswith(expected)
    assert f"position {position}" in str(err.value)


def _plans(*tasks: tuple[int, str, tuple[int, ...]]) -> dict[int, TaskComposition]:
    return {t: TaskComposition(c, ids) for t, c, ids in tasks}


def test_option_substitution_into_relationships() -> None:
    plans = _plans((1, "+(p1 p2)", (1, 2)), (2, "+(+(p1 p2) +(p3 p4))", (1, 2, 3, 4)))
    node = mission_formula(".(p2 p1)", [1, 2], plans)
    assert [a.key for a in atoms(node)] == [(2, 1), (2, 2), (2, 3), (2, 4), (1, 1), (1, 2)]
    assert node.kind == "." and [c.kind for c in node.children] == ["+", "+"]


def test_default_relationships_put_every_task_in_parallel() -> None:
    plans = _plans((5, "+(p1)", (1,)), (3, "", (7, 8)))
    node = mission_formula("", [5, 3], plans)
    assert node.kind == "|"
    assert [a.key for a in atoms(node)] == [(5, 1), (3, 7), (3, 8)]
    assert node.children[1].kind == "+"  # an empty Composition: choose any one option


def test_substitution_errors_name_the_problem() -> None:
    plans = _plans((1, "+(p1)", (1,)), (2, "+(p1 p9)", (1, 2)))
    with pytest.raises(AlgebraError, match=r"Composition not found for Task Id\[3\]"):
        mission_formula(".(p1 p3)", [1, 3], plans)
    with pytest.raises(AlgebraError, match="names option p9"):
        mission_formula("", [2], plans)
    with pytest.raises(AlgebraError, match="appears twice"):
        mission_formula("|(p1 p1)", [1], plans)
    with pytest.raises(AlgebraParseError):
        mission_formula("|(p1 p2", [1, 2], plans)


def _formula(text: str) -> tuple[Formula, dict[int, int]]:
    node = parse(text)
    index = {a.key: i for i, a in enumerate(atoms(node))}
    return Formula(node, index), index


def _next(f: Formula, index: dict[int, int], done: list[int]) -> list[int]:
    back = {i: k for k, i in index.items()}
    x = 0
    for k in done:
        x |= 1 << index[k]
    return [back[i] for i in f.next(x)]


def test_next_set_of_the_assign_tasks_algebra() -> None:
    f, ix = _formula(ASSIGN_TASKS)
    assert _next(f, ix, []) == [1, 2]
    assert _next(f, ix, [2]) == [1, 4]
    assert _next(f, ix, [1]) == [3, 5, 2]
    assert _next(f, ix, [1, 5]) == [2]  # the choice is made: 3 is no longer allowed
    assert _next(f, ix, [1, 3, 2, 4]) == [6]
    assert _next(f, ix, [1, 3, 2, 4, 6]) == []  # complete


def test_next_set_rules_for_each_operator() -> None:
    f, ix = _formula("+(.(p1 p2) |(p3 p4))")
    assert _next(f, ix, []) == [1, 3, 4]
    assert _next(f, ix, [3]) == [4]  # started branch only
    assert _next(f, ix, [1]) == [2]
    f, ix = _formula(".(+() p1)")
    assert _next(f, ix, []) == [1]  # an empty child is already complete


def test_order_free_and_alternatives() -> None:
    f, ix = _formula("|(+(+(p10 p11) +(p12 p13)) p2)")
    assert f.order_free
    assert f.alternatives(ix[11]) == [ix[11], ix[10], ix[12], ix[13]]
    assert f.alternatives(ix[2]) == [ix[2]]
    assert not _formula(ASSIGN_TASKS)[0].order_free
