"""Assignment benchmark: our branch and bound against exhaustive search and OR-Tools.

    tools/run python -m tools.bench.assignment [--quick]

Prints figures measured in this one run (nothing here is asserted by the tests):
1. small instances (≤ 3 vehicles × 7 tasks): our cost vs the brute-force optimum, and times;
2. 2 vehicles × 72 line-search tasks (forward/reverse options): cost after < 2 s vs greedy;
3. 8 vehicles × 16 tasks, MINMAX: our best in 1.5 s vs OR-Tools' routing solver in 10 s on the
   same cost matrix (open routes, minimise the longest route time): ratio, target ≤ 1.02;
4. 05_AssignTasks through the whole pipeline on the bus: wall seconds from the AutomationRequest
   to its AutomationResponse, target < 0.3 s;
5. families vs OR-Tools (issue #15): for every family and seeds 1-3, our cost at the default
   budget and its wall, OR-Tools' cost in 10 s on the same instance, the ratio (target <= 1.00);
   with ``--before DIR`` (a copy of an older ``services/``, e.g.
   ``git archive HEAD services | tar -x -C DIR``) also that code's cost at its default budget
   (100 ms), run in a subprocess on the very same instance.
Instances are random points in a plane, straight-line travel at a fixed speed
(``services.assignment.instances``). ``--only families`` runs section 5 alone.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable

from services.assignment import exhaustive
from services.assignment.costs import CUMULATIVE, MINMAX
from services.assignment.instances import euclidean, mixed
from services.assignment.problem import Instance
from services.assignment.search import default_budget_s, solve
from tools.bench.ortools_reference import ortools_cost

SMALL = [  # (vehicles, tasks, line tasks?, relationships)
    (2, 5, True, ""),
    (3, 5, False, ""),
    (2, 6, False, ".(p100 p101 p102)"),
    (3, 6, False, "|(.(p100 +(p102 p104)) .(p101 p103 p105))"),
    (2, 7, False, ""),
    (3, 7, False, ""),
]


def small(seeds: int) -> bool:
    print("1. small instances: branch and bound vs exhaustive search")
    print(f"   {'instance':<26}{'fn':<11}{'ours':>9}{'exhaustive':>11}  equal  ours s  exh s")
    all_equal = True
    for v, n, lines, rel in SMALL:
        for seed in range(seeds):
            inst = euclidean(v, n, seed, lines=lines, relationships=rel, task_cost_ms=(0, 60_000))
            for fn in (MINMAX, CUMULATIVE):
                t0 = time.perf_counter()
                got = solve(inst, fn, time_budget_s=None)
                ours_s = time.perf_counter() - t0
                t0 = time.perf_counter()
                ref = exhaustive.by_partitions(inst, fn)
                ref_s = time.perf_counter() - t0
                equal = got.cost == ref and got.optimal
                all_equal &= equal
                name = f"{v}x{n}{' lines' if lines else ''}{' rel' if rel else ''} s{seed}"
                mark = "yes" if equal else "NO"
                print(
                    f"   {name:<26}{fn:<11}{got.cost:>9}{int(ref):>11}  {mark:<5}"
                    f"{ours_s:>7.3f}{ref_s:>7.2f}"
                )
    print(f"   -> equal to the exhaustive optimum on every instance: {all_equal}")
    return all_equal


def long_lines(seeds: int) -> None:
    print("2. 2 vehicles x 72 line-search tasks (2 options each), MINMAX, budget 1.5 s")
    for seed in range(seeds):
        t0 = time.perf_counter()
        inst = euclidean(2, 72, seed, lines=True, size_m=20_000)
        got = solve(inst, MINMAX, time_budget_s=1.5)
        wall = time.perf_counter() - t0
        print(
            f"   seed {seed}: cost {got.cost} ms vs greedy {got.greedy_cost} ms "
            f"(ratio {got.cost / got.greedy_cost:.3f}), {wall:.2f} s wall incl. setup, "
            f"{got.nodes} nodes, optimal proven: {got.optimal}"
        )


def versus_ortools(seeds: int, or_seconds: float) -> None:
    print(f"3. 8 vehicles x 16 tasks, MINMAX: ours in 1.5 s vs OR-Tools routing in {or_seconds} s")
    try:
        import ortools  # noqa: F401
    except ImportError:
        print("   OR-Tools is not installed: .venv/bin/pip install -e '.[bench]'")
        return
    ratios = []
    for seed in range(seeds):
        inst = euclidean(8, 16, seed, task_cost_ms=(0, 120_000))
        got = solve(inst, MINMAX, time_budget_s=1.5)
        ref = ortools_cost(inst, MINMAX, or_seconds)
        ratio = got.cost / ref
        ratios.append(ratio)
        print(
            f"   seed {seed}: ours {got.cost} ms ({got.seconds:.2f} s, {got.nodes} nodes, "
            f"optimal proven: {got.optimal}), OR-Tools {ref} ms, ratio {ratio:.4f}"
        )
    print(f"   -> worst ratio {max(ratios):.4f} (target <= 1.02)")


def assign_tasks_end_to_end(repeats: int = 3) -> None:
    """Wall time of 05_AssignTasks' request → response, scenario messages before it excluded."""
    from pathlib import Path

    from services.bus import Bus
    from services.messages import cmasi
    from services.runner import build
    from services.scenario import load_scenario

    cfg = (
        Path(__file__).resolve().parents[3]
        / "shared/scenarios/openuxas/05_AssignTasks/AssignTasks_cfg.xml"
    )
    print("4. 05_AssignTasks AutomationRequest -> AutomationResponse (whole pipeline, wall)")
    for k in range(repeats):
        scenario = load_scenario(cfg)
        bus = Bus()
        answered: list[float] = []

        def see(env, answered=answered) -> None:
            if type(env.msg) is cmasi.AutomationResponse:
                answered.append(time.perf_counter())

        bus.observers.append(see)
        run = build(scenario, bus)
        request_at = next(
            m.t_ms for m in scenario.messages if isinstance(m.msg, cmasi.AutomationRequest)
        )
        bus.run_until(request_at - 1)
        t0 = time.perf_counter()
        run.run()
        wall = answered[0] - t0 if answered else float("nan")
        print(f"   run {k + 1}: {wall:.3f} s (target < 0.3 s, ratio {wall / 0.3:.2f})")


FAMILIES: dict[str, Callable[[int], Instance]] = {
    "2x16 points": lambda seed: euclidean(2, 16, seed),
    "2x32 points": lambda seed: euclidean(2, 32, seed),
    "2x32 lines": lambda seed: euclidean(2, 32, seed, lines=True),
    "2x72 lines": lambda seed: euclidean(2, 72, seed, lines=True, size_m=20_000),
    "8x16 points": lambda seed: euclidean(8, 16, seed, task_cost_ms=(0, 120_000)),
    "4x32 mixed": lambda seed: mixed(4, 32, seed),
    "20x200 mixed": lambda seed: mixed(20, 200, seed, size_m=40_000),
}
BEFORE_BUDGET_S = 0.1  # TimeBudget_ms's default before the budget scaled with the instance

# Runs in the older code's directory: rebuilds the instance from plain data with that code's
# own classes and prints its cost and search wall.
_BEFORE_SCRIPT = """
import pickle, sys, time
from services.assignment.algebra import parse
from services.assignment.problem import Instance, Option
from services.assignment.search import solve
vehicles, options, formula, travel, budget = pickle.load(sys.stdin.buffer)
inst = Instance(vehicles, [Option(*o) for o in options], parse(formula), travel)
t0 = time.perf_counter()
res = solve(inst, "MINMAX", time_budget_s=budget)
print(res.cost, time.perf_counter() - t0)
"""


def _before(directory: str, inst: Instance) -> tuple[int | None, float]:
    """Cost and search wall of the code in ``directory`` on ``inst`` (a subprocess)."""
    import os
    import pickle
    import subprocess

    from services.assignment.algebra import to_text

    data = (
        inst.vehicles,
        [(o.task, o.option, o.cost, o.eligible) for o in inst.options],
        to_text(inst.root),
        inst.travel,
        BEFORE_BUDGET_S,
    )
    env = dict(os.environ, PYTHONPATH=directory)
    out = subprocess.run(
        [sys.executable, "-c", _BEFORE_SCRIPT],
        input=pickle.dumps(data),
        capture_output=True,
        cwd=directory,
        env=env,
        check=True,
    ).stdout.split()
    return (None if out[0] == b"None" else int(out[0])), float(out[1])


def families(or_seconds: float, before: str | None, names: list[str] | None = None) -> None:
    print(f"5. families vs OR-Tools {or_seconds:g} s, MINMAX, ours at the default budget")
    head = f"   {'family':<14}{'seed':>4}{'budget s':>9}{'ours':>10}{'wall s':>7}"
    head += f"{'OR-Tools':>10}{'ratio':>7}"
    if before:
        head += f"{'before':>10}{'wall s':>7}{'ratio':>7}"
    print(head)
    worst: dict[str, float] = {}
    worst_before: dict[str, float] = {}
    no_plan: dict[str, int] = {}  # seeds the older code found no assignment for
    for name, make in FAMILIES.items():
        if names and name not in names:
            continue
        for seed in (1, 2, 3):
            inst = make(seed)
            budget = default_budget_s(inst)
            t0 = time.perf_counter()
            got = solve(inst, MINMAX, time_budget_s=budget)
            wall = time.perf_counter() - t0
            ref = ortools_cost(inst, MINMAX, or_seconds)
            ratio = got.cost / ref if got.cost and ref else float("nan")
            worst[name] = max(worst.get(name, 0.0), ratio)
            row = f"   {name:<14}{seed:>4}{budget:>9.2f}{got.cost!s:>10}{wall:>7.2f}"
            row += f"{ref!s:>10}{ratio:>7.3f}"
            if before:
                old, old_wall = _before(before, inst)
                old_ratio = old / ref if old and ref else float("nan")
                if old is None:
                    no_plan[name] = no_plan.get(name, 0) + 1
                else:
                    worst_before[name] = max(worst_before.get(name, 0.0), old_ratio)
                row += f"{old!s:>10}{old_wall:>7.2f}{old_ratio:>7.3f}"
            print(row, flush=True)
    for name, r in worst.items():
        line = f"   -> {name}: worst ratio {r:.3f} (target <= 1.00)"
        if name in worst_before:
            line += f", before {worst_before[name]:.3f}"
        if name in no_plan:
            line += f", before found no plan on {no_plan[name]} of 3 seeds"
        print(line)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer seeds, shorter OR-Tools runs")
    ap.add_argument("--only", choices=["families"], help="run one section")
    ap.add_argument("--before", metavar="DIR", help="older services/ to compare (section 5)")
    ap.add_argument("--family", action="append", help="section 5: only these families")
    args = ap.parse_args(argv)
    seeds = 1 if args.quick else 3
    or_seconds = 2.0 if args.quick else 10.0
    if args.only != "families":
        small(seeds)
        long_lines(seeds)
        versus_ortools(seeds, or_seconds)
        assign_tasks_end_to_end()
    families(or_seconds, args.before, args.family)
    return 0


if __name__ == "__main__":
    sys.exit(main())
