"""The real planning pipeline on one in-memory bus with a manual clock, for the tests of the
services that sit around it (coordinator, batch summary, automation diagram)."""

from __future__ import annotations

from services.bus import Bus
from services.clock import Clock
from services.context import ScenarioContext
from services.messages import cmasi
from services.runner import DEFAULT_PIPELINE
from services.service import SERVICE_TYPES, Service
from tests.unit.tasks_support import FRAME, Recorder, air_vehicle, loc


def pipeline(entity_id: int = 100, *types: type, extra: tuple = ()) -> tuple[Bus, Recorder]:
    """DEFAULT_PIPELINE (TaskManager, validator, sensors, aggregator, visibility planner,
    assignment, plan builder), then ``extra`` services made from the context, and a Recorder of
    ``types`` (plus ServiceStatus); the scenario frame is tasks_support's."""
    ctx = ScenarioContext(entity_id=entity_id, frame=FRAME)
    bus = Bus(Clock())
    for name in DEFAULT_PIPELINE:
        service = SERVICE_TYPES[name](ctx)
        service.configure()
        bus.add(service)
    for make in extra:
        bus.add(make(ctx))
    rec = Recorder(ctx, cmasi.ServiceStatus, *types)
    bus.add(rec)
    return bus, rec


def service_of(bus: Bus, cls: type[Service]) -> Service:
    (found,) = [s for s in bus.services.values() if isinstance(s, cls)]
    return found


def air_state(vid: int, north: float, east: float, heading: float = 0.0, **fields):
    return cmasi.AirVehicleState(
        ID=vid, Location=loc(north, east, 500.0), Heading=heading, **fields
    )


def loiter(task_id: int, north: float, east: float, radius: float = 200.0, duration=60000):
    action = cmasi.LoiterAction(
        LoiterType=cmasi.LoiterType.Circular,
        Radius=radius,
        Duration=duration,
        Direction=cmasi.LoiterDirection.Clockwise,
        Location=loc(north, east, 500.0),
    )
    return cmasi.LoiterTask(TaskID=task_id, DesiredAction=action)


def publish_all(bus: Bus, messages, step_ms: int = 10) -> None:
    """Publish in order, letting ``step_ms`` of scenario time pass after each message."""
    for msg in messages:
        bus.publish(msg, sender="scenario")
        bus.run_until(bus.clock.now_ms() + step_ms)


def world(states, tasks, speed: float = 20.0, configs=None) -> list:
    """Configurations (air vehicles of ``speed``) for every state's vehicle, the states, then
    the tasks: the order a scenario sends them."""
    configs = configs or [air_vehicle(s.ID, speed=speed) for s in states]
    return [*configs, *states, *tasks]


def errors(rec: Recorder) -> list[str]:
    return [
        kv.Value
        for s in rec.of(cmasi.ServiceStatus)
        if s.StatusType == cmasi.ServiceStatusType.Error
        for kv in s.Info
    ]
