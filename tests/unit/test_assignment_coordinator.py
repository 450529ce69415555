"""AssignmentCoordinatorTask (§13) end to end in one process: the real pipeline plus the
coordinator (made by the TaskManager from its Task message), with the other UxAS node played by
the test publishing its AssignmentCoordination."""

import pytest

from services.bus import Bus
from services.clock import Clock
from services.context import ScenarioContext
from services.messages import cmasi, uxtask
from services.tasks.assignment_coordinator import AssignmentCoordinatorTaskService
from tests.unit.pipeline_support import (
    air_state,
    errors,
    loiter,
    pipeline,
    publish_all,
    service_of,
    world,
)
from tests.unit.tasks_support import FRAME, Recorder, loc, ne

OWN = 1
COORDINATED_ID = 100000
WAIT_MS = 10000
OTHER_POSE = (-1000.0, 3000.0)  # vehicle 2's pose as its own node reports it

RECORDED = (
    uxtask.AssignmentCoordination,
    uxtask.TaskAutomationRequest,
    uxtask.TaskAutomationResponse,
    uxtask.TaskPlanOptions,
    cmasi.AutomationResponse,
)


def setup(own=OWN):
    bus, rec = pipeline(own, *RECORDED)
    states = [air_state(1, 0.0, 0.0), air_state(2, 0.0, 3000.0)]
    tasks = [
        loiter(11, 2000.0, 0.0),
        loiter(12, 2000.0, 3000.0),
        uxtask.AssignmentCoordinatorTask(TaskID=10000),
    ]
    publish_all(bus, world(states, tasks))
    bus.run_until(bus.clock.now_ms() + 500)
    return bus, rec


def coordinated_request(wait_ms=WAIT_MS, entities=(1, 2)):
    return uxtask.CoordinatedAutomationRequest(
        RequestID=COORDINATED_ID,
        MaximumResponseTime=wait_ms,
        OriginalRequest=cmasi.AutomationRequest(EntityList=list(entities), TaskList=[11, 12]),
    )


def other_node(vid=2, pose=OTHER_POSE, heading=90.0):
    return uxtask.AssignmentCoordination(
        CoordinatedAutomationRequestID=COORDINATED_ID,
        PlanningState=uxtask.PlanningState(
            EntityID=vid, PlanningPosition=loc(*pose, 500.0), PlanningHeading=heading
        ),
    )


def sent(rec):
    return rec.of(uxtask.TaskAutomationRequest)


def test_the_request_waits_for_every_vehicle_then_is_planned_once_from_their_poses():
    bus, rec = setup()
    coordinator = service_of(bus, AssignmentCoordinatorTaskService)
    assert coordinator.own_id == OWN
    bus.publish(coordinated_request(), sender="scenario")
    bus.run_until(bus.clock.now_ms() + 1000)
    (mine,) = rec.of(uxtask.AssignmentCoordination)  # this node's pose, from its own state
    assert mine.CoordinatedAutomationRequestID == COORDINATED_ID
    assert mine.PlanningState.EntityID == OWN
    assert ne(mine.PlanningState.PlanningPosition) == pytest.approx((0.0, 0.0), abs=0.01)
    assert sent(rec) == []  # vehicle 2 has not reported yet
    bus.publish(other_node(), sender="node-2")
    bus.run_until(bus.clock.now_ms() + 2000)

    (request,) = sent(rec)
    assert request.RequestID == COORDINATED_ID and request.SandBoxRequest is False
    assert request.OriginalRequest.EntityList == [1, 2]
    assert request.OriginalRequest.TaskList == [11, 12]
    assert [p.EntityID for p in request.PlanningStates] == [1, 2]
    assert ne(request.PlanningStates[1].PlanningPosition) == pytest.approx(OTHER_POSE, abs=0.01)
    (answer,) = rec.of(uxtask.TaskAutomationResponse)
    assert answer.ResponseID == COORDINATED_ID
    (response,) = rec.of(cmasi.AutomationResponse)
    assert response == answer.OriginalResponse and response.Info == []
    missions = {m.VehicleID: m for m in response.MissionCommandList}
    assert sorted(missions) == [1, 2]
    # vehicle 2 starts from the pose its node reported, not from the state this node has
    assert ne(missions[2].WaypointList[0]) == pytest.approx(OTHER_POSE, abs=1.0)
    tags = {v: {t for w in m.WaypointList for t in w.AssociatedTasks} for v, m in missions.items()}
    assert tags == {1: {11}, 2: {12}}

    # neither the deadline nor a late pose sends the request again
    bus.publish(other_node(pose=(500.0, 500.0)), sender="node-2")
    bus.run_until(bus.clock.now_ms() + 2 * WAIT_MS)
    assert len(sent(rec)) == 1 and len(rec.of(cmasi.AutomationResponse)) == 1
    assert errors(rec) == [] and bus.faults == []


def test_at_the_deadline_the_request_goes_out_with_the_vehicles_that_reported():
    bus, rec = setup()
    t0 = bus.clock.now_ms()
    bus.publish(coordinated_request(), sender="scenario")
    bus.run_until(t0 + WAIT_MS - 1)
    assert sent(rec) == []
    bus.run_until(t0 + WAIT_MS + 1)
    (request,) = sent(rec)
    assert request.OriginalRequest.EntityList == [1]
    assert [p.EntityID for p in request.PlanningStates] == [1]
    warnings = [
        kv.Value
        for s in rec.of(cmasi.ServiceStatus)
        if s.StatusType == cmasi.ServiceStatusType.Warning
        for kv in s.Info
    ]
    assert any("no planning state from [2]" in w for w in warnings)
    bus.run_until(bus.clock.now_ms() + 3000)
    (response,) = rec.of(cmasi.AutomationResponse)
    (mission,) = response.MissionCommandList
    assert mission.VehicleID == 1
    assert {t for w in mission.WaypointList for t in w.AssociatedTasks} == {11, 12}
    # quirk fixed: vehicle 2 reporting late does not start a second plan
    bus.publish(other_node(), sender="node-2")
    bus.run_until(bus.clock.now_ms() + 2 * WAIT_MS)
    assert len(sent(rec)) == 1 and len(rec.of(cmasi.AutomationResponse)) == 1
    assert errors(rec) == [] and bus.faults == []


def test_listed_as_a_task_it_answers_at_once_with_no_options_and_an_error():
    bus, rec = setup()
    bus.publish(cmasi.AutomationRequest(EntityList=[1, 2], TaskList=[11, 10000]))
    bus.run_until(bus.clock.now_ms() + 100)
    options = {o.TaskID: o for o in rec.of(uxtask.TaskPlanOptions)}
    assert options[10000].Options == [] and options[10000].Composition == ""
    assert len(options[11].Options) == 1
    assert any("cannot be assigned to a vehicle" in e for e in errors(rec))
    bus.run_until(bus.clock.now_ms() + 10000)
    (response,) = rec.of(cmasi.AutomationResponse)
    assert response.MissionCommandList == []
    assert any("cannot be assigned to a vehicle" in kv.Value for kv in response.Info)


def lone_coordinator(own=OWN):
    """Only the coordinator, seeded with vehicle 1's state, and a recorder."""
    ctx = ScenarioContext(entity_id=own, frame=FRAME)
    bus = Bus(Clock())
    rec = Recorder(ctx, cmasi.ServiceStatus, *RECORDED)
    bus.add(rec)
    svc = AssignmentCoordinatorTaskService(ctx, task=uxtask.AssignmentCoordinatorTask(TaskID=9))
    svc.configure()
    svc.seed([air_state(1, 100.0, 200.0, heading=45.0)])
    bus.add(svc)
    bus.run_until_idle()
    return bus, rec, svc


def test_only_answers_to_its_own_requests_become_automation_responses():
    bus, rec, svc = lone_coordinator()
    sandbox = uxtask.TaskAutomationResponse(
        ResponseID=7, OriginalResponse=cmasi.AutomationResponse(Info=[cmasi.KeyValuePair()])
    )
    bus.publish(sandbox, sender="BatchSummaryService")
    bus.run_until_idle()
    assert rec.of(cmasi.AutomationResponse) == []  # quirk fixed: not forwarded
    bus.publish(coordinated_request(entities=[1]))
    bus.run_until(bus.clock.now_ms() + 10)
    (request,) = sent(rec)  # the only listed vehicle is this node's own: ready at once
    assert request.PlanningStates[0].PlanningHeading == 45.0
    mission = cmasi.MissionCommand(VehicleID=1, CommandID=3)
    ours = uxtask.TaskAutomationResponse(
        ResponseID=COORDINATED_ID,
        OriginalResponse=cmasi.AutomationResponse(MissionCommandList=[mission]),
    )
    bus.publish(ours, sender="AutomationRequestValidatorService")
    bus.publish(ours, sender="AutomationRequestValidatorService")  # a repeat is not a new plan
    bus.run_until_idle()
    (response,) = rec.of(cmasi.AutomationResponse)
    assert response.MissionCommandList == [mission]
    assert not svc.busy() and bus.faults == []


def test_without_its_own_state_a_node_still_relays_and_reports_why():
    bus, rec, svc = lone_coordinator(own=5)
    bus.publish(coordinated_request(), sender="scenario")
    bus.run_until_idle()
    assert rec.of(uxtask.AssignmentCoordination) == []
    assert any("no AirVehicleState of own entity 5" in e for e in errors(rec))
    assert svc.busy()  # waiting for the others
    bus.publish(other_node(vid=1, pose=(0.0, 0.0)), sender="node-1")
    bus.publish(other_node(vid=2), sender="node-2")
    bus.run_until_idle()
    (request,) = sent(rec)
    assert [p.EntityID for p in request.PlanningStates] == [1, 2]
    assert not svc.busy()


def test_no_waiting_time_sends_at_once_and_no_pose_at_all_is_an_error_response():
    bus, rec, _ = lone_coordinator()
    bus.publish(coordinated_request(wait_ms=-1))
    bus.run_until(bus.clock.now_ms() + 1)
    (request,) = sent(rec)
    assert request.OriginalRequest.EntityList == [1]  # 2 never had the chance to report
    bus2, rec2, _ = lone_coordinator(own=5)
    bus2.publish(coordinated_request(wait_ms=500))
    bus2.run_until(bus2.clock.now_ms() + 600)
    assert sent(rec2) == []  # an empty EntityList would mean "every vehicle"
    (response,) = rec2.of(cmasi.AutomationResponse)
    assert "no vehicle reported a planning state" in response.Info[0].Value
