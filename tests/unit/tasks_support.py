"""Test doubles for the task tests: a straight-line route planner and scenario builders."""

from __future__ import annotations

import math

from services.bus import Bus
from services.clock import Clock
from services.context import ScenarioContext
from services.geometry.frame import LocalFrame
from services.messages import cmasi, route, uxtask
from services.routing.plan_answers import answer
from services.service import Service

LAT0, LON0 = 45.0, -120.0
FRAME = LocalFrame(LAT0, LON0)


class FakePlanner(Service):
    """Answers RoutePlanRequests in the AircraftPathPlanner group: straight legs, cost =
    distance / speed, waypoints [start, end] unless cost-only."""

    TYPE_NAME = "FakePlanner"

    def __init__(self, context: ScenarioContext, fail_routes: set[int] | None = None):
        super().__init__(context)
        self.speeds: dict[int, float] = {}
        self.requests: list[route.RoutePlanRequest] = []
        self.fail_routes = fail_routes or set()

    def start(self) -> None:
        self.join("AircraftPathPlanner")
        self.on(cmasi.EntityConfiguration, lambda m: self.speeds.__setitem__(m.ID, m.NominalSpeed))
        self.on(route.RoutePlanRequest, self._plan)

    def _plan(self, req: route.RoutePlanRequest) -> None:
        self.requests.append(req)
        speed = self.speeds.get(req.VehicleID, 0.0)
        plans = []
        for leg in req.RouteRequests:
            a = FRAME.to_ne(leg.StartLocation.Latitude, leg.StartLocation.Longitude)
            b = FRAME.to_ne(leg.EndLocation.Latitude, leg.EndLocation.Longitude)
            cost = int(math.dist(a, b) / speed * 1000) if speed > 0 else 0
            if leg.RouteID in self.fail_routes:
                cost = -1
            wps = []
            if not req.IsCostOnlyRequest:
                for loc in (leg.StartLocation, leg.EndLocation):
                    wps.append(cmasi.Waypoint(Latitude=loc.Latitude, Longitude=loc.Longitude))
            plans.append(route.RoutePlan(RouteID=leg.RouteID, Waypoints=wps, RouteCost=cost))
        answer(self, req, plans)


class Recorder(Service):
    """Keeps every message of the given types, in arrival order."""

    TYPE_NAME = "Recorder"

    def __init__(self, context: ScenarioContext, *types: type):
        super().__init__(context)
        self.types = types
        self.got: list = []

    def start(self) -> None:
        for t in self.types:
            self.on(t, self.got.append)

    def of(self, t: type) -> list:
        return [m for m in self.got if isinstance(m, t)]


def loc(north: float, east: float, alt: float = 0.0) -> cmasi.Location3D:
    lat, lon = FRAME.to_latlon(north, east)
    return cmasi.Location3D(Latitude=lat, Longitude=lon, Altitude=alt)


def ne(location: cmasi.Location3D) -> tuple[float, float]:
    return FRAME.to_ne(location.Latitude, location.Longitude)


def camera_payloads(gimbal: bool = True, band=cmasi.WavelengthBand.EO) -> list:
    camera = cmasi.CameraConfiguration(
        PayloadID=1001,
        SupportedWavelengthBand=band,
        FieldOfViewMode=cmasi.FOVOperationMode.Discrete,
        MinHorizontalFieldOfView=0.11,
        MaxHorizontalFieldOfView=45.0,
        DiscreteHorizontalFieldOfViewList=[45.0, 22.0, 7.6],
        VideoStreamHorizontalResolution=1024,
        VideoStreamVerticalResolution=768,
    )
    out = [camera]
    if gimbal:
        out.append(
            cmasi.GimbalConfiguration(
                PayloadID=101,
                MinElevation=-130.0,
                MaxElevation=40.0,
                IsElevationClamped=True,
                ContainedPayloadList=[1001],
            )
        )
    return out


def air_vehicle(vid: int, speed: float = 20.0, alt: float = 500.0, payloads=None):
    return cmasi.AirVehicleConfiguration(
        ID=vid,
        NominalSpeed=speed,
        NominalAltitude=alt,
        NominalAltitudeType=cmasi.AltitudeType.MSL,
        PayloadConfigurationList=camera_payloads() if payloads is None else payloads,
        NominalFlightProfile=cmasi.FlightProfile(MaxBankAngle=20.0, Airspeed=speed),
    )


def vehicle_state(vid: int, north: float = 0.0, east: float = 0.0, tasks=(), wp: int = 0):
    return cmasi.AirVehicleState(
        ID=vid,
        Location=loc(north, east, 500.0),
        Heading=0.0,
        AssociatedTasks=list(tasks),
        CurrentWaypoint=wp,
    )


def make_bus(*services_after) -> tuple[Bus, ScenarioContext, FakePlanner, Recorder]:
    """A bus with a manual clock, the fake planner and a recorder of the task outputs."""
    ctx = ScenarioContext(frame=FRAME)
    bus = Bus(Clock())
    planner = FakePlanner(ctx)
    rec = Recorder(
        ctx,
        uxtask.TaskInitialized,
        uxtask.TaskPlanOptions,
        uxtask.TaskImplementationResponse,
        uxtask.TaskActive,
        uxtask.TaskComplete,
        uxtask.SensorFootprintRequests,
        cmasi.ServiceStatus,
        cmasi.VehicleActionCommand,
    )
    bus.add(planner)
    bus.add(rec)
    return bus, ctx, planner, rec


def unique_request(rid: int, tasks: list[int], entities: list[int], region: int = 0):
    return uxtask.UniqueAutomationRequest(
        RequestID=rid,
        OriginalRequest=cmasi.AutomationRequest(
            EntityList=entities, TaskList=tasks, OperatingRegion=region
        ),
    )


def start_task(cls, task, configs, extra=(), options=None, before=()):
    """A bus with the fake planner, the configurations published (the planner learns the
    speeds), and the task service seeded with them as CreateNewService bundles them; services
    built from ``before`` (given the context) join the bus first."""
    bus, ctx, planner, rec = make_bus()
    for make in before:
        bus.add(make(ctx))
    for c in configs:
        bus.publish(c)
    bus.run_until_idle()
    svc = cls(ctx, task=task)
    svc.configure()
    svc.task_options.update(options or {})
    svc.seed([*configs, *extra])
    bus.add(svc)
    bus.run_until_idle()
    return bus, svc, planner, rec


def plan_options(bus: Bus, rec, task_id: int, entities=(1, 2), region: int = 0, rid: int = 1):
    """Ask for the task's options with a UniqueAutomationRequest; its one TaskPlanOptions."""
    bus.publish(unique_request(rid, [task_id], list(entities), region))
    bus.run_until_idle()
    (tpo,) = rec.of(uxtask.TaskPlanOptions)
    return tpo


def implementation_request(
    task_id: int,
    option_id: int,
    vehicle: int,
    start_ne=(0.0, 0.0),
    start_heading=0.0,
    first_wp: int = 1,
    rid: int = 1,
    request_id: int = 1,
    start_time: int = 0,
):
    return uxtask.TaskImplementationRequest(
        RequestID=rid,
        CorrespondingAutomationRequestID=request_id,
        StartingWaypointID=first_wp,
        VehicleID=vehicle,
        StartPosition=loc(*start_ne, 500.0),
        StartHeading=start_heading,
        StartTime=start_time,
        TaskID=task_id,
        OptionID=option_id,
    )


def fly_plan(bus: Bus, response: uxtask.TaskImplementationResponse, request_id: int = 1) -> None:
    """Announce the implemented waypoints as the plan, as PlanBuilder would."""
    mission = cmasi.MissionCommand(
        CommandID=1,
        VehicleID=response.VehicleID,
        WaypointList=response.TaskWaypoints,
        FirstWaypoint=response.TaskWaypoints[0].Number,
    )
    bus.publish(
        uxtask.UniqueAutomationResponse(
            ResponseID=request_id,
            OriginalResponse=cmasi.AutomationResponse(MissionCommandList=[mission]),
        )
    )
    bus.run_until_idle()
