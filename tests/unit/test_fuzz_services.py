"""Fuzzing the services (issue 7, item 5): random instances of every message type a service
subscribes to never make an exception escape a handler, and the pipeline still plans
05_AssignTasks afterwards. Derandomized, bounded example counts."""

from __future__ import annotations

import math
import random
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gcs.plan_record import PlanRecord
from services import catalog
from services.bus import Bus
from services.clock import Clock
from services.messages import LmcpObject, cmasi, subtypes
from services.messages.uxtask import PlanningState
from services.runner import build
from services.scenario import load_scenario
from services.service import SERVICE_TYPES, Service
from services.tasks.task_service import TaskService
from tests.lmcp_strategies import instances

CFG = Path("/work/shared/scenarios/openuxas/05_AssignTasks/AssignTasks_cfg.xml")
EXAMPLES_PER_SERVICE = 120
EXAMPLES_PER_PIPELINE_SERVICE = 40
STEP_MS = 250  # scenario time let run after each fuzzed message, so timers fire too


def _fuzz(examples: int) -> settings:
    return settings(
        max_examples=examples,
        derandomize=True,
        database=None,
        deadline=None,
        suppress_health_check=list(HealthCheck),
    )


SCENARIO = load_scenario(CFG)
catalog.import_all()
SERVICE_CLASSES = sorted({cls for cls in SERVICE_TYPES.values()}, key=lambda c: c.TYPE_NAME)


def _task_for(cls: type[TaskService]) -> cmasi.Task:
    """A valid task of the service's type: the scenario's own where it has one."""
    for task in SCENARIO.objects(cmasi.Task):
        if type(task) is cls.TASK_TYPE:
            return task
    where = SCENARIO.objects(cmasi.PointSearchTask)[0].SearchLocation
    if cls.TASK_TYPE is cmasi.LoiterTask:
        return cmasi.LoiterTask(TaskID=70, DesiredAction=cmasi.LoiterAction(Location=where))
    if cls.TASK_TYPE is cmasi.MustFlyTask:
        return cmasi.MustFlyTask(TaskID=80, Position=where)
    if cls.TASK_TYPE.LMCP_FIELDS == cmasi.Task.LMCP_FIELDS:  # no fields of its own to fill
        return cls.TASK_TYPE(TaskID=90)
    name = cls.TASK_TYPE.LMCP_NAME
    if name == "CordonTask":
        return cls.TASK_TYPE(TaskID=91, CordonLocation=where)
    if name in ("ImpactPointSearchTask", "PatternSearchTask"):
        return cls.TASK_TYPE(TaskID=93, SearchLocation=where)
    if name == "RendezvousTask":  # one participant at one state
        states = [PlanningState(PlanningPosition=where)]
        return cls.TASK_TYPE(TaskID=95, NumberOfParticipants=1, RendezvousStates=states)
    if name in (
        "ImpactLineSearchTask",  # its LOI/AOI is not bundled: the error path
        "AngledAreaSearchTask",
        "MultiVehicleWatchTask",  # the entity-tracking tasks: their target unknown
        "BlockadeTask",
        "WatchTask",
        "EscortTask",
        "CommRelayTask",
    ):
        return cls.TASK_TYPE(TaskID=94)
    raise AssertionError(f"no task known for {cls.TYPE_NAME}")


def _make(cls: type[Service]) -> Service:
    if issubclass(cls, TaskService):
        service = cls(SCENARIO.context, task=_task_for(cls))
    else:
        service = cls(SCENARIO.context)
    service.configure()
    return service


def _messages_for(service: Service) -> st.SearchStrategy[LmcpObject]:
    """Every handled type weighted alike, then one of its concrete classes, then an instance."""
    bases = sorted(service._handlers, key=lambda c: c.LMCP_FULL_NAME)
    return st.sampled_from(bases).flatmap(
        lambda base: st.sampled_from(subtypes(base)).flatmap(lambda c: instances(c, 2))
    )


HOSTILE_REALS = (math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324)


def _poison(obj: LmcpObject, rnd: random.Random) -> LmcpObject:
    """Replace about a third of the real fields, at every depth, by NaN, infinities or
    extremes: values the XML and JSON readers accept, so the services must survive them."""
    for spec in obj.LMCP_FIELDS:
        value = getattr(obj, spec.name)
        if spec.kind == "struct":
            for item in value if spec.array else (value,):
                if item is not None:
                    _poison(item, rnd)
        elif spec.type in ("real32", "real64"):
            if spec.array:
                setattr(obj, spec.name, [_hostile(v, rnd) for v in value])
            else:
                setattr(obj, spec.name, _hostile(value, rnd))
    return obj


def _hostile(value: float, rnd: random.Random) -> float:
    return rnd.choice(HOSTILE_REALS) if rnd.random() < 0.35 else value


def _faults(bus: Bus) -> str:
    return "\n".join(f"{f.service} on {f.what}: {f.error}\n{f.trace}" for f in bus.faults[:3])


def _feed(bus: Bus, service: Service, examples: int, hostile: bool = False) -> int:
    """Send ``examples`` random messages to ``service``, running time on after each one;
    ``hostile``: with NaN, infinite and extreme reals too."""
    seen = [0]
    messages = _messages_for(service)
    if hostile:
        messages = st.tuples(messages, st.randoms(use_true_random=False)).map(
            lambda pair: _poison(*pair)
        )

    @_fuzz(examples)
    @given(messages)
    def feed(msg: LmcpObject) -> None:
        seen[0] += 1
        bus.send(msg, to=service.name, sender="fuzz")
        bus.run_until(bus.clock.now_ms() + STEP_MS)
        assert bus.faults == [], _faults(bus)

    feed()
    return seen[0]


@pytest.mark.parametrize("hostile", [False, True], ids=["finite", "hostile-reals"])
@pytest.mark.parametrize("cls", SERVICE_CLASSES, ids=lambda c: c.TYPE_NAME)
def test_no_exception_escapes_a_service_fed_random_messages(cls: type[Service], hostile: bool):
    bus = Bus(Clock())
    service = bus.add(_make(cls))
    assert bus.faults == [], _faults(bus)
    for m in SCENARIO.messages:  # a world to react to, so deeper paths are reached
        if not isinstance(m.msg, cmasi.AutomationRequest):
            bus.send(m.msg, to=service.name, sender="scenario")
    bus.run_until_idle()
    if not service._handlers:
        pytest.skip(f"{cls.TYPE_NAME} subscribes to nothing")
    assert _feed(bus, service, EXAMPLES_PER_SERVICE, hostile) > 0
    assert bus.faults == [], _faults(bus)


def test_the_pipeline_survives_fuzzing_and_still_plans_05_assign_tasks():
    bus = Bus(Clock())
    record = PlanRecord(bus)
    run = build(SCENARIO, bus)
    assert run.run()
    assert len(record.responses) == 1 and record.responses[0].MissionCommandList
    fed = 0
    for name in list(bus.services):  # the cfg's services, the task services, ServiceManager
        service = bus.services.get(name)
        if service is not None and service._handlers:
            fed += _feed(bus, service, EXAMPLES_PER_PIPELINE_SERVICE, hostile=fed % 2 == 1)
    assert fed > 0
    # Garbage may have overwritten the world (zones, states, tasks): send it again, then ask.
    t0 = bus.clock.now_ms() + 1000
    request = SCENARIO.objects(cmasi.AutomationRequest)[0]
    scenario_msgs = [m for m in SCENARIO.messages if m.msg is not request]
    for k, m in enumerate(scenario_msgs):
        bus.clock.call_at(t0 + 10 * k, lambda msg=m.msg: bus.publish(msg, sender="scenario"))
    t_request = t0 + 10 * len(scenario_msgs) + 2000
    bus.clock.call_at(t_request, lambda: bus.publish(request, sender="scenario"))
    bus.run_until(t_request)
    assert bus.run_while(run.busy, t_request + 60_000)
    assert bus.faults == [], _faults(bus)
    first, final = record.responses[0], record.responses[-1]
    assert final is not first
    assert sorted(m.VehicleID for m in final.MissionCommandList) == [1, 2]
    assert all(m.WaypointList for m in final.MissionCommandList)
    # The same tasks planned as before the fuzzing (TaskRelationships picks 3 or 5, not both).
    assert _tagged(final) == _tagged(first) >= {1, 2, 4, 6}


def _tagged(response: cmasi.AutomationResponse) -> set[int]:
    return {
        t for m in response.MissionCommandList for w in m.WaypointList for t in w.AssociatedTasks
    }


class _Fragile(Service):
    """Crashes on any EntityState with a negative ID: the fuzzer must notice."""

    TYPE_NAME = "Fragile"

    def start(self) -> None:
        self.on(cmasi.EntityState, self._state)

    def _state(self, msg: cmasi.EntityState) -> None:
        if msg.ID < 0:
            raise ValueError("negative id")


def test_the_fuzzer_notices_a_handler_that_crashes():
    bus = Bus(Clock())
    service = bus.add(_Fragile())
    with pytest.raises(AssertionError, match="negative id"):
        _feed(bus, service, 200)


def _statuses(bus: Bus) -> list[str]:
    seen: list[str] = []
    bus.observers.append(
        lambda env: (
            seen.extend(kv.Value for kv in env.msg.Info)
            if isinstance(env.msg, cmasi.ServiceStatus)
            else None
        )
    )
    return seen


def test_found_by_fuzzing_infinite_bank_angle_is_refused_with_a_status():
    bus = Bus(Clock())
    seen = _statuses(bus)
    planner = bus.add(_make(SERVICE_TYPES["RoutePlannerVisibilityService"]))
    cfg = cmasi.AirVehicleConfiguration(
        ID=9,
        NominalSpeed=20.0,
        NominalFlightProfile=cmasi.FlightProfile(MaxBankAngle=math.inf),
    )
    bus.send(cfg, to=planner.name, sender="test")
    bus.run_until_idle()
    assert bus.faults == []
    assert 9 not in planner.vehicles
    assert any("not finite" in text for text in seen)


def test_found_by_fuzzing_nan_zone_boundary_is_a_zone_error():
    bus = Bus(Clock())
    seen = _statuses(bus)
    planner = bus.add(_make(SERVICE_TYPES["RoutePlannerVisibilityService"]))
    corners = [(0.0, 0.0), (0.0, 0.01), (math.nan, 0.01)]
    boundary = cmasi.Polygon(
        BoundaryPoints=[cmasi.Location3D(Latitude=a, Longitude=b) for a, b in corners]
    )
    bus.send(cmasi.KeepOutZone(ZoneID=5, Boundary=boundary), to=planner.name, sender="test")
    bus.run_until_idle()
    assert bus.faults == []
    assert any("Boundary.BoundaryPoints[2].Latitude is not a finite number" in t for t in seen)


def test_found_by_fuzzing_nan_task_geometry_fails_service_creation_cleanly():
    bus = Bus(Clock())
    seen = _statuses(bus)
    manager = bus.add(_make(SERVICE_TYPES["TaskManagerService"]))
    area = cmasi.Circle(CenterPoint=cmasi.Location3D(Latitude=1.0, Longitude=2.0), Radius=math.inf)
    bus.send(cmasi.AreaSearchTask(TaskID=4, SearchArea=area), to=manager.name, sender="test")
    bus.run_until_idle()
    assert bus.faults == []
    assert not any(isinstance(s, TaskService) for s in bus.services.values())
    assert any("SearchArea.Radius is not a finite number" in t for t in seen)
