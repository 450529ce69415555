"""RendezvousTask (uxas-tasks-extended §12): several vehicles arrive at their meeting states
together.

Options are (vehicle, rendezvous state) pairs; the composition makes the assignment pick all
NumberOfParticipants of them at once. When one vehicle is implemented, its route is stretched
(services.geometry.route_extension) so that it arrives with the latest participant; once on task,
its speed is trimmed so that the vehicles keep arriving together.

The speed trim while on task is the mixin of services.tasks.rendezvous_speed.

Differences from the original, on purpose:
- arrival times: a participant already implemented counts with its planned arrival; one whose
  start is known (PlanBuilder's projection in NeighborLocations, after its earlier tasks) has its
  own transition routed to time it exactly as it will be flown; only a participant with tasks still
  to implement before this one is estimated from the cost matrix and the summary's times;
- the detour avoids keep-out zones and stays in keep-in zones; the response's FinalTime includes
  it; the arrival point keeps its untagged terminal copy, so the task completes there;
- the one-waypoint case starts from the planned start position, not the vehicle's current one;
- rendezvous states at altitude ≤ 0 (the example's data) fly at the vehicle's nominal altitude;
- inconsistent option counts (also sizes 1 with K ≠ N) are an error, never an index past a list;
- an option wanted in two alternatives is offered twice, under two ids (the assignment needs
  distinct atoms), and options past the 64 alternatives are not offered;
- PreferSpeedOnly skips the detour only when flying at MinimumSpeed really absorbs the delay.
"""

from __future__ import annotations

import copy
import re
from dataclasses import dataclass, field

from shapely.geometry import LineString

from services.geometry import route_extension as rx
from services.messages import cmasi, route, uxtask
from services.tasks import task_geometry as geo
from services.tasks.rendezvous_composition import rendezvous_composition
from services.tasks.rendezvous_speed import RendezvousSpeed
from services.tasks.task_service import OptionPlan, TaskService, register_task
from services.tasks.zone_limits import allowed_area

PREFER_SPEED_ONLY = "PreferSpeedOnly"
MIN_EXTENSION_MS = 1000
DEFAULT_BANK_DEG = 20.0

Key = tuple[int, int, int, int, int]  # vehicle, from task/option, to task/option


@dataclass
class Meeting:
    """What one automation request's timing needs, from the messages around its planning."""

    summary: uxtask.TaskAssignmentSummary | None = None
    matrix: dict[Key, int] | None = None
    summary_time: int = 0
    state_times: dict[int, int] = field(default_factory=dict)
    poses: dict[int, tuple[cmasi.Location3D, float]] = field(default_factory=dict)
    clocks: dict[int, int] = field(default_factory=dict)  # time at the projected pose
    done: dict[int, set[tuple[int, int]]] = field(default_factory=dict)
    planned: dict[int, int] = field(default_factory=dict)  # arrivals implemented here
    probed: dict[int, int | None] = field(default_factory=dict)  # arrivals routed ahead

    def assignments(
        self, task_id: int
    ) -> list[tuple[uxtask.TaskAssignment, list[uxtask.TaskAssignment]]]:
        """This task's assignments, each with the same vehicle's assignments before it."""
        out, before = [], {}
        for a in self.summary.TaskList if self.summary else []:
            if a.TaskID == task_id:
                out.append((a, list(before.get(a.AssignedVehicle, []))))
            before.setdefault(a.AssignedVehicle, []).append(a)
        return out

    def clock(self, vid: int) -> int:
        return self.clocks.get(vid, self.state_times.get(vid, self.summary_time))


@register_task
class RendezvousTask(RendezvousSpeed, TaskService):
    """Options per vehicle and rendezvous state; detour and speed trim to arrive together."""

    TYPE_NAME = "RendezvousTask"
    TASK_TYPE = uxtask.RendezvousTask
    TAG_TRANSITION = True  # on task from the first waypoint: the whole way is timed

    def __init__(self, context=None, name: str | None = None, task=None):
        super().__init__(context, name, task)
        self.meetings: dict[int, Meeting] = {}
        self._composition = ""
        self._altitude_warned = False
        self._extension_ms = 0

    def check_task(self, task: uxtask.RendezvousTask) -> str | None:
        if not task.RendezvousStates:
            return "no RendezvousStates"
        for k, s in enumerate(task.RendezvousStates):
            if geo.missing(s.PlanningPosition):
                return f"rendezvous state {k} has no PlanningPosition"
        return None

    def start(self) -> None:
        super().start()
        self.on(uxtask.TaskAssignmentSummary, self._on_summary)
        self.on(uxtask.AssignmentCostMatrix, self._on_matrix)
        self.on(uxtask.TaskImplementationResponse, self._on_other_response)

    @property
    def prefer_speed_only(self) -> bool:
        return self.task_options.get(PREFER_SPEED_ONLY, "false").strip().lower() == "true"

    # -- options ----------------------------------------------------------------------------
    def build_options(self, configs: list[cmasi.EntityConfiguration]) -> None:
        lists = []
        for group in self.speed_groups(configs):
            for config in group:
                ids = []
                for s in self.task.RendezvousStates:
                    if s.EntityID not in (0, config.ID):
                        continue
                    where = self._meeting_point(s.PlanningPosition, config)
                    h = s.PlanningHeading
                    ids.append(self.add_option(where, h, where, h, [config.ID]).option.OptionID)
                if ids:
                    lists.append((config.ID, ids))
        self._composition, problem = rendezvous_composition(
            lists, self.task.NumberOfParticipants, self._offer_again
        )
        if problem:
            self.error(f"request {self.request.RequestID}: {problem}")
        used = {int(k) for k in re.findall(r"p(\d+)", self._composition)}
        for oid in [k for k in self.options if k not in used]:
            del self.options[oid]  # none if inconsistent; past the 64 alternatives if capped

    def _offer_again(self, option_id: int) -> int:
        o = self.options[option_id].option
        again = self.add_option(
            o.StartLocation, o.StartHeading, o.EndLocation, o.EndHeading, o.EligibleEntities
        )
        return again.option.OptionID

    def composition(self, plans: list[OptionPlan]) -> str:
        return self._composition if plans else ""

    def _meeting_point(
        self, where: cmasi.Location3D, config: cmasi.EntityConfiguration
    ) -> cmasi.Location3D:
        """The state's position; at altitude ≤ 0 (sea level in the example) the vehicle's own."""
        where = copy.deepcopy(where)
        if where.Altitude <= 0.0:
            if not self._altitude_warned:
                self._altitude_warned = True
                self.warn("rendezvous state at altitude <= 0: the vehicles' nominal altitude used")
            where.Altitude = float(config.NominalAltitude)
            where.AltitudeType = config.NominalAltitudeType
        return where

    # -- what the pipeline says about a request ----------------------------------------------
    def _meeting(self, rid: int) -> Meeting | None:
        req = self.requests.get(rid)
        if req is None or self.task_id not in req.OriginalRequest.TaskList:
            return None
        return self.meetings.setdefault(rid, Meeting())

    def _on_summary(self, msg: uxtask.TaskAssignmentSummary) -> None:
        m = self._meeting(msg.CorrespondingAutomationRequestID)
        if m is not None:
            m.summary = msg  # PlanBuilder projects every vehicle from its state at this moment
            m.summary_time = self.now_ms()
            m.state_times = {v: s.Time for v, s in sorted(self.states.items())}

    def _on_matrix(self, msg: uxtask.AssignmentCostMatrix) -> None:
        m = self._meeting(msg.CorrespondingAutomationRequestID)
        if m is not None:
            m.matrix = {
                (c.VehicleID, c.IntialTaskID, c.IntialTaskOption, c.DestinationTaskID,
                 c.DestinationTaskOption): c.TimeToGo
                for c in msg.CostMatrix
            }  # fmt: skip

    def _on_other_response(self, msg: uxtask.TaskImplementationResponse) -> None:
        """Another task implemented for a vehicle: where and when it will start its next one."""
        m = self._meeting(msg.CorrespondingAutomationRequestID)
        if m is None:
            return
        m.done.setdefault(msg.VehicleID, set()).add((msg.TaskID, msg.OptionID))
        if msg.TaskWaypoints:
            m.poses[msg.VehicleID] = (msg.FinalLocation, msg.FinalHeading)
            m.clocks[msg.VehicleID] = msg.FinalTime

    def _on_unique_response(self, msg: uxtask.UniqueAutomationResponse) -> None:
        super()._on_unique_response(msg)
        self.meetings.pop(msg.ResponseID, None)

    # -- implementation -----------------------------------------------------------------------
    def _on_implementation_request(self, req: uxtask.TaskImplementationRequest) -> None:
        m = self._meeting(req.CorrespondingAutomationRequestID)
        if m is not None:
            m.poses[req.VehicleID] = (req.StartPosition, req.StartHeading)
            m.clocks[req.VehicleID] = req.StartTime
            for p in req.NeighborLocations:
                m.poses[p.EntityID] = (p.PlanningPosition, p.PlanningHeading)
        if req.TaskID != self.task_id:
            return
        implement = super()._on_implementation_request
        probes = self._probes(m, req) if m is not None else []
        if not probes:
            implement(req)
            return
        waiting = {u for u, _, _ in probes}
        for u, plan, start in probes:
            pose, heading = m.poses[u]
            ahead = copy.copy(req)
            ahead.VehicleID, ahead.StartPosition, ahead.StartHeading = u, pose, heading

            def routed(resp: route.RoutePlanResponse, u=u, pose=pose, start=start) -> None:
                plans = [p for p in resp.RouteResponses if p.RouteCost >= 0]
                speed = self._speed(u)
                if plans and speed > 0.0:
                    travel = self._travel(pose, plans[0].Waypoints or [])
                    m.probed[u] = start + round(travel / speed * 1000.0)
                else:
                    m.probed[u] = None
                waiting.discard(u)
                if not waiting:
                    implement(req)

            leg = self.transition_leg(ahead, plan)
            self.request_routes(u, [leg], False, req.RegionID, routed)

    def _probes(self, m: Meeting, req: uxtask.TaskImplementationRequest) -> list:
        """Other participants whose transition to the rendezvous can be routed now: no task of
        theirs is left to implement before it and PlanBuilder's projection of them is known."""
        plans = self.options_by_request.get(req.CorrespondingAutomationRequestID, {})
        if req.OptionID not in plans:
            return []
        out = []
        for a, before in m.assignments(self.task_id):
            u = a.AssignedVehicle
            done = m.done.get(u, set())
            if (
                u == req.VehicleID
                or u in m.planned
                or u in m.probed
                or (a.TaskID, a.OptionID) in done
                or any((b.TaskID, b.OptionID) not in done for b in before)
                or u not in m.poses
                or a.OptionID not in plans
                or u not in self.configs
            ):
                continue
            out.append((u, plans[a.OptionID], m.clock(u)))
        return out

    def _estimate(self, m: Meeting, a: uxtask.TaskAssignment, before: list) -> int | None:
        """Arrival of a participant from the cost matrix: the end of its previous task (the
        summary's time since its last implemented one) plus the travel time from there."""
        u = a.AssignedVehicle
        prev = before[-1] if before else None
        key = (u, prev.TaskID if prev else 0, prev.OptionID if prev else 0, a.TaskID, a.OptionID)
        ttg = m.matrix.get(key) if m.matrix else None
        if ttg is None or ttg < 0:
            return None
        done = m.done.get(u, set())
        last = next((b for b in reversed(before) if (b.TaskID, b.OptionID) in done), None)
        elapsed = (prev.TimeTaskCompleted if prev else 0) - (last.TimeTaskCompleted if last else 0)
        return m.clock(u) + elapsed + ttg

    def _arrivals(self, m: Meeting, own: int) -> list[int]:
        out = []
        for a, before in m.assignments(self.task_id):
            u = a.AssignedVehicle
            if u == own:
                continue
            t = m.planned.get(u, m.probed.get(u))
            t = self._estimate(m, a, before) if t is None else t
            if t is not None:
                out.append(t)
        return out

    def _speed(self, vid: int) -> float:
        """Nominal speed of the vehicle's configuration, else its ground speed."""
        config, state = self.configs.get(vid), self.states.get(vid)
        if config is not None and config.NominalSpeed > 0.0:
            return float(config.NominalSpeed)
        return float(state.Groundspeed) if state is not None else 0.0

    def _travel(self, start: cmasi.Location3D, waypoints: list[cmasi.Waypoint]) -> float:
        pts = [self.context.frame.to_ne(p.Latitude, p.Longitude) for p in [start, *waypoints]]
        return rx.polyline_length(pts)

    def on_task_time(self, plan: OptionPlan, leg_costs: list[int]) -> int:
        return super().on_task_time(plan, leg_costs) + self._extension_ms

    def adjust_waypoints(
        self,
        waypoints: list[cmasi.Waypoint],
        plan: OptionPlan,
        req: uxtask.TaskImplementationRequest,
    ) -> None:
        """§12 steps 1–5: fly at the meeting altitude, then stretch the way to arrive with the
        latest participant."""
        self._extension_ms = 0
        end, speed = plan.option.EndLocation, self._speed(req.VehicleID)
        if not waypoints:
            waypoints.append(
                cmasi.Waypoint(
                    Latitude=end.Latitude,
                    Longitude=end.Longitude,
                    Number=req.StartingWaypointID,
                    AssociatedTasks=[self.task_id],
                )
            )
        for wp in waypoints:
            if speed > 0.0:
                wp.Speed, wp.SpeedType = speed, cmasi.SpeedType.Airspeed
            wp.Altitude, wp.AltitudeType = end.Altitude, end.AltitudeType
        if len(waypoints) == 1:
            first = copy.deepcopy(waypoints[0])
            first.Latitude = req.StartPosition.Latitude
            first.Longitude = req.StartPosition.Longitude
            first.VehicleActionList = []
            waypoints[0].Number = first.Number + 1
            first.NextWaypoint = waypoints[0].Number
            waypoints.insert(0, first)
        m = self._meeting(req.CorrespondingAutomationRequestID)
        if m is None or m.summary is None or m.matrix is None or speed <= 0.0:
            self.warn(
                f"vehicle {req.VehicleID}: no assignment summary, cost matrix or speed for "
                f"request {req.CorrespondingAutomationRequestID}; arrival not synchronised"
            )
            return
        travel = self._travel(req.StartPosition, waypoints)
        own = req.StartTime + round(travel / speed * 1000.0)
        m.planned[req.VehicleID] = own
        m.done.setdefault(req.VehicleID, set()).add((self.task_id, req.OptionID))
        latest = max(self._arrivals(m, req.VehicleID), default=own)
        extend = latest - own
        if extend <= MIN_EXTENSION_MS or self._slowing_suffices(req.VehicleID, travel, extend):
            return
        config = self.configs.get(req.VehicleID)
        bank = DEFAULT_BANK_DEG
        if isinstance(config, cmasi.AirVehicleConfiguration):
            bank = config.NominalFlightProfile.MaxBankAngle
        result = rx.extend_waypoints(
            waypoints,
            self.context.frame,
            extend / 1000.0 * speed,
            rx.turn_radius(speed, bank),
            self._fits(req.RegionID),
        )
        if result is None:
            self.warn(f"vehicle {req.VehicleID}: no room for a {extend} ms detour")
            return
        waypoints[:] = result[0]
        self._extension_ms = round(result[1].added_m / speed * 1000.0)
        m.planned[req.VehicleID] = own + self._extension_ms

    def _slowing_suffices(self, vid: int, travel: float, extend_ms: int) -> bool:
        """PreferSpeedOnly: no detour when flying the way at MinimumSpeed absorbs the delay.
        (The original compares extend·Δv with the travel, a time against travel/Δv.)"""
        config = self.configs.get(vid)
        if not self.prefer_speed_only or not isinstance(config, cmasi.AirVehicleConfiguration):
            return False
        v0, lo = self._speed(vid), config.MinimumSpeed
        if lo < 1e-4 or lo >= v0:
            return False
        return travel * (1.0 / lo - 1.0 / v0) * 1000.0 >= extend_ms

    def _fits(self, region: int):
        allowed = allowed_area(self, region)
        if allowed is None:
            return None
        return lambda pts: allowed.covers(LineString([(e, n) for n, e in pts]))
