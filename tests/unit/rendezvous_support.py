"""Builders for the RendezvousTask tests: the task, its vehicles, the assignment messages a
pipeline would send, the real planning pipeline, and flight times along a mission."""

from __future__ import annotations

import math

from services.bus import Bus
from services.clock import Clock
from services.context import ScenarioContext
from services.messages import cmasi, uxtask
from services.runner import DEFAULT_PIPELINE
from services.service import SERVICE_TYPES
from services.tasks import rendezvous  # noqa: F401 - registers the task
from tests.unit.tasks_support import FRAME, Recorder, air_vehicle, loc, ne

TASK = 41
SPEED = 20.0
MEET = [(3000.0, 0.0), (3000.0, 200.0)]  # two rendezvous states


def rendezvous_task(points, entities=None, participants=None, altitude=500.0, task_id=TASK):
    """A RendezvousTask with one state per (north, east) point, for ``entities`` (0 = any)."""
    entities = entities or [0] * len(points)
    states = [
        uxtask.PlanningState(EntityID=v, PlanningPosition=loc(n, e, altitude), PlanningHeading=0.0)
        for (n, e), v in zip(points, entities, strict=True)
    ]
    k = len(points) if participants is None else participants
    return uxtask.RendezvousTask(TaskID=task_id, NumberOfParticipants=k, RendezvousStates=states)


def aircraft(vid: int, lo: float = 15.0, hi: float = 30.0) -> cmasi.AirVehicleConfiguration:
    config = air_vehicle(vid, speed=SPEED, payloads=[])
    config.MinimumSpeed, config.MaximumSpeed = lo, hi
    return config


def air_state(vid, north, east, heading=0.0, time=0, tasks=(), wp=0):
    return cmasi.AirVehicleState(
        ID=vid,
        Location=loc(north, east, 500.0),
        Heading=heading,
        Airspeed=SPEED,
        Groundspeed=SPEED,
        Time=time,
        AssociatedTasks=list(tasks),
        CurrentWaypoint=wp,
    )


def assignment(vid, option, done_ms, task=TASK):
    return uxtask.TaskAssignment(
        TaskID=task, OptionID=option, AssignedVehicle=vid, TimeTaskCompleted=done_ms
    )


def summary(*assignments, request_id=1):
    return uxtask.TaskAssignmentSummary(
        CorrespondingAutomationRequestID=request_id, TaskList=list(assignments)
    )


def cost(vid, to_option, ms, to_task=TASK, from_task=0, from_option=0):
    return uxtask.TaskOptionCost(
        VehicleID=vid,
        IntialTaskID=from_task,
        IntialTaskOption=from_option,
        DestinationTaskID=to_task,
        DestinationTaskOption=to_option,
        TimeToGo=ms,
    )


def matrix(*costs, request_id=1):
    return uxtask.AssignmentCostMatrix(
        CorrespondingAutomationRequestID=request_id, CostMatrix=list(costs)
    )


def neighbours(*entries):
    """NeighborLocations from (vehicle, north, east) triples."""
    return [
        uxtask.PlanningState(EntityID=v, PlanningPosition=loc(n, e, 500.0)) for v, n, e in entries
    ]


def length(points) -> float:
    return sum(math.dist(a, b) for a, b in zip(points, points[1:], strict=False))


def time_to_rendezvous(waypoints, task=TASK, start=None, speed=SPEED) -> float:
    """Seconds from ``start`` (or the first waypoint) to the last waypoint tagged with the
    task, flying the waypoints in order at ``speed``."""
    last = max(i for i, w in enumerate(waypoints) if task in w.AssociatedTasks)
    pts = [ne(w) for w in waypoints[: last + 1]]
    if start is not None:
        pts.insert(0, start)
    return length(pts) / speed


def pipeline(*types):
    """TaskManager, validator, sensors, aggregator, visibility planner, assignment and plan
    builder on one bus with a manual clock; a Recorder of ServiceStatus and ``types``."""
    ctx = ScenarioContext(frame=FRAME)
    bus = Bus(Clock())
    for name in DEFAULT_PIPELINE:
        service = SERVICE_TYPES[name](ctx)
        service.configure()
        bus.add(service)
    rec = Recorder(ctx, cmasi.ServiceStatus, *types)
    bus.add(rec)
    return bus, rec


def send_all(bus: Bus, messages, settle_ms: int = 5000) -> None:
    """Publish in order 10 ms apart, then let the pipeline finish."""
    for msg in messages:
        bus.publish(msg, sender="scenario")
        bus.run_until(bus.clock.now_ms() + 10)
    bus.run_until(bus.clock.now_ms() + settle_ms)


def errors(rec) -> list[str]:
    return [
        kv.Value
        for s in rec.of(cmasi.ServiceStatus)
        if s.StatusType == cmasi.ServiceStatusType.Error
        for kv in s.Info
    ]
