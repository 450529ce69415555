"""PlanBuilderService: assignment order, chained numbering, projections and error answers."""

from services.automation.plan_builder import PlanBuilderService
from services.bus import Bus
from services.messages import cmasi, impact, uxtask
from services.service import Service


class FakeTasks(Service):
    """Answers TaskImplementationRequests with three waypoints (two tagged, one terminal copy)."""

    TYPE_NAME = "FakeTasks"

    def __init__(self, empty_for=()):
        super().__init__()
        self.requests, self.empty_for = [], set(empty_for)

    def start(self):
        self.on(uxtask.TaskImplementationRequest, self.implement)

    def implement(self, req):
        self.requests.append(req)
        n = req.StartingWaypointID
        wps = (
            []
            if req.TaskID in self.empty_for
            else [
                cmasi.Waypoint(
                    Number=n + i,
                    NextWaypoint=n + i + 1 if i < 2 else n + i,
                    Latitude=1.0 + req.TaskID,
                    Longitude=float(i),
                    Speed=22.0,
                    AssociatedTasks=[req.TaskID] if i < 2 else [],
                )
                for i in range(3)
            ]
        )
        self.publish(
            uxtask.TaskImplementationResponse(
                ResponseID=req.RequestID,
                CorrespondingAutomationRequestID=req.CorrespondingAutomationRequestID,
                TaskID=req.TaskID,
                OptionID=req.OptionID,
                VehicleID=req.VehicleID,
                TaskWaypoints=wps,
                FinalLocation=cmasi.Location3D(Latitude=1.0 + req.TaskID, Longitude=2.0),
                FinalHeading=90.0,
                FinalTime=req.StartTime + 1000 * req.TaskID,
            )
        )


class Out(Service):
    TYPE_NAME = "Out"

    def __init__(self):
        super().__init__()
        self.responses, self.statuses = [], []

    def start(self):
        self.on(uxtask.UniqueAutomationResponse, self.responses.append)
        self.on(cmasi.ServiceStatus, self.statuses.append)


def setup(**cfg):
    bus = Bus()
    pb = PlanBuilderService()
    pb.configure(**cfg)
    bus.add(pb)
    tasks, out = bus.add(FakeTasks()), bus.add(Out())
    for v in (1, 2):
        bus.publish(
            cmasi.AirVehicleState(
                ID=v,
                Heading=0.0,
                Time=500,
                Location=cmasi.Location3D(Latitude=0.0, Longitude=v / 100),
                PayloadStateList=[cmasi.GimbalState(PayloadID=100 + v)],
            )
        )
    bus.publish(
        uxtask.UniqueAutomationRequest(
            RequestID=7,
            OriginalRequest=cmasi.AutomationRequest(
                EntityList=[1, 2], TaskList=[3, 4, 5], OperatingRegion=10
            ),
        )
    )
    bus.run_until_idle()
    return bus, pb, tasks, out


def summary(*assignments, rid=7):
    return uxtask.TaskAssignmentSummary(
        CorrespondingAutomationRequestID=rid,
        TaskList=[
            uxtask.TaskAssignment(TaskID=t, OptionID=o, AssignedVehicle=v)
            for t, o, v in assignments
        ],
    )


def test_missions_are_chained_in_assignment_order():
    bus, pb, tasks, out = setup(AssignmentStartPointLead_m="100")
    bus.publish(summary((3, 1, 1), (4, 2, 2), (5, 1, 1)))
    bus.run_until_idle()
    assert [(r.TaskID, r.VehicleID, r.StartingWaypointID) for r in tasks.requests] == [
        (3, 1, 1),
        (4, 2, 1),
        (5, 1, 4),
    ]
    first, third = tasks.requests[0], tasks.requests[2]
    assert first.RegionID == 10 and first.StartTime == 500
    assert 0.0008 < first.StartPosition.Latitude < 0.001  # 100 m ahead along heading 0 (north)
    assert third.StartPosition.Latitude == 4.0 and third.StartHeading == 90.0  # task 3's end
    assert third.StartTime == 500 + 3000
    assert [n.EntityID for n in first.NeighborLocations] == [2]
    (resp,) = out.responses
    assert resp.ResponseID == 7 and resp.OriginalResponse.Info == []
    m1, m2 = resp.OriginalResponse.MissionCommandList
    assert m1.VehicleID == 1 and m2.VehicleID == 2 and m1.FirstWaypoint == 1
    numbers = [w.Number for w in m1.WaypointList]
    assert numbers == [1, 2, 3, 4, 5, 6]
    assert [w.NextWaypoint for w in m1.WaypointList] == [2, 3, 4, 5, 6, 6]  # linked across tasks
    assert [a.PayloadID for a in m1.VehicleActionList] == [101]
    assert m1.VehicleActionList[0].Elevation == -60.0
    finals = {f.EntityID: f.PlanningPosition.Latitude for f in resp.FinalStates}
    assert finals == {1: 6.0, 2: 5.0}
    assert any(
        "UniqueAutomationResponse[7] - sent" == kv.Key for s in out.statuses for kv in s.Info
    )
    assert bus.faults == [] and not pb.busy()


def test_unknown_request_and_empty_summary_are_answered_with_errors():
    bus, pb, tasks, out = setup()
    bus.publish(summary((3, 1, 1), rid=99))
    bus.publish(summary(rid=7))
    bus.run_until_idle()
    assert tasks.requests == []
    assert [r.ResponseID for r in out.responses] == [99, 7]
    assert "not found" in out.responses[0].OriginalResponse.Info[0].Value
    assert "No assignments found" in out.responses[1].OriginalResponse.Info[0].Value


def test_vehicle_without_state_is_an_error():
    bus, pb, tasks, out = setup()
    bus.publish(
        uxtask.UniqueAutomationRequest(
            RequestID=8, OriginalRequest=cmasi.AutomationRequest(EntityList=[1, 9], TaskList=[3])
        )
    )
    bus.publish(summary((3, 1, 1), rid=8))
    bus.run_until_idle()
    assert "[9]" in out.responses[0].OriginalResponse.Info[0].Value


def test_empty_waypoint_list_skips_the_task_and_is_reported():
    bus, pb, tasks, out = setup()
    tasks.empty_for = {4}
    bus.publish(summary((3, 1, 1), (4, 1, 2)))
    bus.run_until_idle()
    (resp,) = out.responses
    assert [m.VehicleID for m in resp.OriginalResponse.MissionCommandList] == [1]
    assert "reported an empty waypoint list" in resp.OriginalResponse.Info[0].Value


def test_loiter_turn_type_and_overrides_for_every_task():
    bus, pb, tasks, out = setup(AddLoiterToEndOfMission="true", TurnType="FlyOver")
    bus.publish(
        impact.ImpactAutomationRequest(
            RequestID=7,
            OverridePlanningConditions=[
                impact.SpeedAltPair(VehicleID=1, TaskID=0, Speed=30.0, Altitude=321.0)
            ],
        )
    )
    bus.publish(summary((3, 1, 1), (5, 1, 1), (4, 1, 2)))
    bus.run_until_idle()
    m1, m2 = out.responses[0].OriginalResponse.MissionCommandList
    assert {w.Speed for w in m1.WaypointList} == {30.0} and {
        w.Altitude for w in m1.WaypointList
    } == {321.0}
    assert {w.Speed for w in m2.WaypointList} == {22.0}
    assert all(w.TurnType == cmasi.TurnType.FlyOver for m in (m1, m2) for w in m.WaypointList)
    for m in (m1, m2):  # every vehicle gets its loiter, not only single-vehicle plans
        (loiter,) = m.WaypointList[-1].VehicleActionList
        assert isinstance(loiter, cmasi.LoiterAction) and loiter.Radius == 300.0
