"""AutomationRequestValidatorService, case by case, with a manual clock and an in-memory bus."""

import pytest

from services.automation.validator import AutomationRequestValidatorService
from services.bus import Bus
from services.clock import Clock
from services.messages import cmasi, impact, uxtask
from services.service import Service


class Planner(Service):
    """Answers each UniqueAutomationRequest after ``delay_ms`` (or never, for ids in ``ignore``)."""

    TYPE_NAME = "FakePlanner"

    def __init__(self, delay_ms=100, ignore=()):
        super().__init__()
        self.delay_ms, self.ignore, self.seen = delay_ms, set(ignore), []

    def start(self):
        self.on(uxtask.UniqueAutomationRequest, self.plan)

    def plan(self, req):
        self.seen.append((self.now_ms(), req.RequestID))
        if req.RequestID in self.ignore:
            return
        self.call_later(
            self.delay_ms,
            lambda: self.publish(
                uxtask.UniqueAutomationResponse(
                    ResponseID=req.RequestID,
                    OriginalResponse=cmasi.AutomationResponse(
                        MissionCommandList=[cmasi.MissionCommand(CommandID=req.RequestID)]
                    ),
                )
            ),
        )


class Watcher(Service):
    TYPE_NAME = "Watcher"

    def __init__(self):
        super().__init__()
        self.responses, self.statuses = [], []

    def start(self):
        self.on(cmasi.AutomationResponse, lambda m: self.responses.append((self.now_ms(), m)))
        self.on(uxtask.TaskAutomationResponse, lambda m: self.responses.append((self.now_ms(), m)))
        self.on(
            impact.ImpactAutomationResponse, lambda m: self.responses.append((self.now_ms(), m))
        )
        self.on(cmasi.ServiceStatus, lambda m: self.statuses.append(m))


def world(bus, tasks=(1, 2), initialise=True, vehicles=(1, 2)):
    for v in vehicles:
        bus.publish(cmasi.AirVehicleConfiguration(ID=v))
        bus.publish(cmasi.AirVehicleState(ID=v))
    bus.publish(cmasi.KeepInZone(ZoneID=3))
    bus.publish(cmasi.KeepOutZone(ZoneID=4))
    bus.publish(cmasi.OperatingRegion(ID=10, KeepInAreas=[3], KeepOutAreas=[4]))
    for t in tasks:
        bus.publish(cmasi.PointSearchTask(TaskID=t))
        if initialise:
            bus.publish(uxtask.TaskInitialized(TaskID=t))
    bus.run_until_idle()


def setup(max_ms=1000, **planner):
    bus = Bus(Clock())
    arv = AutomationRequestValidatorService()
    arv.configure(MaxResponseTime_ms=str(max_ms))
    bus.add(arv)
    p = bus.add(Planner(**planner))
    w = bus.add(Watcher())
    return bus, arv, p, w


def request(entities=(1, 2), tasks=(1, 2), region=10):
    return cmasi.AutomationRequest(
        EntityList=list(entities), TaskList=list(tasks), OperatingRegion=region
    )


def test_valid_request_goes_through_and_is_answered():
    bus, arv, planner, w = setup()
    world(bus)
    bus.publish(request())
    bus.run_until(5000)
    assert [rid for _, rid in planner.seen] == [1]
    assert len(w.responses) == 1
    t, resp = w.responses[0]
    assert t == 100 and resp.MissionCommandList[0].CommandID == 1 and resp.Info == []
    assert any(kv.Key == "UniqueAutomationRequest[1] - sent" for s in w.statuses for kv in s.Info)
    assert arv.records[0].outcome == "planned" and not arv.busy()
    assert bus.faults == []


@pytest.mark.parametrize(
    "req,problem",
    [
        (request(entities=(1, 9)), "EntityConfiguration for Entity Id[9] not available."),
        (request(entities=(1, 9)), "EntityState for Entity Id[9] not available."),
        (request(tasks=(1, 77)), "Task with the Id[77] is unknown."),
        (request(region=55), "OperatingRegion Id[55] not available."),
        (request(tasks=()), "TaskList is empty"),
    ],
)
def test_invalid_reference_is_answered_at_once_naming_it(req, problem):
    bus, arv, planner, w = setup()
    world(bus)
    bus.publish(req)
    bus.run_until_idle()
    assert planner.seen == []
    ((_, resp),) = w.responses
    assert resp.MissionCommandList == [] and resp.Info[0].Key == "RequestValidator"
    assert problem in resp.Info[0].Value
    errors = [s for s in w.statuses if s.StatusType == cmasi.ServiceStatusType.Error]
    assert errors and problem in errors[0].Info[0].Value


def test_unknown_zone_of_the_region():
    bus, arv, planner, w = setup()
    world(bus)
    bus.publish(cmasi.OperatingRegion(ID=11, KeepInAreas=[3], KeepOutAreas=[4, 99]))
    bus.publish(request(region=11))
    bus.run_until_idle()
    assert "KeepOutArea Id[99] not available." in w.responses[0][1].Info[0].Value


def test_impact_task_references_are_checked():
    bus, arv, planner, w = setup()
    world(bus)
    bus.publish(impact.ImpactLineSearchTask(TaskID=5, LineID=8))
    bus.publish(uxtask.TaskInitialized(TaskID=5))
    bus.publish(request(tasks=(5,)))
    bus.run_until_idle()
    assert "LineOfInterest Id[8] not available." in w.responses[0][1].Info[0].Value


def test_empty_entity_list_means_every_vehicle_with_configuration_and_state():
    bus, arv, planner, w = setup()
    bus.publish(cmasi.AirVehicleConfiguration(ID=1))
    bus.publish(cmasi.AirVehicleState(ID=2))  # a state, but for a different vehicle
    bus.publish(cmasi.PointSearchTask(TaskID=1))
    bus.publish(uxtask.TaskInitialized(TaskID=1))
    bus.publish(request(entities=(), tasks=(1,), region=0))
    bus.run_until_idle()
    assert planner.seen == []  # the original's check would have let this through
    assert "No vehicle has both" in w.responses[0][1].Info[0].Value
    bus.publish(cmasi.AirVehicleState(ID=1))
    bus.publish(request(entities=(), tasks=(1,), region=0))
    bus.run_until(3000)
    assert len(planner.seen) == 1 and w.responses[1][1].Info == []


def test_three_requests_are_queued_and_answered_in_order():
    bus, arv, planner, w = setup(delay_ms=300)
    world(bus)
    for _ in range(3):
        bus.publish(request())
    bus.run_until(10_000)
    assert [rid for _, rid in planner.seen] == [1, 2, 3]
    assert [t for t, _ in planner.seen] == [0, 300, 600]  # one in flight at a time
    assert [r.MissionCommandList[0].CommandID for _, r in w.responses] == [1, 2, 3]


def test_response_timeout_releases_the_stuck_request_and_never_answers_the_wrong_one():
    bus, arv, planner, w = setup(max_ms=1000, delay_ms=100, ignore={1})
    world(bus)
    bus.publish(request())
    bus.publish(request())
    bus.run_until(1050)
    # the late answer for request 1 arrives after it timed out: it must be ignored
    bus.publish(
        uxtask.UniqueAutomationResponse(
            ResponseID=1,
            OriginalResponse=cmasi.AutomationResponse(
                MissionCommandList=[cmasi.MissionCommand(CommandID=999)]
            ),
        )
    )
    bus.run_until(5000)
    (t1, r1), (t2, r2) = w.responses
    assert t1 == 1000 and r1.MissionCommandList == []
    assert "automation request ID[1] was sent but not answered" in r1.Info[-1].Value
    assert r2.MissionCommandList[0].CommandID == 2 and t2 == 1100
    assert [r.outcome for r in arv.records] == ["timeout", "planned"]


def test_task_initialized_timeout_and_gate():
    bus, arv, planner, w = setup(max_ms=1000)
    world(bus, initialise=False)
    bus.publish(request(tasks=(1,)))
    bus.publish(request(tasks=(2,)))
    bus.run_until(500)
    assert planner.seen == []  # waiting for the tasks
    bus.publish(uxtask.TaskInitialized(TaskID=2))  # the second's task is ready, but order holds
    bus.run_until(900)
    assert planner.seen == []
    bus.run_until(4000)
    (t1, r1), (_, r2) = w.responses
    assert (
        t1 == 1000
        and "not able to properly initialize" in r1.Info[0].Value
        and "[1]" in r1.Info[0].Value
    )
    assert [rid for _, rid in planner.seen] == [2] and r2.Info == []


def test_a_service_status_error_while_busy_is_carried_by_the_timeout_response():
    bus, arv, planner, w = setup(max_ms=1000, ignore={1})
    world(bus)
    bus.publish(request())
    bus.run_until(200)
    bus.publish(
        cmasi.ServiceStatus(
            StatusType=cmasi.ServiceStatusType.Error,
            Info=[cmasi.KeyValuePair(Key="RoutePlanner", Value="no route")],
        )
    )
    bus.run_until(3000)
    info = w.responses[0][1].Info
    assert [kv.Key for kv in info] == ["RoutePlanner", "RequestValidator"]


def test_task_automation_request_answered_in_its_flavour_and_ids_are_unique():
    bus, arv, planner, w = setup()
    world(bus)
    tar = uxtask.TaskAutomationRequest(RequestID=42, OriginalRequest=request())
    bus.publish(tar)
    bus.publish(uxtask.TaskAutomationRequest(RequestID=42, OriginalRequest=request()))
    bus.run_until(3000)
    kinds = [type(r).__name__ for _, r in w.responses]
    assert kinds == ["TaskAutomationResponse", "TaskAutomationResponse"]
    dup = w.responses[0][1]  # the duplicate is refused at once
    assert "RequestID [42] is already in use" in dup.OriginalResponse.Info[0].Value
    assert w.responses[1][1].ResponseID == 42 and w.responses[1][1].OriginalResponse.Info == []


def test_an_automation_request_never_reuses_the_id_of_an_answered_task_request():
    bus, arv, planner, w = setup()
    world(bus)
    bus.publish(uxtask.TaskAutomationRequest(RequestID=1, OriginalRequest=request()))
    bus.run_until(2000)
    bus.publish(request())
    bus.run_until(4000)
    ids = [rid for _, rid in planner.seen]
    assert ids[0] == 1 and len(ids) == 2 and ids[1] != 1  # the planners key on the id


def test_re_sent_task_must_initialise_again():
    bus, arv, planner, w = setup(max_ms=1000)
    world(bus)
    bus.publish(cmasi.PointSearchTask(TaskID=1))  # replaced: its initialised flag goes
    bus.publish(request(tasks=(1,)))
    bus.run_until(500)
    assert planner.seen == []
    bus.publish(uxtask.TaskInitialized(TaskID=1))
    bus.run_until(2000)
    assert [rid for _, rid in planner.seen] == [1]
