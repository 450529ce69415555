"""Assignment benchmark: our branch and bound against exhaustive search and OR-Tools.

    tools/run python -m tools.bench.assignment [--quick]

Prints figures measured in this one run (nothing here is asserted by the tests):
1. small instances (≤ 3 vehicles × 7 tasks): our cost vs the brute-force optimum, and times;
2. 2 vehicles × 72 line-search tasks (forward/reverse options): cost after < 2 s vs greedy;
3. 8 vehicles × 16 tasks, MINMAX: our best in 1.5 s vs OR-Tools' routing solver in 10 s on the
   same cost matrix (open routes, minimise the longest route time): ratio, target ≤ 1.02;
4. 05_AssignTasks through the whole pipeline on the bus: wall seconds from the AutomationRequest
   to its AutomationResponse, target < 0.3 s.
Instances are random points in a plane, straight-line travel at a fixed speed.
"""

from __future__ import annotations

import argparse
import sys
import time

from services.assignment import exhaustive
from services.assignment.costs import CUMULATIVE, MINMAX, Tables
from services.assignment.instances import euclidean
from services.assignment.problem import Instance
from services.assignment.search import solve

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


def ortools_minmax(inst: Instance, seconds: float) -> int | None:
    """Longest route time of OR-Tools' best open-route VRP solution (one option per task)."""
    from ortools.constraint_solver import pywrapcp, routing_enums_pb2

    tb = Tables(inst, MINMAX)
    n, nv = tb.n, tb.V
    starts = [n + vi for vi in range(nv)]
    end = n + nv  # one shared end node: leaving for it costs nothing (open routes)
    manager = pywrapcp.RoutingIndexManager(n + nv + 1, nv, starts, [end] * nv)
    routing = pywrapcp.RoutingModel(manager)

    def transit(i: int, j: int) -> int:
        a, b = manager.IndexToNode(i), manager.IndexToNode(j)
        if a == end or b >= n:  # into a start or the end, or out of the end: free
            return 0
        if a >= n:
            leg = tb.tt[a - n][tb.start][b]
        else:
            leg = tb.tt[0][a][b]
        return 10**9 if leg is None else leg + tb.cost[b]

    cb = routing.RegisterTransitCallback(transit)
    routing.SetArcCostEvaluatorOfAllVehicles(cb)
    routing.AddDimension(cb, 0, 10**10, True, "time")
    routing.GetDimensionOrDie("time").SetGlobalSpanCostCoefficient(100)
    params = pywrapcp.DefaultRoutingSearchParameters()
    params.first_solution_strategy = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    params.local_search_metaheuristic = (
        routing_enums_pb2.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH
    )
    params.time_limit.FromMilliseconds(int(seconds * 1000))
    sol = routing.SolveWithParameters(params)
    if sol is None:
        return None
    finish = []
    for vi in range(nv):
        route, index = [], sol.Value(routing.NextVar(routing.Start(vi)))
        while not routing.IsEnd(index):
            route.append(manager.IndexToNode(index))
            index = sol.Value(routing.NextVar(index))
        finish.append(tb.route_time(vi, route))  # timed by our own tables: same costs
    return int(max(finish))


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
        ref = ortools_minmax(inst, or_seconds)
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


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer seeds, shorter OR-Tools runs")
    args = ap.parse_args(argv)
    seeds = 1 if args.quick else 3
    small(seeds)
    long_lines(seeds)
    versus_ortools(seeds, 2.0 if args.quick else 10.0)
    assign_tasks_end_to_end()
    return 0


if __name__ == "__main__":
    sys.exit(main())
