"""BatchSummaryService (§15.4): sandbox plans per vehicle and task, timed, energy, comm range
and keep-out conflicts; once with a scripted planner, once through the real pipeline."""

import copy
import math

import pytest

from services.batch_summary import FIRST_REQUEST_ID, BatchSummaryService
from services.bus import Bus
from services.clock import Clock
from services.context import ScenarioContext
from services.messages import cmasi, impact, uxtask
from services.service import Service
from services.tasks.task_service import TaskService
from tests.unit.pipeline_support import (
    air_state,
    errors,
    loiter,
    pipeline,
    publish_all,
    world,
)
from tests.unit.tasks_support import FRAME, Recorder, air_vehicle, loc, ne

SPEED = 10.0
TASK_POINTS = {21: [(1000.0, 0.0), (2000.0, 0.0)], 22: [(0.0, 1000.0)]}
STARTS = {1: (0.0, 0.0), 2: (0.0, 3000.0)}


def wp(number, ne_, tasks=(), actions=()):
    where = loc(*ne_, 500.0)
    return cmasi.Waypoint(
        Number=number,
        NextWaypoint=number + 1,
        Latitude=where.Latitude,
        Longitude=where.Longitude,
        Altitude=500.0,
        Speed=SPEED,
        AssociatedTasks=list(tasks),
        VehicleActionList=list(actions),
    )


class ScriptedPlanner(Service):
    """Answers each TaskAutomationRequest like the pipeline would: the vehicle flies from its
    start to each task's points (tagged) and leaves it by an untagged copy of the last one."""

    TYPE_NAME = "ScriptedPlanner"

    def __init__(self, repeat=1, fail=()):
        super().__init__(ScenarioContext(frame=FRAME))
        self.repeat, self.fail, self.seen = repeat, set(fail), []

    def start(self):
        self.on(uxtask.TaskAutomationRequest, self._plan)

    def _plan(self, req):
        self.seen.append(req)
        (vid,) = req.OriginalRequest.EntityList
        missions = []
        if not set(req.OriginalRequest.TaskList) & self.fail:
            wps = [wp(1, STARTS[vid])]
            for t in req.OriginalRequest.TaskList:
                for p in TASK_POINTS[t]:
                    wps.append(wp(len(wps) + 1, p, [t]))
                wps.append(wp(len(wps) + 1, TASK_POINTS[t][-1]))
            wps[-1].NextWaypoint = wps[-1].Number
            missions.append(cmasi.MissionCommand(VehicleID=vid, WaypointList=wps))
        answer = uxtask.TaskAutomationResponse(
            ResponseID=req.RequestID,
            OriginalResponse=cmasi.AutomationResponse(MissionCommandList=missions),
        )
        for _ in range(self.repeat):
            self.publish(copy.deepcopy(answer))


def scripted(world_=(), **planner):
    ctx = ScenarioContext(frame=FRAME)
    bus = Bus(Clock())
    svc = BatchSummaryService(ctx)
    svc.configure()
    planner_ = ScriptedPlanner(**planner)
    rec = Recorder(ctx, impact.BatchSummaryResponse)
    for s in (svc, planner_, rec):
        bus.add(s)
    for msg in world_:
        bus.publish(msg)
    bus.run_until_idle()
    return bus, svc, planner_, rec


def ask(bus, rec, vehicles=(1, 2), tasks=(21, 22), relationships=""):
    request = impact.BatchSummaryRequest(
        RequestID=7, Vehicles=list(vehicles), TaskList=list(tasks), TaskRelationships=relationships
    )
    bus.publish(request)
    bus.run_until_idle()
    (response,) = rec.of(impact.BatchSummaryResponse)
    assert response.ResponseID == 7
    return response


def summaries(response):
    return {
        (vs.VehicleID, vs.InitialTaskID, vs.DestinationTaskID): vs
        for ts in response.Summaries
        for vs in ts.PerformingVehicles
    }


def test_each_vehicle_and_task_is_planned_in_the_sandbox_and_timed():
    bus, _, planner, rec = scripted()
    response = ask(bus, rec)
    assert [(r.OriginalRequest.TaskList, r.OriginalRequest.EntityList) for r in planner.seen] == [
        ([21], [1]),
        ([21], [2]),
        ([22], [1]),
        ([22], [2]),
    ]
    assert all(r.SandBoxRequest for r in planner.seen)
    ids = [r.RequestID for r in planner.seen]
    assert ids == list(range(FIRST_REQUEST_ID, FIRST_REQUEST_ID + 4))
    assert [ts.TaskID for ts in response.Summaries] == [21, 22]
    assert [len(ts.PerformingVehicles) for ts in response.Summaries] == [2, 2]
    assert all(ts.BestEffort == 100.0 for ts in response.Summaries)
    got = summaries(response)
    line = got[(1, 0, 21)]  # 1000 m to the line at 10 m/s, then 1000 m along it
    assert (line.TimeToArrive, line.TimeOnTask) == (100000, 100000)
    assert [w.Number for w in line.WaypointList] == [1, 2, 3, 4] and line.FirstWaypoint == 1
    far = got[(2, 0, 21)]
    assert far.TimeToArrive == round(math.hypot(1000.0, 3000.0) / SPEED * 1000)
    assert got[(1, 0, 22)].TimeToArrive == 100000 and got[(1, 0, 22)].TimeOnTask == 0
    assert all(not vs.BeyondCommRange and not vs.ConflictsWithROZ for vs in got.values())
    assert all(vs.EnergyRemaining == 100.0 for vs in got.values())  # no states known


def test_with_relationships_each_ordered_pair_of_tasks_is_planned():
    bus, _, planner, rec = scripted()
    response = ask(bus, rec, vehicles=[1], relationships="|(p21 p22)")
    assert [
        (r.OriginalRequest.TaskList, r.OriginalRequest.TaskRelationships) for r in planner.seen
    ] == [
        ([21, 22], ".(p21 p22)"),
        ([22, 21], ".(p22 p21)"),
    ]
    got = summaries(response)
    assert sorted(got) == [(1, 0, 21), (1, 0, 22), (1, 21, 22), (1, 22, 21)]
    assert [vs.InitialTaskID for vs in response.Summaries[1].PerformingVehicles] == [0, 21]
    after_line = got[(1, 21, 22)]  # from the line's end (2000, 0) to the point (0, 1000)
    assert after_line.TimeToArrive == round(math.hypot(2000.0, 1000.0) / SPEED * 1000)
    assert after_line.FirstWaypoint == 4  # where the line segment ended
    assert got[(1, 0, 21)].TimeOnTask == 100000 and got[(1, 22, 21)].TimeOnTask == 100000


def test_a_repeated_answer_is_not_counted_twice():
    bus, _, _, rec = scripted(repeat=2)
    response = ask(bus, rec, vehicles=[1], relationships=".(p21 p22)")
    got = summaries(response)
    # (1, 0 -> 21) is in both pair answers' first legs, and each answer came twice
    assert [w.Number for w in got[(1, 0, 21)].WaypointList] == [1, 2, 3, 4]
    assert len(rec.of(impact.BatchSummaryResponse)) == 1


def test_request_ids_skip_every_id_already_used_on_the_bus():
    bus, _, planner, rec = scripted()
    bus.publish(uxtask.UniqueAutomationRequest(RequestID=FIRST_REQUEST_ID))
    bus.publish(uxtask.TaskAutomationRequest(RequestID=FIRST_REQUEST_ID + 2))
    bus.run_until_idle()
    planner.seen.clear()
    ask(bus, rec, vehicles=[1])
    assert [r.RequestID for r in planner.seen] == [FIRST_REQUEST_ID + 1, FIRST_REQUEST_ID + 3]


def test_a_failed_plan_leaves_its_summary_unknown_and_no_tasks_answers_at_once():
    bus, svc, _, rec = scripted(fail={22})
    got = summaries(ask(bus, rec, vehicles=[1]))
    assert (got[(1, 0, 22)].TimeToArrive, got[(1, 0, 22)].TimeOnTask) == (-1, -1)
    assert got[(1, 0, 22)].WaypointList == [] and got[(1, 0, 21)].TimeOnTask == 100000
    assert not svc.busy()
    bus2, _, planner2, rec2 = scripted()
    empty = ask(bus2, rec2, tasks=())
    assert empty.Summaries == [] and planner2.seen == []


def test_energy_is_what_the_state_has_less_the_rate_over_the_time():
    states = [
        air_state(1, 0.0, 0.0, EnergyAvailable=90.0, ActualEnergyRate=0.02),
        air_state(2, 0.0, 3000.0, EnergyAvailable=1.0, ActualEnergyRate=0.5),
    ]
    bus, _, _, rec = scripted(states)
    got = summaries(ask(bus, rec, tasks=[21]))
    assert got[(1, 0, 21)].EnergyRemaining == pytest.approx(90.0 - 200.0 * 0.02)
    assert got[(2, 0, 21)].EnergyRemaining == 0.0  # would run out: never negative


def tower(range_m, enabled=True, at=(0.0, 0.0)):
    return impact.RadioTowerConfiguration(
        ID=50, Position=loc(*at, 0.0), Range=range_m, Enabled=enabled
    )


@pytest.mark.parametrize(
    ("towers", "radio_m", "beyond"),
    [
        ((), 0.0, False),  # no tower known: nothing says it is out of range
        ((tower(2500.0),), 0.0, False),  # the line's far end is 2000 m out
        ((tower(1500.0),), 0.0, True),
        ((tower(1500.0),), 2500.0, False),  # the vehicle's own radio reaches further
        ((tower(5000.0, enabled=False),), 0.0, True),
        ((tower(1500.0), tower(2500.0, at=(1000.0, 0.0))), 0.0, False),
    ],
)
def test_beyond_comm_range_needs_one_tower_covering_the_whole_plan(towers, radio_m, beyond):
    towers = [dataclass_copy(t, ID=50 + k) for k, t in enumerate(towers)]
    payloads = [impact.RadioConfiguration(PayloadID=7, Range=radio_m)] if radio_m else []
    config = air_vehicle(1, payloads=payloads)
    bus, _, _, rec = scripted([config, air_state(1, 0.0, 0.0), *towers])
    got = summaries(ask(bus, rec, vehicles=[1], tasks=[21]))
    assert got[(1, 0, 21)].BeyondCommRange is beyond


def dataclass_copy(obj, **changes):
    out = copy.deepcopy(obj)
    for k, v in changes.items():
        setattr(out, k, v)
    return out


# -- through the real pipeline ------------------------------------------------------------------


def test_a_batch_through_the_pipeline_times_every_pair_and_changes_no_real_plan():
    bus, rec = pipeline(
        100,
        impact.BatchSummaryResponse,
        cmasi.AutomationResponse,
        uxtask.UniqueAutomationRequest,
        extra=(BatchSummaryService,),
    )
    states = [
        air_state(1, 0.0, 0.0, EnergyAvailable=90.0, ActualEnergyRate=0.01),
        air_state(2, 0.0, 4000.0, EnergyAvailable=80.0, ActualEnergyRate=0.02),
    ]
    view = cmasi.Wedge(AzimuthCenterline=0.0, VerticalCenterline=-45.0)
    line = cmasi.LineSearchTask(
        TaskID=21, PointList=[loc(3000.0, -500.0), loc(3000.0, 1500.0)], ViewAngleList=[view]
    )
    hold = loiter(22, 3000.0, 4000.0, radius=250.0, duration=30000)  # its centre in zone 5
    zone = cmasi.KeepOutZone(
        ZoneID=5, Boundary=cmasi.Rectangle(CenterPoint=loc(3000.0, 4000.0), Width=600, Height=600)
    )
    publish_all(bus, world(states, [zone, line, hold]))
    bus.run_until(bus.clock.now_ms() + 500)
    bus.publish(cmasi.AutomationRequest(EntityList=[1, 2], TaskList=[21, 22]))
    bus.run_until(bus.clock.now_ms() + 10000)
    (real,) = rec.of(cmasi.AutomationResponse)
    tasks = sorted(
        (s for s in bus.services.values() if isinstance(s, TaskService)), key=lambda s: s.task_id
    )
    plans_before = {s.task_id: (copy.deepcopy(s._plans), set(s.assigned)) for s in tasks}
    assert any(assigned for _, assigned in plans_before.values())

    bus.publish(impact.BatchSummaryRequest(RequestID=9, Vehicles=[1, 2], TaskList=[21, 22]))
    bus.run_until(bus.clock.now_ms() + 60000)
    (response,) = rec.of(impact.BatchSummaryResponse)
    sandbox = [r for r in rec.of(uxtask.UniqueAutomationRequest) if r.RequestID >= FIRST_REQUEST_ID]
    assert len(sandbox) == 4 and all(r.SandBoxRequest for r in sandbox)
    assert rec.of(cmasi.AutomationResponse) == [real]  # nobody was sent a new mission
    assert {s.task_id: (s._plans, s.assigned) for s in tasks} == plans_before

    got = summaries(response)
    assert sorted(got) == [(1, 0, 21), (1, 0, 22), (2, 0, 21), (2, 0, 22)]
    for (vid, _, tid), vs in got.items():
        assert vs.TimeToArrive > 0 and vs.TimeOnTask > 0
        start = ne(states[vid - 1].Location)
        first_on_task = next(w for w in vs.WaypointList if tid in w.AssociatedTasks)
        leg = math.dist(start, ne(first_on_task))
        assert vs.TimeToArrive == pytest.approx(leg / 20.0 * 1000.0, rel=0.10)
        state = states[vid - 1]
        spent = (vs.TimeToArrive + vs.TimeOnTask) / 1000.0 * state.ActualEnergyRate
        assert vs.EnergyRemaining == pytest.approx(state.EnergyAvailable - spent, abs=1e-3)
        assert vs.BeyondCommRange is False  # no tower known
    # the loiter is 5 km from vehicle 1 and 3 km from vehicle 2 at 20 m/s, then its 30 s
    assert got[(1, 0, 22)].TimeToArrive == pytest.approx(5000.0 / 20.0 * 1000.0, rel=0.10)
    assert got[(2, 0, 22)].TimeToArrive == pytest.approx(3000.0 / 20.0 * 1000.0, rel=0.10)
    assert got[(1, 0, 22)].TimeOnTask == 30000
    # the line is 2000 m long whichever end the vehicle takes
    assert got[(1, 0, 21)].TimeOnTask == pytest.approx(2000.0 / 20.0 * 1000.0, rel=0.10)
    assert (got[(1, 0, 22)].ConflictsWithROZ, got[(1, 0, 22)].ROZIDs) == (True, [5])
    assert got[(2, 0, 22)].ConflictsWithROZ is True
    assert not got[(1, 0, 21)].ConflictsWithROZ and got[(1, 0, 21)].ROZIDs == []
    assert errors(rec) == [] and bus.faults == []
