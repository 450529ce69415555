"""The generic task (TaskServiceBase, §2.4): the nine-state machine every task type shares.

A task type only says which vehicles can do it, how its options look and what its on-task route
is; this base does the rest: eligibility, sensor-footprint and route round trips, TaskPlanOptions,
TaskImplementationResponse (§6.7) and Active/Completed from EntityState.
"""

from __future__ import annotations

import abc
import itertools
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import ClassVar

from services.geometry.finite import non_finite
from services.messages import (
    LmcpError,
    LmcpObject,
    cmasi,
    impact,
    read_element,
    route,
    uxtask,
    vehicles,
)
from services.service import SERVICE_TYPES, ConfigError, Service
from services.tasks.implementing import TaskImplementing
from services.tasks.progress import TaskProgress
from services.tasks.states import TaskState

Error = cmasi.ServiceStatusType.Error
Warning_ = cmasi.ServiceStatusType.Warning
AIR_PLANNER = "AircraftPathPlanner"
GROUND_PLANNER = "GroundPathPlanner"
FIRST_OPTION_ID = 10


@dataclass
class OptionPlan:
    """One option and what implementing it needs: on-task legs for the route planner."""

    option: uxtask.TaskOption
    legs: list[route.RouteConstraints] = field(default_factory=list)
    group: object = None  # options of one group are alternatives inside a nested ``+( )``
    pending: bool = False  # waiting for its cost-only route answer
    extra: dict = field(default_factory=dict)


def register_task(cls: type[TaskService]) -> type[TaskService]:
    """Register a task service by its UxAS name and by the LMCP task type it implements, the name
    the TaskManager puts in CreateNewService."""
    SERVICE_TYPES[cls.TYPE_NAME] = cls
    SERVICE_TYPES[cls.TASK_TYPE.LMCP_FULL_NAME] = cls
    return cls


class TaskService(TaskProgress, TaskImplementing, Service, abc.ABC):
    """Base of every task service; subclasses set TASK_TYPE and implement ``build_options``."""

    TASK_TYPE: ClassVar[type[cmasi.Task]] = cmasi.Task
    TAG_TRANSITION: ClassVar[bool] = False  # PointSearch tags its transition route too

    def __init__(self, context=None, name: str | None = None, task: cmasi.Task | None = None):
        super().__init__(context, name)
        self.task: cmasi.Task | None = task
        self.task_options: dict[str, str] = {}
        self.state = TaskState.Init
        self.transitions: list[tuple[int, TaskState]] = []
        self.configs: dict[int, cmasi.EntityConfiguration] = {}
        self.states: dict[int, cmasi.EntityState] = {}
        self.missions: dict[int, cmasi.MissionCommand] = {}
        self.zones: dict[int, cmasi.AbstractZone] = {}
        self.regions: dict[int, cmasi.OperatingRegion] = {}
        self.areas: dict[int, impact.AreaOfInterest] = {}  # bundled at creation (§1.1 extended)
        self.lines: dict[int, impact.LineOfInterest] = {}
        self.points: dict[int, impact.PointOfInterest] = {}
        self.requests: dict[int, uxtask.UniqueAutomationRequest] = {}
        self.request: uxtask.UniqueAutomationRequest | None = None
        self.options: dict[int, OptionPlan] = {}
        self.options_by_request: dict[int, dict[int, OptionPlan]] = {}
        self.assigned: set[int] = set()
        self.active: set[int] = set()
        self.current_waypoint: dict[int, int] = {}
        self._plans: dict[int, dict[int, bool]] = {}
        self._route_waits: dict[int, Callable[[route.RoutePlanResponse], None]] = {}
        self._footprint_wait: Callable[[uxtask.SensorFootprintResponse], None] | None = None
        self._ids = itertools.count(1)
        self._command_ids = itertools.count(1)

    # -- life cycle ---------------------------------------------------------------------------
    def configure(self, element: ET.Element | None = None, **attrs: str) -> None:
        """Read the task from the ``TaskRequest`` child and options from ``TaskOptions``."""
        super().configure(element, **attrs)
        if element is not None:
            req = element.find("TaskRequest")
            if req is None or len(req) == 0:
                raise ConfigError(f"{self.TYPE_NAME}: no TaskRequest element")
            try:
                task = read_element(req[0], name="TaskRequest")
            except LmcpError as exc:
                raise ConfigError(f"{self.TYPE_NAME}: {exc}") from None
            self.task = task
            opts = element.find("TaskOptions")
            for child in opts if opts is not None else ():
                self.task_options[child.tag] = (child.text or "").strip()
        if not isinstance(self.task, self.TASK_TYPE):
            got = type(self.task).__name__ if self.task is not None else "nothing"
            raise ConfigError(f"{self.TYPE_NAME}: expected a {self.TASK_TYPE.__name__}, got {got}")
        bad = non_finite(self.task)
        problem = f"{bad} is not a finite number" if bad else self.check_task(self.task)
        if problem:
            raise ConfigError(f"{self.TASK_TYPE.__name__} {self.task.TaskID}: {problem}")
        if self.name == self.TYPE_NAME:
            self.name = f"{self.TYPE_NAME}[{self.task.TaskID}]"

    def seed(self, objects: list[LmcpObject]) -> None:
        """Take the objects bundled in CreateNewService as if they had arrived as messages."""
        handlers = self._seed_handlers()
        for obj in objects:
            for cls in type(obj).__mro__:
                handler = handlers.get(cls)
                if handler is not None:
                    handler(obj)
                    break

    def _seed_handlers(self) -> dict[type, Callable]:
        return {
            cmasi.EntityConfiguration: self._on_config,
            cmasi.EntityState: self._remember_state,
            cmasi.MissionCommand: self._on_mission,
            cmasi.AbstractZone: self._on_zone,
            cmasi.OperatingRegion: self._on_region,
            impact.AreaOfInterest: lambda m: self.areas.__setitem__(m.AreaID, m),
            impact.LineOfInterest: lambda m: self.lines.__setitem__(m.LineID, m),
            impact.PointOfInterest: lambda m: self.points.__setitem__(m.PointID, m),
        }

    def start(self) -> None:
        self.on(cmasi.EntityConfiguration, self._on_config)
        self.on(cmasi.EntityState, self._on_state)
        self.on(cmasi.AbstractZone, self._on_zone)
        self.on(cmasi.OperatingRegion, self._on_region)
        self.on(uxtask.UniqueAutomationRequest, self._on_request)
        self.on(uxtask.UniqueAutomationResponse, self._on_unique_response)
        self.on(uxtask.TaskImplementationRequest, self._on_implementation_request)
        self.on(uxtask.SensorFootprintResponse, self._on_footprints)
        self.on(route.RoutePlanResponse, self._on_route_plan)
        self.on(cmasi.MissionCommand, self._on_mission)
        self.on(cmasi.AutomationResponse, self._on_automation_response)
        self.publish(uxtask.TaskInitialized(TaskID=self.task_id))
        self._go(TaskState.Idle)

    @property
    def task_id(self) -> int:
        return self.task.TaskID

    def _go(self, state: TaskState) -> None:
        self.state = state
        self.transitions.append((self.now_ms() if self.bus else 0, state))

    def error(self, text: str) -> None:
        self.status(Error, f"{self.TASK_TYPE.__name__}[{self.task_id}]", text)

    def warn(self, text: str) -> None:
        self.status(Warning_, f"{self.TASK_TYPE.__name__}[{self.task_id}]", text)

    # -- what a task type provides --------------------------------------------------------------
    def check_task(self, task: cmasi.Task) -> str | None:
        """Why the task cannot be planned (missing geometry…), or None if it can."""
        return None

    def capable(self, config: cmasi.EntityConfiguration) -> bool:
        """Whether a vehicle has what the task needs (e.g. a camera); all vehicles by default."""
        return True

    @abc.abstractmethod
    def build_options(self, vehicles_: list[cmasi.EntityConfiguration]) -> None:
        """Add options with :meth:`add_option` (and footprint/route round trips if needed)."""

    def transition_leg(
        self, req: uxtask.TaskImplementationRequest, plan: OptionPlan
    ) -> route.RouteConstraints:
        """Route 1: from the vehicle's start pose to the option's start pose."""
        opt = plan.option
        return route.RouteConstraints(
            RouteID=1,
            StartLocation=req.StartPosition,
            StartHeading=req.StartHeading,
            UseStartHeading=True,
            EndLocation=opt.StartLocation,
            EndHeading=opt.StartHeading,
            UseEndHeading=True,
        )

    def adjust_waypoints(
        self,
        waypoints: list[cmasi.Waypoint],
        plan: OptionPlan,
        req: uxtask.TaskImplementationRequest,
    ) -> None:
        """Task hook on the assembled waypoints before the terminal copy (Loiter, MustFly)."""

    def on_task_time(self, plan: OptionPlan, leg_costs: list[int]) -> int:
        """Time spent on task once there: the on-task legs if any, else the option's cost."""
        return sum(leg_costs) if plan.legs else plan.option.Cost

    def while_active(self, state: cmasi.EntityState, first: bool) -> None:
        """Hook for each EntityState of a vehicle on this task (payload commands)."""

    # -- stores ---------------------------------------------------------------------------------
    def _on_config(self, msg: cmasi.EntityConfiguration) -> None:
        self.configs[msg.ID] = msg

    def _remember_state(self, msg: cmasi.EntityState) -> None:
        self.states[msg.ID] = msg

    def _on_zone(self, msg: cmasi.AbstractZone) -> None:
        self.zones[msg.ZoneID] = msg

    def _on_region(self, msg: cmasi.OperatingRegion) -> None:
        self.regions[msg.ID] = msg

    def _remember_mission(self, msg: cmasi.MissionCommand) -> None:
        self.missions[msg.VehicleID] = msg

    # -- options --------------------------------------------------------------------------------
    def eligible_ids(self) -> list[int]:
        """Task EligibleEntities ∩ request EntityList ∩ capable known vehicles, sorted."""
        wanted = list(self.request.OriginalRequest.EntityList) if self.request else []
        for vid in wanted:
            if vid not in self.configs:
                self.error(
                    f"vehicle {vid} of request {self.request.RequestID} has no "
                    "EntityConfiguration; not considered"
                )
        pool = sorted(set(wanted)) if wanted else sorted(self.configs)
        allowed = set(self.task.EligibleEntities)
        return [
            v
            for v in pool
            if v in self.configs and (not allowed or v in allowed) and self.capable(self.configs[v])
        ]

    @staticmethod
    def speed_groups(
        configs: list[cmasi.EntityConfiguration],
    ) -> list[list[cmasi.EntityConfiguration]]:
        """Vehicles grouped by (speed to 0.1 m/s, altitude to 1 m), in order of first member."""
        out: dict[tuple[float, float], list[cmasi.EntityConfiguration]] = {}
        for c in configs:
            key = (round(c.NominalSpeed, 1), round(c.NominalAltitude))
            out.setdefault(key, []).append(c)
        return list(out.values())

    def add_option(
        self,
        start: cmasi.Location3D,
        start_heading: float,
        end: cmasi.Location3D,
        end_heading: float,
        eligible: list[int],
        cost_ms: int = 0,
        legs: list[route.RouteConstraints] | None = None,
        group: object = None,
        option_id: int | None = None,
    ) -> OptionPlan:
        """Add an option; its id is the next from 10 unless the task type numbers its own."""
        oid = FIRST_OPTION_ID + len(self.options) if option_id is None else int(option_id)
        option = uxtask.TaskOption(
            TaskID=self.task_id,
            OptionID=oid,
            EligibleEntities=list(eligible),
            Cost=int(cost_ms),
            StartLocation=start,
            StartHeading=float(start_heading),
            EndLocation=end,
            EndHeading=float(end_heading),
        )
        plan = OptionPlan(option, list(legs or []), group)
        self.options[oid] = plan
        return plan

    def _on_request(self, msg: uxtask.UniqueAutomationRequest) -> None:
        self.requests[msg.RequestID] = msg
        if self.task_id not in msg.OriginalRequest.TaskList:
            return
        self.request = msg
        self.options = {}
        self.options_by_request[msg.RequestID] = self.options
        self._footprint_wait = None
        ids = self.eligible_ids()
        if not ids:
            self.error(f"no eligible vehicle for request {msg.RequestID}")
        else:
            self.build_options([self.configs[v] for v in ids])
        self.maybe_publish_options()

    def request_option_costs(self, plan: OptionPlan, vehicle_id: int) -> None:
        """Cost the option's on-task legs with a cost-only RoutePlanRequest (OptionRoutes)."""
        plan.pending = True
        self._go(TaskState.OptionRoutes)
        options = self.options

        def done(resp: route.RoutePlanResponse) -> None:
            if options is not self.options:
                return  # answer to a request since superseded
            plan.pending = False
            costs = [p.RouteCost for p in resp.RouteResponses]
            if len(costs) != len(plan.legs) or any(c < 0 for c in costs):
                self.warn(f"option {plan.option.OptionID}: no route for its on-task legs; dropped")
                del self.options[plan.option.OptionID]
            else:
                plan.option.Cost = sum(costs)
            self.maybe_publish_options()

        self.request_routes(vehicle_id, plan.legs, True, self.request_region(), done)

    def request_region(self) -> int:
        return self.request.OriginalRequest.OperatingRegion if self.request else 0

    def request_footprints(
        self,
        footprints: list[uxtask.FootprintRequest],
        done: Callable[[uxtask.SensorFootprintResponse], None],
    ) -> None:
        """Ask the SensorManager for footprints (SensorRequest); RequestID is the TaskID."""
        self._go(TaskState.SensorRequest)
        self._footprint_wait = done
        self.publish(uxtask.SensorFootprintRequests(RequestID=self.task_id, Footprints=footprints))

    def _on_footprints(self, msg: uxtask.SensorFootprintResponse) -> None:
        if msg.ResponseID != self.task_id or self._footprint_wait is None:
            return
        done, self._footprint_wait = self._footprint_wait, None
        done(msg)
        self.maybe_publish_options()

    def composition(self, plans: list[OptionPlan]) -> str:
        """``+(p10 p11 …)``; options sharing a group become a nested ``+( )`` each."""
        if not plans:
            return ""
        keys = list(dict.fromkeys(p.group for p in plans))
        if len(keys) <= 1:
            return "+(" + " ".join(f"p{p.option.OptionID}" for p in plans) + ")"
        parts = []
        for k in keys:
            ids = [f"p{p.option.OptionID}" for p in plans if p.group == k]
            parts.append(ids[0] if len(ids) == 1 else "+(" + " ".join(ids) + ")")
        return "+(" + " ".join(parts) + ")"

    def maybe_publish_options(self) -> None:
        """Publish TaskPlanOptions once no footprint or route answer is outstanding."""
        if self.request is None or self._footprint_wait is not None:
            return
        if any(p.pending for p in self.options.values()):
            return
        plans = [self.options[k] for k in sorted(self.options)]
        self.publish(
            uxtask.TaskPlanOptions(
                CorrespondingAutomationRequestID=self.request.RequestID,
                TaskID=self.task_id,
                Composition=self.composition(plans),
                Options=[p.option for p in plans],
            )
        )
        self._go(TaskState.OptionsPublished)
        self.request = None

    # -- routes ---------------------------------------------------------------------------------
    def request_routes(
        self,
        vehicle_id: int,
        legs: list[route.RouteConstraints],
        cost_only: bool,
        region: int,
        done: Callable[[route.RoutePlanResponse], None],
    ) -> None:
        """One RoutePlanRequest to the vehicle's planner group; ``done`` gets the answer."""
        rid = next(self._ids)
        self._route_waits[rid] = done
        config = self.configs.get(vehicle_id)
        ground = isinstance(config, vehicles.GroundVehicleConfiguration)
        self.send(
            route.RoutePlanRequest(
                RequestID=rid,
                AssociatedTaskID=self.task_id,
                VehicleID=vehicle_id,
                OperatingRegion=region,
                RouteRequests=legs,
                IsCostOnlyRequest=cost_only,
            ),
            GROUND_PLANNER if ground else AIR_PLANNER,
        )

    def _on_route_plan(self, msg: route.RoutePlanResponse) -> None:
        done = self._route_waits.pop(msg.ResponseID, None)
        if done is not None and msg.AssociatedTaskID == self.task_id:
            done(msg)
