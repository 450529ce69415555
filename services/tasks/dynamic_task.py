"""DynamicTaskServiceBase (uxas-tasks-extended §1.3): tasks whose point moves — Watch, Escort,
CommRelay.

A subclass only says where its target is for a vehicle (``target``). This base turns that into
one option per vehicle at the target, a first plan that ends holding there on task, and, while a
vehicle is on task, fresh MissionCommands towards the target whenever it has moved far enough.

Differences from the original, on purpose:
- MoveOut uses the keep-out zones of the request's OperatingRegion (the original: region 0 only),
  and a target outside the region's keep-in zones is pulled inside them;
- a vehicle without a state or a target gets no option (the original crashes);
- the first plan's last tagged waypoint carries an endless loiter at the target, so the vehicle
  holds there on task instead of flying on to the untagged copy and "completing" the task;
- the re-plan throttle runs on the scenario clock, per vehicle, and starts from the target the
  plan already flies to (the original: wall clock, and a first re-plan to the same target);
- re-plan routes are asked for in the assigning request's region, and their waypoints are
  numbered 1..n (the planner leaves them at 0);
- the service keeps the vehicle's plan in step with the missions it publishes, so a re-plan
  neither restarts (second TaskActive) nor ends (TaskComplete) the task.
"""

from __future__ import annotations

import abc
import copy
import math

from shapely.geometry import Point
from shapely.ops import nearest_points, unary_union

from services.geometry.move_out import keep_out_polygons, move_out, r25
from services.geometry.zones import ZoneError, zone_polygon
from services.messages import cmasi, impact, route, uxtask, vehicles
from services.tasks.holding import endless_loiter
from services.tasks.payloads import gimbal_ids
from services.tasks.task_service import OptionPlan, TaskService

OPTION_DEFAULTS = {
    "Throttle_ms": 3000.0,
    "LeadDistance_m": 50.0,
    "TargetMovementRecalculateThreshold_m": 400.0,
}
RING_FACTOR = 1.5  # MoveOut ring and offset, in loiter radii


class DynamicTaskService(TaskService):
    """Base of the tasks that follow a moving target and re-plan while on task."""

    TAG_TRANSITION = True  # the vehicle is on task from its first waypoint

    def __init__(self, context=None, name: str | None = None, task: cmasi.Task | None = None):
        super().__init__(context, name, task)
        self.replans = 0
        self.throttle_ms = OPTION_DEFAULTS["Throttle_ms"]
        self.lead_m = OPTION_DEFAULTS["LeadDistance_m"]
        self.threshold_m = OPTION_DEFAULTS["TargetMovementRecalculateThreshold_m"]
        self.targets: dict[int, cmasi.Location3D] = {}  # where each vehicle was last sent
        self.vehicle_regions: dict[int, int] = {}  # region of the request that assigned it
        self._flight: dict[int, tuple[float, float, cmasi.AltitudeType]] = {}
        self._last_replan_ms: dict[int, int] = {}
        self._replan_token: dict[int, int] = {}
        self._dynamic_last: dict[int, int] = {}  # last waypoint of the mission we sent

    # -- what a dynamic task provides ------------------------------------------------------------
    @abc.abstractmethod
    def target(self, state: cmasi.EntityState) -> cmasi.Location3D | None:
        """Where the vehicle with this state should be now, or None if not known."""

    def non_participants(self) -> set[int]:
        """Entities the task is about, which therefore never do it themselves."""
        return set()

    def capable(self, config: cmasi.EntityConfiguration) -> bool:
        if isinstance(config, impact.RadioTowerConfiguration):
            return False  # towers do not move
        return config.ID not in self.non_participants()

    # -- life cycle -------------------------------------------------------------------------------
    def start(self) -> None:
        super().start()
        self.throttle_ms = self._option("Throttle_ms")
        self.lead_m = self._option("LeadDistance_m")
        self.threshold_m = self._option("TargetMovementRecalculateThreshold_m")

    def _option(self, name: str) -> float:
        default = OPTION_DEFAULTS[name]
        raw = self.task_options.get(name)
        if raw is None:
            return default
        try:
            value = float(raw)
        except ValueError:
            value = math.nan
        if not math.isfinite(value) or value < 0.0:
            self.warn(f"TaskOption {name}='{raw}' is not a non-negative number; using {default:g}")
            return default
        return value

    # -- options ----------------------------------------------------------------------------------
    def build_options(self, configs: list[cmasi.EntityConfiguration]) -> None:
        """One option per vehicle with a state and a target, ids from 1, Start = End = target."""
        region = self.request_region()
        option_id = 1
        for group in self.speed_groups(configs):
            for config in group:
                state = self.states.get(config.ID)
                if state is None:
                    self.warn(f"vehicle {config.ID} has no EntityState yet; no option for it")
                    continue
                where = self.target(state)
                if where is None:
                    self.warn(f"no target known for vehicle {config.ID}; no option for it")
                    continue
                where = self.keep_clear(where, config, region)
                self.add_option(
                    where, 0.0, copy.deepcopy(where), 0.0, [config.ID], option_id=option_id
                )
                option_id += 1

    def keep_clear(
        self, where: cmasi.Location3D, config: cmasi.EntityConfiguration, region_id: int
    ) -> cmasi.Location3D:
        """An aircraft's target moved out of the region's keep-out zones by 1.5 loiter radii, and
        pulled that far inside its keep-in zones if it lies outside them (region 0: unchanged)."""
        region = self.regions.get(region_id) if region_id else None
        if region is None or not isinstance(config, cmasi.AirVehicleConfiguration):
            return where
        frame = self.context.frame
        ring = RING_FACTOR * r25(config.NominalSpeed)
        keep_out = [self.zones[z] for z in sorted(set(region.KeepOutAreas)) if z in self.zones]
        outs = keep_out_polygons(keep_out, frame)
        moved = move_out(where, outs, ring, ring, frame)
        keep_in = []
        for zid in sorted(set(region.KeepInAreas)):
            zone = self.zones.get(zid)
            if isinstance(zone, cmasi.KeepInZone):
                try:
                    keep_in.append(zone_polygon(zone, frame))
                except ZoneError:
                    continue  # the validator and the planner report unusable zones
        if not keep_in:
            return moved
        north, east = frame.to_ne(moved.Latitude, moved.Longitude)
        here = Point(east, north)
        area = unary_union(keep_in)
        if area.covers(here):
            return moved
        inner = area.buffer(-ring)
        blocked = unary_union([poly.buffer(ring) for _, poly in outs]) if outs else None
        candidates = [inner.difference(blocked) if blocked is not None else inner, inner, area]
        room = next(c for c in candidates if not c.is_empty)
        q = nearest_points(room, here)[0]
        lat, lon = frame.to_latlon(q.y, q.x)
        return cmasi.Location3D(
            Latitude=lat, Longitude=lon, Altitude=moved.Altitude, AltitudeType=moved.AltitudeType
        )

    # -- first plan -------------------------------------------------------------------------------
    def adjust_waypoints(
        self,
        waypoints: list[cmasi.Waypoint],
        plan: OptionPlan,
        req: uxtask.TaskImplementationRequest,
    ) -> None:
        """The arrival waypoint holds the vehicle at the target, on task, for good."""
        config = self.configs.get(req.VehicleID)
        if not waypoints or config is None:
            return
        last = waypoints[-1]
        where = copy.deepcopy(plan.option.EndLocation)
        where.Altitude, where.AltitudeType = last.Altitude, last.AltitudeType
        last.VehicleActionList.append(endless_loiter(config, where, self.task_id))
        if self.task_id not in last.AssociatedTasks:
            last.AssociatedTasks.append(self.task_id)

    # -- plans ------------------------------------------------------------------------------------
    def _on_unique_response(self, msg: uxtask.UniqueAutomationResponse) -> None:
        """Remember each vehicle's speed and altitude (any response); for a plan that assigns a
        vehicle here, also the region it was planned in and the target it flies to."""
        missions = msg.OriginalResponse.MissionCommandList
        for mission in missions:
            if mission.WaypointList:
                last = mission.WaypointList[-1]
                pair = (float(last.Speed), float(last.Altitude), last.AltitudeType)
                self._flight[mission.VehicleID] = pair
        super()._on_unique_response(msg)
        req = self.requests.get(msg.ResponseID)
        if req is None or req.SandBoxRequest:
            return
        for mission in missions:
            vid = mission.VehicleID
            self._last_replan_ms.pop(vid, None)
            self._dynamic_last.pop(vid, None)
            self._replan_token[vid] = self._replan_token.get(vid, 0) + 1  # drop answers in flight
            planned = self._planned_target(mission)
            if vid in self.assigned and planned is not None:
                self.targets[vid] = planned
                self.vehicle_regions[vid] = req.OriginalRequest.OperatingRegion
            else:
                self.targets.pop(vid, None)
                self.vehicle_regions.pop(vid, None)

    def _planned_target(self, mission: cmasi.MissionCommand) -> cmasi.Location3D | None:
        tagged = [wp for wp in mission.WaypointList if self.task_id in wp.AssociatedTasks]
        if not tagged:
            return None
        for action in tagged[-1].VehicleActionList:
            if isinstance(action, cmasi.LoiterAction):
                return action.Location
        wp = tagged[-1]
        return cmasi.Location3D(
            Latitude=wp.Latitude,
            Longitude=wp.Longitude,
            Altitude=wp.Altitude,
            AltitudeType=wp.AltitudeType,
        )

    def flight_pair(self, vehicle_id: int) -> tuple[float, float, cmasi.AltitudeType]:
        """(Speed, Altitude, AltitudeType) the vehicle flies: from its last plan, else nominal."""
        config = self.configs.get(vehicle_id)
        nominal = (
            (float(config.NominalSpeed), float(config.NominalAltitude), config.NominalAltitudeType)
            if config is not None
            else (0.0, 0.0, cmasi.AltitudeType.MSL)
        )
        speed, altitude, kind = self._flight.get(vehicle_id, nominal)
        return (
            speed if speed > 0.0 else nominal[0],
            altitude if altitude > 0.0 else nominal[1],
            kind if altitude > 0.0 else nominal[2],
        )

    # -- re-planning ------------------------------------------------------------------------------
    def while_active(self, state: cmasi.EntityState, first: bool) -> None:
        """Throttled on the scenario clock: the first state only starts the clock."""
        vid = state.ID
        now = self.now_ms()
        last = self._last_replan_ms.get(vid)
        if last is None:
            self._last_replan_ms[vid] = now
            return
        if now - last < self.throttle_ms:
            return
        self._last_replan_ms[vid] = now
        self.replan(state)

    def replan(self, state: cmasi.EntityState) -> None:
        """Ask for a route to the target if it moved ≥ threshold and the vehicle is that far."""
        vid = state.ID
        if isinstance(state, vehicles.GroundVehicleState) and vid in self._dynamic_last:
            if state.CurrentWaypoint != self._dynamic_last[vid]:
                return  # ground vehicles finish the leg they were sent on first
        where = self.target(state)
        if where is None:
            return
        config = self.configs.get(vid)
        region = self.vehicle_regions.get(vid, 0)
        if config is not None:
            where = self.keep_clear(where, config, region)
        known = self.targets.get(vid)
        if known is not None and self._metres(known, where) < self.threshold_m:
            return
        self.targets[vid] = where
        if self._metres(state.Location, where) < self.threshold_m:
            return
        _, altitude, kind = self.flight_pair(vid)
        end = cmasi.Location3D(
            Latitude=where.Latitude, Longitude=where.Longitude, Altitude=altitude, AltitudeType=kind
        )
        leg = route.RouteConstraints(
            RouteID=1,
            StartLocation=self._lead_point(state.Location, where),
            StartHeading=float(state.Heading),
            UseStartHeading=False,
            EndLocation=end,
            EndHeading=0.0,
            UseEndHeading=False,
        )
        token = self._replan_token.get(vid, 0) + 1
        self._replan_token[vid] = token
        self.request_routes(
            vid, [leg], False, region, lambda resp: self._on_replan_route(vid, token, where, resp)
        )

    def _lead_point(self, here: cmasi.Location3D, where: cmasi.Location3D) -> cmasi.Location3D:
        """The vehicle's position moved LeadDistance_m towards the target (its altitude kept)."""
        frame = self.context.frame
        n0, e0 = frame.to_ne(here.Latitude, here.Longitude)
        n1, e1 = frame.to_ne(where.Latitude, where.Longitude)
        d = math.hypot(n1 - n0, e1 - e0)
        k = min(self.lead_m, d) / d if d > 0.0 else 0.0
        lat, lon = frame.to_latlon(n0 + k * (n1 - n0), e0 + k * (e1 - e0))
        return cmasi.Location3D(
            Latitude=lat, Longitude=lon, Altitude=here.Altitude, AltitudeType=here.AltitudeType
        )

    def _metres(self, a: cmasi.Location3D, b: cmasi.Location3D) -> float:
        frame = self.context.frame
        return math.dist(frame.to_ne(a.Latitude, a.Longitude), frame.to_ne(b.Latitude, b.Longitude))

    def _on_replan_route(
        self, vid: int, token: int, where: cmasi.Location3D, resp: route.RoutePlanResponse
    ) -> None:
        if self._replan_token.get(vid) != token or vid not in self.active:
            return  # superseded by a later re-plan or a new plan, or no longer on task
        plan = next((p for p in resp.RouteResponses if p.RouteID == 1), None)
        if plan is None or plan.RouteCost < 0 or not plan.Waypoints:
            self.warn(f"vehicle {vid}: no route to the moved target; keeping its mission")
            return
        mission = self.dynamic_mission(vid, where, plan.Waypoints)
        # our own broadcast does not come back to us, but its re-served segments do: make them
        # segments of the plan we know, so the vehicle stays assigned and active
        self._plans[vid] = self._tags(mission)
        self._remember_mission(mission)
        self._dynamic_last[vid] = mission.WaypointList[-1].Number
        self.replans += 1
        self.publish(mission)

    def dynamic_mission(
        self, vid: int, where: cmasi.Location3D, route_waypoints: list[cmasi.Waypoint]
    ) -> cmasi.MissionCommand:
        """The re-planned route as a MissionCommand: numbered 1..n, all on task, staring at the
        target from the first waypoint and holding there at the last."""
        speed, altitude, kind = self.flight_pair(vid)
        waypoints = []
        for number, src in enumerate(route_waypoints, start=1):
            wp = copy.deepcopy(src)
            wp.Number, wp.NextWaypoint = number, number + 1
            wp.Speed, wp.Altitude, wp.AltitudeType = speed, altitude, kind
            if self.task_id not in wp.AssociatedTasks:
                wp.AssociatedTasks.append(self.task_id)
            waypoints.append(wp)
        waypoints[-1].NextWaypoint = waypoints[-1].Number
        config = self.configs.get(vid)
        if config is not None:
            for payload in gimbal_ids(config):
                waypoints[0].VehicleActionList.append(
                    cmasi.GimbalStareAction(
                        PayloadID=payload,
                        Starepoint=copy.deepcopy(where),
                        Duration=-1,
                        AssociatedTaskList=[self.task_id],
                    )
                )
            hold = cmasi.Location3D(
                Latitude=where.Latitude,
                Longitude=where.Longitude,
                Altitude=altitude,
                AltitudeType=kind,
            )
            waypoints[-1].VehicleActionList.append(endless_loiter(config, hold, self.task_id))
        return cmasi.MissionCommand(
            CommandID=next(self._command_ids),
            VehicleID=vid,
            WaypointList=waypoints,
            FirstWaypoint=waypoints[0].Number,
            Status=cmasi.CommandStatusType.Approved,
        )
