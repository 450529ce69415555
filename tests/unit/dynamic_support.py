"""Test helpers for the dynamic tasks (Watch, Escort, CommRelay): a ground planner, a recorder of
MissionCommands, and a vehicle taken from options to being on task."""

from __future__ import annotations

from services.messages import cmasi, uxtask, vehicles
from tests.unit.tasks_support import (
    FakePlanner,
    Recorder,
    camera_payloads,
    fly_plan,
    implementation_request,
    loc,
    start_task,
    unique_request,
)


class GroundFakePlanner(FakePlanner):
    """The straight-leg planner, answering the GroundPathPlanner group."""

    TYPE_NAME = "GroundFakePlanner"

    def start(self) -> None:
        super().start()
        self.join("GroundPathPlanner")


def ground_vehicle(vid: int, speed: float = 10.0, alt: float = 0.0):
    return vehicles.GroundVehicleConfiguration(
        ID=vid,
        NominalSpeed=speed,
        NominalAltitude=alt,
        NominalAltitudeType=cmasi.AltitudeType.MSL,
        PayloadConfigurationList=camera_payloads(),
    )


def air_state(vid, north=0.0, east=0.0, tasks=(), wp=0, time=0, heading=0.0, speed=0.0):
    return cmasi.AirVehicleState(
        ID=vid,
        Location=loc(north, east, 500.0),
        Heading=heading,
        Groundspeed=speed,
        AssociatedTasks=list(tasks),
        CurrentWaypoint=wp,
        Time=time,
    )


def ground_state(vid, north=0.0, east=0.0, tasks=(), wp=0, time=0):
    return vehicles.GroundVehicleState(
        ID=vid,
        Location=loc(north, east, 0.0),
        AssociatedTasks=list(tasks),
        CurrentWaypoint=wp,
        Time=time,
    )


def start_dynamic(cls, task, configs, extra=(), options=None, ground=False):
    """start_task plus a recorder of MissionCommands (the re-plans) joined after the task."""
    before = (GroundFakePlanner,) if ground else ()
    bus, svc, planner, rec = start_task(cls, task, configs, extra, options, before)
    missions = Recorder(svc.context, cmasi.MissionCommand)
    bus.add(missions)
    bus.run_until_idle()
    ground_planner = next(
        (s for s in bus.services.values() if isinstance(s, GroundFakePlanner)), None
    )
    return bus, svc, ground_planner if ground else planner, rec, missions


def request_options(bus, rec, task_id, entities, region=0, rid=1):
    """The TaskPlanOptions answering one more UniqueAutomationRequest."""
    bus.publish(unique_request(rid, [task_id], list(entities), region))
    bus.run_until_idle()
    return rec.of(uxtask.TaskPlanOptions)[-1]


def implement(bus, rec, task_id, option_id, vehicle, start_ne=(0.0, 0.0), request_id=1, first_wp=1):
    bus.publish(
        implementation_request(
            task_id, option_id, vehicle, start_ne, first_wp=first_wp, request_id=request_id
        )
    )
    bus.run_until_idle()
    return rec.of(uxtask.TaskImplementationResponse)[-1]


def put_on_task(
    bus, rec, task_id, vehicle, option_id, entities, region=0, speed=None, alt=None, first_wp=1
):
    """Options, implementation and plan for one vehicle; ``speed``/``alt`` change the plan's
    last waypoint (the pair a dynamic task remembers). Returns the implementation response."""
    request_options(bus, rec, task_id, entities, region)
    resp = implement(bus, rec, task_id, option_id, vehicle, first_wp=first_wp)
    last = resp.TaskWaypoints[-1]
    if speed is not None:
        last.Speed = speed
    if alt is not None:
        last.Altitude = alt
    fly_plan(bus, resp)
    return resp


def errors(rec) -> list[cmasi.ServiceStatus]:
    return [s for s in rec.of(cmasi.ServiceStatus) if s.StatusType == cmasi.ServiceStatusType.Error]


def warnings(rec) -> list[str]:
    return [
        s.Info[0].Value
        for s in rec.of(cmasi.ServiceStatus)
        if s.StatusType == cmasi.ServiceStatusType.Warning
    ]
