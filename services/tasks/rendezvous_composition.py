"""The process algebra of a RendezvousTask (uxas-tasks-extended §12): every participant at
once, each vehicle at most once and each rendezvous state once, as alternatives the assignment
chooses between."""

from __future__ import annotations

import itertools
from collections.abc import Callable

MAX_ALTERNATIVES = 64


def rendezvous_composition(
    lists: list[tuple[int, list[int]]], participants: int, again: Callable[[int], int]
) -> tuple[str, str | None]:
    """(composition, None) for the vehicles' (id, option ids), or ("", why) if inconsistent:
    all K of ``participants`` at once, each vehicle at most once, each state once.

    An option used again in a later alternative is offered again as ``again(id)``: the
    assignment needs every atom of a formula to be distinct (with one atom in two alternatives,
    doing it would start both)."""
    n, sizes = len(lists), {len(ids) for _, ids in lists}
    if not lists:
        return "", "no requested vehicle may take a rendezvous state"
    if len(sizes) != 1:
        return "", f"vehicles have different numbers of rendezvous options {sorted(sizes)}"
    (size,) = sizes
    if size == 1 and n == participants:
        return ".( " + "".join(f"p{ids[0]} " for _, ids in lists) + ") ", None
    if size != participants or participants < 1 or n < participants:
        return "", (
            f"{n} vehicles with {size} rendezvous option(s) each cannot make "
            f"NumberOfParticipants {participants}"
        )
    used: set[int] = set()

    def atom(oid: int) -> str:
        oid = again(oid) if oid in used else oid
        used.add(oid)
        return f"p{oid} "

    alternatives = []
    for rho in itertools.permutations(range(participants)):
        for chosen in itertools.combinations(range(n), participants):
            picks = "".join(atom(lists[v][1][rho[j]]) for j, v in enumerate(chosen))
            alternatives.append(f".( {picks}) ")
            if len(alternatives) == MAX_ALTERNATIVES:
                return "+( " + "".join(alternatives) + ") ", None
    return "+( " + "".join(alternatives) + ") ", None
