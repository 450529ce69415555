"""AssignmentCoordinatorTask (uxas-tasks-extended §13): several UxAS nodes plan one request
together by agreeing on every vehicle's starting pose before any of them plans.

Each node's coordinator broadcasts its own vehicle's PlanningState for a
CoordinatedAutomationRequest, collects the other nodes' AssignmentCoordinations and, once every
listed vehicle has a pose (or the request's MaximumResponseTime has passed), hands the request to
the validator as a TaskAutomationRequest carrying those poses. Every node then plans the same
request from the same poses; the answer is re-published as a plain AutomationResponse, which each
node's WaypointPlanManager serves for its own vehicle.

Fixes over the original, on purpose:
- only TaskAutomationResponses of requests this coordinator sent are forwarded (the original also
  forwards BatchSummary's sandbox answers as if they were plans);
- a request goes out once: a late AssignmentCoordination after the deadline send does not send
  a second one;
- listed in an AutomationRequest's TaskList, the task answers at once with no options and an
  error saying it cannot be assigned, instead of leaving the request to time out;
- the deadline is a timer at the deadline itself, not a 1 s poll, so the request leaves on time;
- a deadline with no vehicle pose at all answers with an error response rather than sending an
  empty EntityList, which would mean "every vehicle".
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

from services.clock import Timer
from services.messages import cmasi, uxtask
from services.tasks.task_service import TaskService, register_task

KEY = "AssignmentCoordinator"


@dataclass
class Coordination:
    """What one node knows of one coordinated request: the request (once it has arrived) and
    the planning state of each vehicle that has reported."""

    request: cmasi.AutomationRequest | None = None  # the OriginalRequest, once it has arrived
    states: dict[int, uxtask.PlanningState] = field(default_factory=dict)
    deadline: Timer | None = None
    sent: bool = False


@register_task
class AssignmentCoordinatorTaskService(TaskService):
    """Coordinates CoordinatedAutomationRequests; as a task it has nothing a vehicle can do."""

    TYPE_NAME = "AssignmentCoordinatorTaskService"
    TASK_TYPE = uxtask.AssignmentCoordinatorTask

    def __init__(self, context=None, name: str | None = None, task=None):
        super().__init__(context, name, task)
        self.coordinations: dict[int, Coordination] = {}
        self.sent_ids: set[int] = set()  # TaskAutomationRequests sent, not yet answered

    def start(self) -> None:
        super().start()
        self.on(uxtask.CoordinatedAutomationRequest, self._on_coordinated_request)
        self.on(uxtask.AssignmentCoordination, self._on_coordination)
        self.on(uxtask.TaskAutomationResponse, self._on_task_response)

    def busy(self) -> bool:
        return any(c.request is not None and not c.sent for c in self.coordinations.values())

    @property
    def own_id(self) -> int:
        return self.context.entity_id

    # -- as a task: never assignable ------------------------------------------------------------
    def _on_request(self, msg: uxtask.UniqueAutomationRequest) -> None:
        self.requests[msg.RequestID] = msg
        if self.task_id not in msg.OriginalRequest.TaskList:
            return
        self.request = msg
        self.options = {}
        self.options_by_request[msg.RequestID] = self.options
        self.build_options([])
        self.maybe_publish_options()

    def build_options(self, vehicles_: list[cmasi.EntityConfiguration]) -> None:
        """None: coordinating is not something a vehicle flies, so say so rather than stall."""
        self.error(
            f"request {self.request.RequestID}: an AssignmentCoordinatorTask coordinates "
            "requests between UxAS nodes and cannot be assigned to a vehicle; it has no options"
        )

    # -- coordination ---------------------------------------------------------------------------
    def _record(self, request_id: int) -> Coordination:
        record = self.coordinations.get(request_id)
        if record is None or record.sent:
            record = Coordination()
            self.coordinations[request_id] = record
        return record

    def _on_coordinated_request(self, msg: uxtask.CoordinatedAutomationRequest) -> None:
        record = self._record(msg.RequestID)
        record.request = msg.OriginalRequest or cmasi.AutomationRequest()
        if record.deadline is not None:
            record.deadline.cancel()
        wait = max(int(msg.MaximumResponseTime), 0)  # -1: no waiting, already due
        record.deadline = self.call_later(wait, lambda: self._deadline(msg.RequestID, record))
        own = self.states.get(self.own_id)
        if isinstance(own, cmasi.AirVehicleState):
            if self.own_id not in record.states:
                mine = uxtask.PlanningState(
                    EntityID=self.own_id, PlanningPosition=own.Location, PlanningHeading=own.Heading
                )
                record.states[self.own_id] = mine
                self.publish(
                    uxtask.AssignmentCoordination(
                        CoordinatedAutomationRequestID=msg.RequestID, PlanningState=mine
                    )
                )
        else:
            self.error(
                f"coordinated request {msg.RequestID}: no AirVehicleState of own entity "
                f"{self.own_id} (only air vehicles coordinate); its planning state is not sent"
            )
        self._ready_check(msg.RequestID, record)

    def _on_coordination(self, msg: uxtask.AssignmentCoordination) -> None:
        record = self.coordinations.get(msg.CoordinatedAutomationRequestID)
        if record is not None and record.sent:
            return  # that request has gone out already; a late pose changes nothing
        record = self._record(msg.CoordinatedAutomationRequestID)
        state = msg.PlanningState or uxtask.PlanningState()
        record.states[state.EntityID] = state
        self._ready_check(msg.CoordinatedAutomationRequestID, record)

    def _ready_check(self, request_id: int, record: Coordination) -> None:
        if record.request is None or record.sent:
            return
        wanted = record.request.EntityList
        if all(v in record.states for v in wanted):
            self._send(request_id, record, list(wanted))

    def _deadline(self, request_id: int, record: Coordination) -> None:
        if record.sent or self.coordinations.get(request_id) is not record:
            return
        wanted = record.request.EntityList  # not empty: that is sent at once
        present = [v for v in wanted if v in record.states]
        if not present:
            self._give_up(request_id, record)
            return
        missing = [v for v in wanted if v not in record.states]
        if missing:
            self.warn(
                f"coordinated request {request_id}: no planning state from {missing} by the "
                "deadline; planned without them"
            )
        self._send(request_id, record, present)

    def _send(self, request_id: int, record: Coordination, entities: list[int]) -> None:
        """The TaskAutomationRequest every node builds alike: poses sorted by entity id."""
        record.sent = True
        if record.deadline is not None:
            record.deadline.cancel()
        request = copy.deepcopy(record.request)
        request.EntityList = list(entities)
        keep = set(entities) if entities else set(record.states)
        states = [record.states[v] for v in sorted(record.states) if v in keep]
        self.sent_ids.add(request_id)
        self.publish(
            uxtask.TaskAutomationRequest(
                RequestID=request_id,
                OriginalRequest=request,
                SandBoxRequest=False,
                PlanningStates=states,
            )
        )

    def _give_up(self, request_id: int, record: Coordination) -> None:
        record.sent = True
        text = (
            f"coordinated request {request_id}: no vehicle reported a planning state by the "
            "deadline; nothing planned"
        )
        self.error(text)
        self.publish(cmasi.AutomationResponse(Info=[cmasi.KeyValuePair(Key=KEY, Value=text)]))

    def _on_task_response(self, msg: uxtask.TaskAutomationResponse) -> None:
        if msg.ResponseID not in self.sent_ids:
            return  # someone else's request (a sandbox batch, another coordinator)
        self.sent_ids.discard(msg.ResponseID)
        self.publish(msg.OriginalResponse or cmasi.AutomationResponse())
