"""Helpers for the team tasks' tests (MultiVehicleWatch, Blockade, Cordon): entity states, ground
vehicles, the road planner on the test road map, and the whole planning pipeline on one bus."""

from __future__ import annotations

from pathlib import Path

from services.assignment.service import AssignmentTreeBranchBoundService
from services.automation.plan_builder import PlanBuilderService
from services.automation.validator import AutomationRequestValidatorService
from services.bus import Bus
from services.clock import Clock
from services.context import ScenarioContext
from services.messages import cmasi, uxtask, vehicles
from services.routing.aggregator import RouteAggregatorService
from services.routing.osm_planner import OsmPlannerService
from services.routing.visibility_planner import RoutePlannerVisibilityService
from tests.unit.tasks_support import FRAME, Recorder, loc

DATA = Path(__file__).resolve().parents[1] / "data"
ERROR = cmasi.ServiceStatusType.Error


def state(vid: int, north: float, east: float, tasks=(), heading=0.0, alt=500.0, cls=None):
    """An EntityState (AirVehicleState unless ``cls``) at (north, east) local metres."""
    cls = cls or cmasi.AirVehicleState
    return cls(
        ID=vid,
        Location=loc(north, east, alt),
        Heading=heading,
        AssociatedTasks=list(tasks),
        Groundspeed=15.0,
    )


def ground_vehicle(vid: int, speed: float = 10.0) -> vehicles.GroundVehicleConfiguration:
    return vehicles.GroundVehicleConfiguration(
        ID=vid, NominalSpeed=speed, NominalAltitude=0.0, NominalAltitudeType=cmasi.AltitudeType.AGL
    )


def road_planner(ctx: ScenarioContext, osm_file: str = "roads.osm") -> OsmPlannerService:
    planner = OsmPlannerService(ScenarioContext(frame=ctx.frame, base_dir=DATA))
    planner.configure(OsmFile=osm_file)
    return planner


def errors(rec: Recorder) -> list[str]:
    return [s.Info[0].Value for s in rec.of(cmasi.ServiceStatus) if s.StatusType == ERROR]


def pipeline(task_cls, task, configs, states):
    """Validator, route aggregator, visibility planner, assignment and plan builder on a bus
    with the task service (seeded as CreateNewService would), everything known first."""
    ctx = ScenarioContext(frame=FRAME)
    bus = Bus(Clock())
    rec = Recorder(
        ctx,
        cmasi.AutomationResponse,
        cmasi.ServiceStatus,
        uxtask.TaskPlanOptions,
        uxtask.TaskAssignmentSummary,
    )
    bus.add(rec)
    for cls in (
        AutomationRequestValidatorService,
        RouteAggregatorService,
        RoutePlannerVisibilityService,
        AssignmentTreeBranchBoundService,
        PlanBuilderService,
    ):
        svc = cls(ctx)
        svc.configure()
        bus.add(svc)
    for msg in (*configs, *states, task):
        bus.publish(msg)
    bus.run_until_idle()
    svc = task_cls(ctx, task=task)
    svc.configure()
    svc.seed([*configs, *states])
    bus.add(svc)
    bus.run_until_idle()
    return bus, svc, rec


def plan_through(bus: Bus, rec: Recorder, entities, task_id: int) -> cmasi.AutomationResponse:
    """Send an AutomationRequest and run scenario time until it is answered."""
    bus.publish(cmasi.AutomationRequest(EntityList=list(entities), TaskList=[task_id]))
    bus.run_while(lambda: not rec.of(cmasi.AutomationResponse), 60_000)
    (response,) = rec.of(cmasi.AutomationResponse)
    return response
