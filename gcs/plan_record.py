"""Collects what the ▶ plan JSON reports from the messages that pass over the bus."""

from __future__ import annotations

from collections import Counter

from services.bus import Bus, Envelope
from services.messages import cmasi, to_json, uxtask


class PlanRecord:
    """Watches a bus: AutomationResponses, TaskAssignmentSummaries, ServiceStatuses, and the
    assignment figures the assignment service attaches to its summaries."""

    def __init__(self, bus: Bus):
        self.counts: Counter[str] = Counter()
        self.responses: list[cmasi.AutomationResponse] = []
        self.summaries: list[uxtask.TaskAssignmentSummary] = []
        self.statuses: list[cmasi.ServiceStatus] = []
        self.assignments: list[dict] = []
        bus.observers.append(self._see)

    def _see(self, env: Envelope) -> None:
        msg = env.msg
        self.counts[msg.LMCP_FULL_NAME] += 1
        if type(msg) is cmasi.AutomationResponse and env.to == "broadcast":
            self.responses.append(msg)
        elif isinstance(msg, uxtask.TaskAssignmentSummary):
            self.summaries.append(msg)
        elif isinstance(msg, cmasi.ServiceStatus):
            self.statuses.append(msg)

    def plan_json(self) -> dict:
        """The ▶ plan JSON object."""
        return {
            "AutomationResponses": [to_json(r) for r in self.responses],
            "TaskAssignmentSummaries": [to_json(s) for s in self.summaries],
            "ServiceStatuses": [to_json(s) for s in self.statuses],
            "Assignment": list(self.assignments),
        }
