"""AutomationRequestValidatorService: the front door of the planning pipeline (spec §2.1).

It checks every request against what it has seen, answers bad ones at once, waits until the
request's tasks are initialised, and lets one request at a time through to the planners, with a
response timeout. Fixes over the original: an empty EntityList really means "every vehicle with a
configuration and a state"; a timed-out request is answered with its own id and flavour; invalid
requests also raise a ServiceStatus error; request ids are checked for uniqueness.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from services.messages import LmcpObject, cmasi, impact, uxtask
from services.service import Service, register

KEY = "RequestValidator"
AUTOMATION, SANDBOX, TASK = "AUTOMATION", "SANDBOX", "TASK"


@dataclass
class RequestRecord:
    """One request as the validator tracks it, in arrival order."""

    index: int
    unique_id: int
    flavour: str
    original: LmcpObject
    request: cmasi.AutomationRequest
    planning_states: list
    response: LmcpObject | None = None
    outcome: str = "queued"  # queued, sent, planned, invalid, timeout, init-timeout


@register
class AutomationRequestValidatorService(Service):
    TYPE_NAME = "AutomationRequestValidatorService"

    def configure(self, element=None, **attrs) -> None:
        super().configure(element, **attrs)
        self.max_response_ms = max(10, int(self.param("MaxResponseTime_ms", 5000, int)))

    def start(self) -> None:
        if not hasattr(self, "max_response_ms"):
            self.configure()
        self.configs: dict[int, cmasi.EntityConfiguration] = {}
        self.states: dict[int, cmasi.EntityState] = {}
        self.tasks: dict[int, cmasi.Task] = {}
        self.initialized: set[int] = set()
        self.keep_in: set[int] = set()
        self.keep_out: set[int] = set()
        self.regions: dict[int, cmasi.OperatingRegion] = {}
        self.areas: set[int] = set()
        self.lines: set[int] = set()
        self.points: set[int] = set()
        self.records: list[RequestRecord] = []
        self.by_id: dict[int, RequestRecord] = {}
        self.waiting: deque[RequestRecord] = deque()  # W: tasks not yet initialised
        self.pending: deque[RequestRecord] = deque()  # P: head is in flight
        self.t_init = None
        self.t_resp = None
        self.error_info: list[cmasi.KeyValuePair] = []
        self._next_id = 1
        self.used_ids: set[int] = set()  # every unique id ever planned: the planners key on it
        self.on(cmasi.AutomationRequest, self._automation_request)
        self.on(impact.ImpactAutomationRequest, self._impact_request)
        self.on(uxtask.TaskAutomationRequest, self._task_request)
        self.on(uxtask.UniqueAutomationResponse, self._unique_response)
        self.on(cmasi.EntityConfiguration, lambda m: self.configs.__setitem__(m.ID, m))
        self.on(cmasi.EntityState, lambda m: self.states.__setitem__(m.ID, m))
        self.on(cmasi.OperatingRegion, lambda m: self.regions.__setitem__(m.ID, m))
        self.on(cmasi.KeepInZone, lambda m: self.keep_in.add(m.ZoneID))
        self.on(cmasi.KeepOutZone, lambda m: self.keep_out.add(m.ZoneID))
        self.on(impact.AreaOfInterest, lambda m: self.areas.add(m.AreaID))
        self.on(impact.LineOfInterest, lambda m: self.lines.add(m.LineID))
        self.on(impact.PointOfInterest, lambda m: self.points.add(m.PointID))
        self.on(cmasi.Task, self._task)
        self.on(cmasi.RemoveTasks, self._remove_tasks)
        self.on(uxtask.TaskInitialized, self._task_initialized)
        self.on(cmasi.ServiceStatus, self._service_status)

    def busy(self) -> bool:
        return bool(self.waiting or self.pending)

    # -- stores -----------------------------------------------------------------------------
    def _task(self, task: cmasi.Task) -> None:
        self.tasks[task.TaskID] = task
        self.initialized.discard(task.TaskID)  # a re-sent task must initialise again

    def _remove_tasks(self, msg: cmasi.RemoveTasks) -> None:
        for tid in msg.TaskList:
            self.tasks.pop(tid, None)
            self.initialized.discard(tid)

    def _task_initialized(self, msg: uxtask.TaskInitialized) -> None:
        self.initialized.add(msg.TaskID)
        self._check_tasks_initialized()

    def _service_status(self, msg: cmasi.ServiceStatus) -> None:
        if msg.StatusType == cmasi.ServiceStatusType.Error and self.pending:
            self.error_info.extend(msg.Info)

    # -- intake -----------------------------------------------------------------------------
    def _fresh_id(self) -> int:
        """An id no request has had, in flight or answered: an id an earlier
        TaskAutomationRequest brought would be taken by the aggregator as already planned."""
        while self._next_id in self.by_id or self._next_id in self.used_ids:
            self._next_id += 1
        uid = self._next_id
        self._next_id += 1
        return uid

    def _automation_request(self, msg: cmasi.AutomationRequest) -> None:
        self._intake(self._fresh_id(), AUTOMATION, msg, msg, [])

    def _impact_request(self, msg: impact.ImpactAutomationRequest) -> None:
        request = msg.TrialRequest or cmasi.AutomationRequest()
        self._intake(msg.RequestID, SANDBOX, msg, request, [])

    def _task_request(self, msg: uxtask.TaskAutomationRequest) -> None:
        request = msg.OriginalRequest or cmasi.AutomationRequest()
        self._intake(msg.RequestID, TASK, msg, request, list(msg.PlanningStates))

    def _intake(self, uid, flavour, original, request, planning_states) -> None:
        problems = []
        if uid in self.by_id:
            problems.append(f"RequestID [{uid}] is already in use by an earlier request.")
            uid_for_record = -len(self.records) - 1  # keep the earlier request's record intact
        else:
            uid_for_record = uid
        record = RequestRecord(
            len(self.records), uid_for_record, flavour, original, request, planning_states
        )
        self.records.append(record)
        problems += self.validate(request, planning_states)
        if problems:
            text = f"Automation Request ID[{uid}] Not Ready ::\n" + "".join(
                f"- {p}\n" for p in problems
            )
            info = [cmasi.KeyValuePair(Key=KEY, Value=text)]
            record.outcome = "invalid"
            self._answer(record, cmasi.AutomationResponse(Info=info), [])
            self.publish(
                cmasi.ServiceStatus(StatusType=cmasi.ServiceStatusType.Error, Info=list(info))
            )
            return
        self.by_id[uid] = record
        self.used_ids.add(uid)
        self.waiting.append(record)
        self._check_tasks_initialized()

    def validate(self, request: cmasi.AutomationRequest, planning_states=()) -> list[str]:
        """Every reason the request cannot be planned now (empty list: it is valid)."""
        problems = []
        planned = {p.EntityID for p in planning_states}
        if request.EntityList:
            for vid in request.EntityList:
                if vid not in self.configs:
                    problems.append(f"EntityConfiguration for Entity Id[{vid}] not available.")
                if vid not in self.states and vid not in planned:
                    problems.append(f"EntityState for Entity Id[{vid}] not available.")
        else:
            usable = [v for v in self.configs if v in self.states or v in planned]
            if not self.configs:
                problems.append("No EntityConfigurations available.")
            elif not usable:
                problems.append(
                    "No vehicle has both an EntityConfiguration and an EntityState "
                    "(an empty EntityList means every such vehicle)."
                )
        if request.OperatingRegion != 0:
            region = self.regions.get(request.OperatingRegion)
            if region is None:
                problems.append(f"OperatingRegion Id[{request.OperatingRegion}] not available.")
            else:
                problems += [
                    f"KeepInArea Id[{z}] not available."
                    for z in region.KeepInAreas
                    if z not in self.keep_in
                ]
                problems += [
                    f"KeepOutArea Id[{z}] not available."
                    for z in region.KeepOutAreas
                    if z not in self.keep_out
                ]
        if not request.TaskList:
            problems.append("TaskList is empty: there is nothing to plan.")
        for tid in request.TaskList:
            task = self.tasks.get(tid)
            if task is None:
                problems.append(
                    f"Task with the Id[{tid}] is unknown. "
                    "Ensure task description precedes automation request."
                )
            else:
                problems += self._task_references(task)
        return problems

    def _task_references(self, task: cmasi.Task) -> list[str]:
        if isinstance(task, impact.AngledAreaSearchTask) and task.SearchAreaID:
            if task.SearchAreaID not in self.areas:
                return [f"AreaOfInterest Id[{task.SearchAreaID}] not available."]
        if isinstance(task, impact.ImpactLineSearchTask) and task.LineID:
            if task.LineID not in self.lines:
                return [f"LineOfInterest Id[{task.LineID}] not available."]
        if isinstance(task, impact.ImpactPointSearchTask) and task.SearchLocationID:
            if task.SearchLocationID not in self.points:
                return [f"PointOfInterest Id[{task.SearchLocationID}] not available."]
        return []

    # -- the queue --------------------------------------------------------------------------
    def _check_tasks_initialized(self) -> None:
        moved = False
        while self.waiting and all(t in self.initialized for t in self.waiting[0].request.TaskList):
            self.pending.append(self.waiting.popleft())
            moved = True
            self._restart_init_timer()
        if moved and self.t_resp is None:
            self._send_next()
        elif self.waiting and self.t_init is None:
            self._restart_init_timer()
        if not self.waiting and self.t_init is not None:
            self.t_init.cancel()
            self.t_init = None

    def _restart_init_timer(self) -> None:
        if self.t_init is not None:
            self.t_init.cancel()
        self.t_init = self.call_later(self.max_response_ms, self._init_timeout)

    def _send_next(self) -> None:
        if self.t_resp is not None:
            self.t_resp.cancel()
            self.t_resp = None
        if not self.pending:
            return
        head = self.pending[0]
        head.outcome = "sent"
        self.error_info = []
        self.publish(
            uxtask.UniqueAutomationRequest(
                RequestID=head.unique_id,
                OriginalRequest=head.request,
                SandBoxRequest=head.flavour == SANDBOX  # a TASK request keeps its own (§2.1)
                or (head.flavour == TASK and head.original.SandBoxRequest),
                PlanningStates=list(head.planning_states),
            )
        )
        self.status(
            cmasi.ServiceStatusType.Information, f"UniqueAutomationRequest[{head.unique_id}] - sent"
        )
        self.t_resp = self.call_later(self.max_response_ms, self._response_timeout)

    def _unique_response(self, msg: uxtask.UniqueAutomationResponse) -> None:
        if not self.pending or msg.ResponseID != self.pending[0].unique_id:
            return  # an answer to a request that is no longer in flight
        head = self.pending.popleft()
        head.outcome = "planned"
        original = msg.OriginalResponse or cmasi.AutomationResponse()
        self._answer(head, original, list(msg.FinalStates))
        self._send_next()

    def _response_timeout(self) -> None:
        self.t_resp = None
        if not self.pending:
            return
        head = self.pending.popleft()
        head.outcome = "timeout"
        info = list(self.error_info) + [
            cmasi.KeyValuePair(
                Key=KEY,
                Value=f"- automation request ID[{head.unique_id}] was sent but not answered "
                f"within {self.max_response_ms} ms.\n",
            )
        ]
        self._answer(head, cmasi.AutomationResponse(Info=info), [])
        self._send_next()

    def _init_timeout(self) -> None:
        self.t_init = None
        if not self.waiting:
            return
        head = self.waiting.popleft()
        head.outcome = "init-timeout"
        missing = [t for t in head.request.TaskList if t not in self.initialized]
        info = [
            cmasi.KeyValuePair(
                Key=KEY,
                Value=f"- automation request ID[{head.unique_id}] was not able to properly "
                f"initialize all requested tasks (not initialized: {missing})\n",
            )
        ]
        self._answer(head, cmasi.AutomationResponse(Info=info), [])
        self._check_tasks_initialized()

    def _answer(self, record: RequestRecord, response: cmasi.AutomationResponse, finals) -> None:
        """Publish the response in the flavour of the request it answers."""
        self.by_id.pop(record.unique_id, None)
        if record.flavour == SANDBOX:
            o = record.original
            out = impact.ImpactAutomationResponse(
                ResponseID=o.RequestID,
                TrialResponse=response,
                PlayID=o.PlayID,
                SolutionID=o.SolutionID,
                Sandbox=True,
            )
        elif record.flavour == TASK:
            out = uxtask.TaskAutomationResponse(
                ResponseID=record.original.RequestID, OriginalResponse=response, FinalStates=finals
            )
        else:
            out = response
        record.response = out
        self.publish(out)
