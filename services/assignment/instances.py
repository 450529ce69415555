"""Seeded synthetic instances (points in a plane, straight-line travel at a fixed speed).

Shared by the tests and ``tools/bench/assignment.py`` so that both talk about the same problems.
"""

from __future__ import annotations

import math
import random
from collections.abc import Callable

from services.assignment.algebra import TaskComposition, mission_formula
from services.assignment.problem import Instance, Option, build

SPEED_M_S = 22.0


def _sampler(rng: random.Random, size_m: float) -> Callable[[], tuple[float, float]]:
    """Uniform random points of a ``size_m`` square, drawn from ``rng``."""
    return lambda: (rng.uniform(0, size_m), rng.uniform(0, size_m))


def ms(a: tuple[float, float], b: tuple[float, float]) -> int:
    """Straight-line travel time in ms at :data:`SPEED_M_S`."""
    return round(math.dist(a, b) / SPEED_M_S * 1000)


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
    point = _sampler(rng, size_m)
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


def mixed(
    n_vehicles: int,
    n_tasks: int,
    seed: int,
    *,
    shares: tuple[float, float] = (0.6, 0.25),
    size_m: float = 10_000.0,
    line_m: float = 800.0,
    lane_m: float = 200.0,
) -> Instance:
    """Points, lines and areas, as the planner offers them after pruning unreachable options.

    ``shares`` are the fractions of point and line tasks (the rest are areas: 20 x 200 gives
    120 / 50 / 30). A point has one option, a line two (forward, reverse), an area one option
    per vehicle, eligible only to that vehicle, entering at the corner nearest its start and
    sweeping lanes ``lane_m`` apart to the opposite corner."""
    rng = random.Random(seed)
    point = _sampler(rng, size_m)
    vehicles = [10 + i for i in range(n_vehicles)]
    starts = {v: point() for v in vehicles}
    n_points = round(n_tasks * shares[0])
    n_lines = round(n_tasks * shares[1])
    options: list[Option] = []
    ends: dict[tuple[int, int], tuple[tuple[float, float], tuple[float, float]]] = {}
    plans: dict[int, TaskComposition] = {}
    tasks = [100 + i for i in range(n_tasks)]
    for i, t in enumerate(tasks):
        if i < n_points:
            p = point()
            options.append(Option(t, 1, 0))
            ends[(t, 1)] = (p, p)
            plans[t] = TaskComposition("+(p1)", (1,))
        elif i < n_points + n_lines:
            a = point()
            heading = rng.uniform(0, 2 * math.pi)
            b = (a[0] + line_m * math.cos(heading), a[1] + line_m * math.sin(heading))
            options += [Option(t, 1, ms(a, b)), Option(t, 2, ms(a, b))]
            ends[(t, 1)], ends[(t, 2)] = (a, b), (b, a)
            plans[t] = TaskComposition("+(p1 p2)", (1, 2))
        else:
            (x, y), side = point(), rng.uniform(500.0, 1500.0)
            corners = [(x, y), (x + side, y), (x + side, y + side), (x, y + side)]
            sweep = ms((0, 0), (side * (side / lane_m + 1), 0))
            ids = []
            for j, v in enumerate(vehicles, start=1):
                c = min(range(4), key=lambda c, v=v: math.dist(corners[c], starts[v]))
                options.append(Option(t, j, sweep, (v,)))
                ends[(t, j)] = (corners[c], corners[(c + 2) % 4])
                ids.append(j)
            plans[t] = TaskComposition("+(" + " ".join(f"p{j}" for j in ids) + ")", tuple(ids))
    root = mission_formula("", tasks, plans)
    eligible = {(o.task, o.option): o.eligible for o in options}
    travel: dict[tuple[int, tuple[int, int] | None, tuple[int, int]], int] = {}
    for v in vehicles:
        mine = [key for key in ends if not eligible[key] or v in eligible[key]]
        for key in mine:
            begin = ends[key][0]
            travel[(v, None, key)] = ms(starts[v], begin)
            for frm in mine:
                if frm[0] != key[0]:
                    travel[(v, frm, key)] = ms(ends[frm][1], begin)
    return build(vehicles, options, root, travel)
