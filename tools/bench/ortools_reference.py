"""OR-Tools' routing solver on an assignment :class:`Instance`: the benchmarks' yardstick.

Nodes are the options, one start node per vehicle and one shared free end node (open routes).
A task whose options are alternatives is a disjunction with no penalty (exactly one of them is
visited), except where each vehicle has at most one of them (an area): one node, meaning that
vehicle's option; eligibility restricts each node's vehicle variable; each vehicle has its own
transit callback (travel in, plus the on-task time of the option arrived at). MINMAX is a time
dimension with a global span cost; CUMULATIVE is the sum of arc costs. The answer is timed by
our own :class:`Tables`, so both solvers are measured the same way.

Only order-free formulas (no sequence constraints across tasks) are modelled; that is every
benchmark family.
"""

from __future__ import annotations

from services.assignment.costs import INF, MINMAX, Tables
from services.assignment.problem import Instance

_NO_LEG = 10**9  # an arc no route exists for: so dear no solution keeps it
_MATRIX_LIMIT = 4_000_000  # entries over all vehicles; above this, callbacks (less memory)
_SPAN_COEFFICIENT = 100


def _nodes(tb: Tables, inst: Instance) -> tuple[list[list[int]], list[list[int]]]:
    """Routing nodes as per-vehicle option indices (-1: not for that vehicle), and the groups
    of nodes of which exactly one is visited. A task whose alternatives give each vehicle at
    most one option (an area: each vehicle its own pass) is one node whose meaning depends on
    the vehicle, which is exact and far easier for OR-Tools than a disjunction across routes."""
    nodes: list[list[int]] = []
    groups: list[list[int]] = []
    seen: set[int] = set()
    for k in range(tb.n):
        if k in seen:
            continue
        group = inst.formula.alternatives(k)
        seen.update(group)
        per_vehicle = [[s for s in group if tb.inmin[vi][s] != INF] for vi in range(tb.V)]
        if len(group) > 1 and all(len(ss) <= 1 for ss in per_vehicle):
            nodes.append([ss[0] if ss else -1 for ss in per_vehicle])
            continue
        first = len(nodes)
        for s in group:
            nodes.append([s if tb.inmin[vi][s] != INF else -1 for vi in range(tb.V)])
        if len(group) > 1:
            groups.append(list(range(first, len(nodes))))
    return nodes, groups


def ortools_routes(inst: Instance, function: str, seconds: float) -> list[list[int]] | None:
    """Per-vehicle option-index routes of OR-Tools' best solution in ``seconds``, or None."""
    from ortools.constraint_solver import pywrapcp, routing_enums_pb2

    tb = Tables(inst, function)
    if not inst.formula.order_free:
        raise ValueError("the OR-Tools reference models order-free formulas only")
    nodes, groups = _nodes(tb, inst)
    n, nv = len(nodes), tb.V
    size = n + nv + 1
    end = n + nv
    manager = pywrapcp.RoutingIndexManager(size, nv, [n + vi for vi in range(nv)], [end] * nv)
    routing = pywrapcp.RoutingModel(manager)

    def leg(vi: int, a: int, b: int) -> int:
        if b >= n or a == end:  # into a start or the end, or out of the end: free
            return 0
        to = nodes[b][vi]
        frm = tb.start if a >= n else nodes[a][vi]
        t = None if to < 0 or frm < 0 else tb.tt[vi][frm][to]
        return _NO_LEG if t is None else t + tb.cost[to]

    callbacks: list[int] = []
    keep = []  # the Python callables must outlive the solve
    if size * size * nv <= _MATRIX_LIMIT:
        for vi in range(nv):
            matrix = [[leg(vi, a, b) for b in range(size)] for a in range(size)]
            callbacks.append(routing.RegisterTransitMatrix(matrix))
    else:
        for vi in range(nv):

            def transit(i: int, j: int, vi: int = vi) -> int:
                return leg(vi, manager.IndexToNode(i), manager.IndexToNode(j))

            keep.append(transit)
            callbacks.append(routing.RegisterTransitCallback(transit))
    for vi, cb in enumerate(callbacks):
        routing.SetArcCostEvaluatorOfVehicle(cb, vi)
    routing.AddDimensionWithVehicleTransits(callbacks, 0, 10**12, True, "time")
    if tb.function == MINMAX:
        routing.GetDimensionOrDie("time").SetGlobalSpanCostCoefficient(_SPAN_COEFFICIENT)
    for group in groups:
        routing.AddDisjunction([manager.NodeToIndex(g) for g in group])
    for g, per_vehicle in enumerate(nodes):
        allowed = [vi for vi in range(nv) if per_vehicle[vi] >= 0]
        if len(allowed) < nv:
            # -1: not visited (another node of its group is); SetAllowedVehiclesForIndex would
            # say the same, but its Python binding rejects every sequence in OR-Tools 9.15
            routing.VehicleVar(manager.NodeToIndex(g)).SetValues([-1, *allowed])
    params = pywrapcp.DefaultRoutingSearchParameters()
    params.first_solution_strategy = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    params.local_search_metaheuristic = (
        routing_enums_pb2.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH
    )
    params.time_limit.FromMilliseconds(int(seconds * 1000))
    sol = routing.SolveWithParameters(params)
    del keep
    if sol is None:
        return None
    routes = []
    for vi in range(nv):
        route, index = [], sol.Value(routing.NextVar(routing.Start(vi)))
        while not routing.IsEnd(index):
            route.append(nodes[manager.IndexToNode(index)][vi])
            index = sol.Value(routing.NextVar(index))
        routes.append(route)
    return routes


def ortools_cost(inst: Instance, function: str, seconds: float) -> int | None:
    """Objective of OR-Tools' best routes in ``seconds``, timed by our :class:`Tables`."""
    routes = ortools_routes(inst, function, seconds)
    if routes is None:
        return None
    tb = Tables(inst, function)
    cost = tb.objective(tb.finishes(routes))
    return None if cost == INF else int(cost)


__all__ = ["ortools_cost", "ortools_routes"]
