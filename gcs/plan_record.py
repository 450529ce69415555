"""Collects what the ▶ plan JSON reports from the messages that pass over the bus."""

from __future__ import annotations

from collections import Counter

from services.bus import BROADCAST, Bus, Envelope
from services.messages import cmasi, to_json, uxtask
from services.runner import ScenarioRun


class PlanRecord:
    """Watches a bus: AutomationResponses, TaskAssignmentSummaries, ServiceStatuses; reads the
    validator's request records (for request order) and the assignment service's figures."""

    def __init__(self, bus: Bus):
        self.counts: Counter[str] = Counter()
        self.responses: list[cmasi.AutomationResponse] = []
        self.summaries: list[uxtask.TaskAssignmentSummary] = []
        self.statuses: list[cmasi.ServiceStatus] = []
        bus.observers.append(self._see)

    def _see(self, env: Envelope) -> None:
        msg = env.msg
        self.counts[msg.LMCP_FULL_NAME] += 1
        if type(msg) is cmasi.AutomationResponse and env.to == BROADCAST:
            self.responses.append(msg)
        elif isinstance(msg, uxtask.TaskAssignmentSummary):
            self.summaries.append(msg)
        elif isinstance(msg, cmasi.ServiceStatus):
            self.statuses.append(msg)

    def answered(self, run: ScenarioRun) -> list[tuple[cmasi.AutomationRequest | None, object]]:
        """(request, AutomationResponse) per AutomationRequest in arrival order; a request still
        unanswered gets an empty response saying so. AutomationResponses that no
        AutomationRequest asked for (an AssignmentCoordinatorTask's, for its
        CoordinatedAutomationRequest) follow, with no request, in the order they came."""
        arv = run.service("AutomationRequestValidatorService")
        if arv is None:
            return [(None, r) for r in self.responses]
        out = []
        for rec in arv.records:
            if not isinstance(rec.original, cmasi.AutomationRequest):
                continue
            resp = rec.response
            if resp is None:
                resp = cmasi.AutomationResponse(
                    Info=[cmasi.KeyValuePair(Key="gcs", Value=f"not answered ({rec.outcome})")]
                )
            out.append((rec.original, resp))
        mine = {id(r) for _, r in out}
        out += [(None, r) for r in self.responses if id(r) not in mine]
        return out

    def plan_json(self, run: ScenarioRun) -> dict:
        """The ▶ plan JSON object."""
        atbb = run.service("AssignmentTreeBranchBoundService")
        arv = run.service("AutomationRequestValidatorService")
        results = {r["RequestID"]: r for r in getattr(atbb, "results", [])}
        assignment = []
        if arv is not None:
            for rec in arv.records:
                if isinstance(rec.original, cmasi.AutomationRequest) and rec.unique_id in results:
                    assignment.append(dict(results[rec.unique_id]))
        return {
            "AutomationResponses": [to_json(r) for _, r in self.answered(run)],
            "TaskAssignmentSummaries": [to_json(s) for s in self.summaries],
            "ServiceStatuses": [to_json(s) for s in self.statuses],
            "Assignment": assignment,
        }
