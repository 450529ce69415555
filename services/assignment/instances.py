"""Seeded synthetic instances (points in a plane, straight-line travel at a fixed speed).

Shared by the tests and ``tools/bench/assignment.py`` so that both talk about the same problems.
"""

from __future__ import annotations

import math
import random

from services.assignment.algebra import TaskComposition, mission_formula
from services.assignment.problem import Instance, Option, build

SPEED_M_S = 22.0


def euclidean(
    n_vehicles: int,
    n_tasks: int,
    seed: int,
    *,
    lines: bool = False,
    size_m: float = 10_000.0,
    line_m: float = 800.0,
    relationships: str = "",
    task_cost_ms: tuple[int, int] = (0, 0),
) -> Instance:
    """Vehicles and tasks at random points of a ``size_m`` square.

    ``lines`` makes each task a line search with two options, forward and reverse along a
    random segment (on-task time = its length at :data:`SPEED_M_S`); otherwise a point task with
    one option whose on-task time is drawn from ``task_cost_ms``."""
    rng = random.Random(seed)

    def point() -> tuple[float, float]:
        return (rng.uniform(0, size_m), rng.uniform(0, size_m))

    def ms(a: tuple[float, float], b: tuple[float, float]) -> int:
        return round(math.dist(a, b) / SPEED_M_S * 1000)

    vehicles = [10 + i for i in range(n_vehicles)]
    starts = {v: point() for v in vehicles}
    options: list[Option] = []
    ends: dict[tuple[int, int], tuple[tuple[float, float], tuple[float, float]]] = {}
    plans: dict[int, TaskComposition] = {}
    tasks = [100 + i for i in range(n_tasks)]
    for t in tasks:
        if lines:
            a = point()
            heading = rng.uniform(0, 2 * math.pi)
            b = (a[0] + line_m * math.cos(heading), a[1] + line_m * math.sin(heading))
            on_task = ms(a, b)
            options += [Option(t, 1, on_task), Option(t, 2, on_task)]
            ends[(t, 1)], ends[(t, 2)] = (a, b), (b, a)
            plans[t] = TaskComposition("+(p1 p2)", (1, 2))
        else:
            p = point()
            options.append(Option(t, 1, rng.randint(*task_cost_ms)))
            ends[(t, 1)] = (p, p)
            plans[t] = TaskComposition("+(p1)", (1,))
    root = mission_formula(relationships, tasks, plans)
    travel: dict[tuple[int, tuple[int, int] | None, tuple[int, int]], int] = {}
    for v in vehicles:
        for key, (begin, _) in ends.items():
            travel[(v, None, key)] = ms(starts[v], begin)
            for frm, (_, end) in ends.items():
                if frm[0] != key[0]:
                    travel[(v, frm, key)] = ms(end, begin)
    return build(vehicles, options, root, travel)
