"""AssignmentTreeBranchBoundService: collects a request's options and cost matrix, runs the
branch and bound of :mod:`services.assignment.search`, publishes the TaskAssignmentSummary.

Wall time is the one thing this service reads besides messages: the search's time budget,
through ``time_source`` (tests inject their own; the node limit is the deterministic control).
A search the budget cut is followed by a ServiceStatus "AssignmentSearchCuts" naming the request
and where the cuts fell, and "AssignmentSearchHelper" where a helper's chain of walks was cut
(or "lost"); ``replay_cuts`` and ``replay_helpers`` given back (gcs replay) make a rerun stop at
the same points, so its plan is the same however fast the machine and however many its CPUs.
"""

from __future__ import annotations

import time
import xml.etree.ElementTree as ET
from collections.abc import Callable

from services.assignment.algebra import AlgebraError
from services.assignment.costs import cost_function
from services.assignment.cuts import CutClock, Helper
from services.assignment.problem import InputError, from_messages
from services.assignment.search import Result, default_budget_s, solve
from services.assignment.walker import ForkWalker
from services.context import ScenarioContext
from services.messages import cmasi, uxtask
from services.service import Service, register

NO_RESPONSE = "No UniqueAutomationResponse"
SEARCH_CUTS = "AssignmentSearchCuts"
SEARCH_HELPER = "AssignmentSearchHelper"
HELPER_LOST = "lost"


def format_cuts(cuts: list[tuple[int, float]]) -> str:
    """``reading:limit_s`` pairs, limits written exactly (repr), separated by spaces."""
    return " ".join(f"{n}:{limit!r}" for n, limit in cuts)


def parse_cuts(text: str) -> list[tuple[int, float]]:
    """The inverse of format_cuts; ValueError on anything else."""
    out = []
    for part in text.split():
        n, _, limit = part.partition(":")
        out.append((int(n), float(limit)))
    return out


def format_helper(helper: Helper) -> str:
    """A helper's cuts as :func:`format_cuts` writes them, or "lost"."""
    return HELPER_LOST if helper.lost else format_cuts(helper.cuts)


def parse_helper(text: str) -> Helper:
    """The inverse of format_helper; ValueError on anything else."""
    return Helper(lost=True) if text.strip() == HELPER_LOST else Helper(parse_cuts(text))


@register
class AssignmentTreeBranchBoundService(Service):
    """Config: ``NumberNodesMaximum`` (0 = no limit; > 0 stops once that many nodes exist and an
    assignment is known), ``CostFunction`` (MINMAX | CUMULATIVE), ``TimeBudget_ms`` (wall-time
    budget of one search; 0 = none; by default it grows with the instance, 0.3 s to 10 s, see
    :func:`~services.assignment.search.default_budget_s`; small problems are proven optimal, and
    the search stops, well inside it), ``WalkChains`` (2, the default: a forked helper walks a
    second chain of the local search at the same time on another CPU, where there is one and no
    other thread runs; 1: the search walks alone).

    ``results`` holds one ``{"RequestID", "Cost", "Optimal", "Nodes", "Seconds"}`` per request
    handled, in order, for the plan JSON (Cost is None when no assignment was found; Seconds is
    wall time). ``replay_cuts`` {RequestID: cuts} and ``replay_helpers`` {RequestID: Helper}:
    searches to stop where a logged run did."""

    TYPE_NAME = "AssignmentTreeBranchBoundService"

    def __init__(
        self,
        context: ScenarioContext | None = None,
        name: str | None = None,
        time_source: Callable[[], float] = time.perf_counter,
    ):
        super().__init__(context, name)
        self.time_source = time_source
        self.node_limit = 0
        self.function = cost_function("MINMAX")
        self.budget_ms: int | None = None  # None: scaled to the instance (default_budget_s)
        self.chains = 2
        self.results: list[dict] = []
        self.replay_cuts: dict[int, list[tuple[int, float]]] = {}
        self.replay_helpers: dict[int, Helper] = {}
        self.last_result: Result | None = None
        self._requests: dict[int, uxtask.UniqueAutomationRequest] = {}
        self._plans: dict[int, dict[int, uxtask.TaskPlanOptions]] = {}
        self._matrices: dict[int, uxtask.AssignmentCostMatrix] = {}

    def configure(self, element: ET.Element | None = None, **attrs: str) -> None:
        super().configure(element, **attrs)
        self.node_limit = max(0, self.param("NumberNodesMaximum", 0, int))
        self.function = cost_function(self.param("CostFunction", "MINMAX", str))
        budget = self.param("TimeBudget_ms", None, int)
        self.budget_ms = None if budget is None else max(0, budget)
        self.chains = 2 if self.param("WalkChains", 2, int) >= 2 else 1

    def start(self) -> None:
        self.on(uxtask.UniqueAutomationRequest, self._on_request)
        self.on(uxtask.TaskPlanOptions, self._on_options)
        self.on(uxtask.AssignmentCostMatrix, self._on_matrix)

    # -- collecting ---------------------------------------------------------------------------
    def _on_request(self, msg: uxtask.UniqueAutomationRequest) -> None:
        self._requests[msg.RequestID] = msg
        self._try(msg.RequestID)

    def _on_options(self, msg: uxtask.TaskPlanOptions) -> None:
        self._plans.setdefault(msg.CorrespondingAutomationRequestID, {})[msg.TaskID] = msg
        self._try(msg.CorrespondingAutomationRequestID)

    def _on_matrix(self, msg: uxtask.AssignmentCostMatrix) -> None:
        self._matrices[msg.CorrespondingAutomationRequestID] = msg
        self._try(msg.CorrespondingAutomationRequestID)

    def _try(self, rid: int) -> None:
        request, matrix = self._requests.get(rid), self._matrices.get(rid)
        plans = self._plans.get(rid, {})
        if request is None or matrix is None:
            return
        if any(t not in plans for t in request.OriginalRequest.TaskList):
            return
        del self._requests[rid], self._matrices[rid]
        self._plans.pop(rid, None)
        self._assign(request, plans, matrix)

    # -- solving ------------------------------------------------------------------------------
    def _assign(
        self,
        request: uxtask.UniqueAutomationRequest,
        plans: dict[int, uxtask.TaskPlanOptions],
        matrix: uxtask.AssignmentCostMatrix,
    ) -> None:
        rid = request.RequestID
        try:
            inst = from_messages(request, plans, matrix)
        except (AlgebraError, InputError) as exc:
            self._record(rid, None)
            self.status(cmasi.ServiceStatusType.Error, NO_RESPONSE, f"AssignmentTree: {exc}")
            return
        if self.budget_ms is None:
            budget: float | None = default_budget_s(inst)
        else:
            budget = self.budget_ms / 1000.0 if self.budget_ms else None
        replayed = rid in self.replay_cuts
        clock = CutClock(self.replay_cuts[rid]) if replayed else self.time_source
        walker = ForkWalker() if self.chains == 2 and not replayed else None
        helper = self.replay_helpers.get(rid) if replayed else None
        t0 = time.perf_counter()
        res = solve(inst, self.function, self.node_limit, budget, clock, True, walker, helper)
        res.seconds = time.perf_counter() - t0
        self.last_result = res
        self._record(rid, res)
        if res.cuts:
            info = [cmasi.KeyValuePair(Key=SEARCH_CUTS, Value=format_cuts(res.cuts))]
            if res.helper is not None:
                info.append(cmasi.KeyValuePair(Key=SEARCH_HELPER, Value=format_helper(res.helper)))
            info.append(cmasi.KeyValuePair(Key="RequestID", Value=str(rid)))
            self.publish(
                cmasi.ServiceStatus(StatusType=cmasi.ServiceStatusType.Information, Info=info)
            )
        if res.cost is None:
            self.status(
                cmasi.ServiceStatusType.Error,
                NO_RESPONSE,
                f"AssignmentTree: Assignment not found: {res.reason}",
            )
            return
        self.status(cmasi.ServiceStatusType.Information, "AssignmentComplete", "")
        self.publish(
            uxtask.TaskAssignmentSummary(
                CorrespondingAutomationRequestID=rid,
                OperatingRegion=matrix.OperatingRegion,
                TaskList=[
                    uxtask.TaskAssignment(
                        TaskID=a.task,
                        OptionID=a.option,
                        AssignedVehicle=a.vehicle,
                        TimeThreshold=0,
                        TimeTaskCompleted=a.completed,
                    )
                    for a in res.sequence
                ],
            )
        )

    def _record(self, rid: int, res: Result | None) -> None:
        self.results.append(
            {
                "RequestID": rid,
                "Cost": None if res is None else res.cost,
                "Optimal": False if res is None else res.optimal and res.cost is not None,
                "Nodes": 0 if res is None else res.nodes,
                "Seconds": 0.0 if res is None else round(res.seconds, 6),
            }
        )
