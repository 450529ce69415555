"""Building a scenario's services on a bus and running it to completion on scenario time."""

from __future__ import annotations

from dataclasses import dataclass, field

from services.bus import Bus
from services.scenario import Scenario
from services.send_messages import SendMessagesService
from services.service import SERVICE_TYPES, Service

# Services the original runs but whose job is done another way here (no warning for them).
REPLACED = {
    "MessageLoggerDataService": "the --log bus log",
    "Test_SimulationTime": "the scenario clock: every service already reads simulation time",
}

# The pipeline a scenario without a cfg file (a message folder or AMASE file) gets.
DEFAULT_PIPELINE = (
    "TaskManagerService",
    "AutomationRequestValidatorService",
    "SensorManagerService",
    "RouteAggregatorService",
    "RoutePlannerVisibilityService",
    "AssignmentTreeBranchBoundService",
    "PlanBuilderService",
)


@dataclass
class ScenarioRun:
    scenario: Scenario
    bus: Bus
    services: list[Service] = field(default_factory=list)
    unimplemented: list[str] = field(default_factory=list)

    def busy(self) -> bool:
        return any(s.busy() for s in self.services)

    def service(self, type_name: str) -> Service | None:
        """The first service of a UxAS type in this run (None if the scenario has none)."""
        return next((s for s in self.services if s.TYPE_NAME == type_name), None)

    def run(self, settle_ms: int = 1000, limit_ms: int | None = None) -> bool:
        """Send every scenario message, then keep time going while a service is busy, and
        ``settle_ms`` more. Returns False if work was still in flight at ``limit_ms``.

        Busy services always hold a timer that ends their wait (the validator's response
        timeout), so the default limit, a day of scenario time, is only a safety net."""
        last = self.scenario.last_send_ms
        self.bus.run_until(last)
        limit = limit_ms if limit_ms is not None else last + 24 * 3600 * 1000
        done = self.bus.run_while(self.busy, limit)
        self.bus.run_until(min(limit, max(self.bus.clock.now_ms(), last) + settle_ms))
        return done and not self.busy()


def build(scenario: Scenario, bus: Bus) -> ScenarioRun:
    """Instantiate the scenario's implemented services (cfg order) plus one message sender."""
    run = ScenarioRun(scenario, bus)
    if scenario.kind == "cfg":
        elements = [(el.get("Type"), el) for el in scenario.services]
    else:
        elements = [(name, None) for name in DEFAULT_PIPELINE]
    sender_added = False
    for type_name, el in elements:
        if type_name == "SendMessagesService":
            if not sender_added:
                run.services.append(SendMessagesService(scenario.context, scenario.messages))
                sender_added = True
            continue
        cls = SERVICE_TYPES.get(type_name)
        if cls is None:
            if type_name not in REPLACED and type_name not in run.unimplemented:
                run.unimplemented.append(type_name)
            continue
        service = cls(scenario.context)
        service.configure(el)
        run.services.append(service)
    if not sender_added:
        run.services.append(SendMessagesService(scenario.context, scenario.messages))
    diagram = SERVICE_TYPES.get("AutomationDiagramDataService")
    if scenario.context.diagram_sink is not None and not any(
        isinstance(s, diagram) for s in run.services
    ):
        run.services.append(diagram(scenario.context))  # someone asked for diagrams: draw them
    for service in run.services:
        bus.add(service)
    return run
