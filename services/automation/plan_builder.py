"""PlanBuilderService: turns an assignment into one MissionCommand per vehicle (spec §7).

It asks each assigned task, in assignment order, for its final waypoints starting where the
vehicle's previous task ended, and chains the answers into numbered, linked waypoint lists.
Fixes over the original: speed/altitude overrides apply to every task of a vehicle (not only its
first); an end-of-mission loiter is added to every vehicle's mission; a request that cannot be
built is answered at once with an error response instead of being left to time out.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

from services.messages import cmasi, impact, uxtask, vehicles
from services.service import Service, register


@dataclass
class Projection:
    """Where a vehicle will be when its plan so far is flown."""

    location: cmasi.Location3D
    heading: float
    time_ms: int
    last_waypoint: int = 0


@dataclass
class Build:
    request: uxtask.UniqueAutomationRequest
    summary: uxtask.TaskAssignmentSummary
    projections: dict[int, Projection]
    queue: deque[uxtask.TaskAssignment]
    missions: dict[int, cmasi.MissionCommand] = field(default_factory=dict)
    errors: list[cmasi.KeyValuePair] = field(default_factory=list)
    outstanding: int | None = None


@register
class PlanBuilderService(Service):
    TYPE_NAME = "PlanBuilderService"

    def configure(self, element=None, **attrs) -> None:
        super().configure(element, **attrs)
        self.lead_m = float(self.param("AssignmentStartPointLead_m", 50.0, float))
        self.add_loiter = bool(self.param("AddLoiterToEndOfMission", False, bool))
        self.loiter_radius_m = float(self.param("DefaultLoiterRadius_m", 300.0, float))
        turn = self.config.get("TurnType")
        self.turn_type = None
        if turn is not None:
            flyover = turn.strip() == "FlyOver"
            self.turn_type = cmasi.TurnType.FlyOver if flyover else cmasi.TurnType.TurnShort

    def start(self) -> None:
        if not hasattr(self, "lead_m"):
            self.configure()
        self.requests: dict[int, uxtask.UniqueAutomationRequest] = {}
        self.overrides: dict[int, list[impact.SpeedAltPair]] = {}
        self.states: dict[int, cmasi.EntityState] = {}
        self.builds: deque[Build] = deque()
        self._next_request = 1
        self._next_command = 1
        self.on(uxtask.UniqueAutomationRequest, self._request)
        self.on(impact.ImpactAutomationRequest, self._impact_request)
        self.on(uxtask.TaskAssignmentSummary, self._summary)
        self.on(uxtask.TaskImplementationResponse, self._implementation)
        self.on(cmasi.EntityState, lambda m: self.states.__setitem__(m.ID, m))

    def busy(self) -> bool:
        return bool(self.builds)

    def _request(self, msg: uxtask.UniqueAutomationRequest) -> None:
        self.requests[msg.RequestID] = msg

    def _impact_request(self, msg: impact.ImpactAutomationRequest) -> None:
        self.overrides[msg.RequestID] = list(msg.OverridePlanningConditions)

    # -- starting a build -------------------------------------------------------------------
    def _summary(self, summary: uxtask.TaskAssignmentSummary) -> None:
        rid = summary.CorrespondingAutomationRequestID
        request = self.requests.get(rid)
        if request is None:
            self._fail(rid, f"Corresponding Unique Automation Request ID [{rid}] not found!")
            return
        if not summary.TaskList:
            self._fail(rid, f"No assignments found for request {rid}")
            return
        original = request.OriginalRequest or cmasi.AutomationRequest()
        vehicles_in = list(original.EntityList) or sorted(self.states)
        planned = {p.EntityID: p for p in request.PlanningStates}
        missing = [v for v in vehicles_in if v not in self.states and v not in planned]
        if missing:
            self._fail(
                rid,
                f"Request [{rid}] included vehicle ID {missing} which does not have a "
                "corresponding current state!",
            )
            return
        projections = {v: self._project(v, planned.get(v)) for v in vehicles_in}
        build = Build(request, summary, projections, deque(summary.TaskList))
        self.builds.append(build)
        if len(self.builds) == 1:
            self._next_task(build)

    def _project(self, vid: int, planning: uxtask.PlanningState | None) -> Projection:
        state = self.states.get(vid)
        t = state.Time if state is not None else self.now_ms()
        if planning is not None and planning.PlanningPosition is not None:
            return Projection(planning.PlanningPosition, planning.PlanningHeading, t)
        if state is None:  # a planning state without a position, for a vehicle never seen
            heading = planning.PlanningHeading if planning is not None else 0.0
            return Projection(cmasi.Location3D(), heading, t)
        frame = self.context.frame
        n, e = frame.to_ne(state.Location.Latitude, state.Location.Longitude)
        h = math.radians(state.Heading)
        lat, lon = frame.to_latlon(n + self.lead_m * math.cos(h), e + self.lead_m * math.sin(h))
        loc = cmasi.Location3D(
            Latitude=lat,
            Longitude=lon,
            Altitude=state.Location.Altitude,
            AltitudeType=state.Location.AltitudeType,
        )
        return Projection(loc, state.Heading, t)

    def _fail(self, rid: int, text: str) -> None:
        """Report the error and answer the request now, so nobody waits for a timeout."""
        info = [cmasi.KeyValuePair(Key="No UniqueAutomationResponse", Value=text)]
        self.publish(cmasi.ServiceStatus(StatusType=cmasi.ServiceStatusType.Error, Info=info))
        response = cmasi.AutomationResponse(Info=list(info))
        self.publish(uxtask.UniqueAutomationResponse(ResponseID=rid, OriginalResponse=response))

    # -- one task at a time -----------------------------------------------------------------
    def _next_task(self, build: Build) -> None:
        region = (build.request.OriginalRequest or cmasi.AutomationRequest()).OperatingRegion
        while build.queue:
            a = build.queue.popleft()
            p = build.projections.get(a.AssignedVehicle)
            if p is None:
                build.errors.append(
                    cmasi.KeyValuePair(
                        Key="PlanBuilder",
                        Value=f"Task [{a.TaskID}] assigned to vehicle [{a.AssignedVehicle}], "
                        "which is not in the request",
                    )
                )
                continue
            neighbours = [
                uxtask.PlanningState(
                    EntityID=v, PlanningPosition=q.location, PlanningHeading=q.heading
                )
                for v, q in sorted(build.projections.items())
                if v != a.AssignedVehicle
            ]
            rid = self._next_request
            self._next_request += 1
            build.outstanding = rid
            self.publish(
                uxtask.TaskImplementationRequest(
                    RequestID=rid,
                    CorrespondingAutomationRequestID=build.request.RequestID,
                    StartingWaypointID=p.last_waypoint + 1,
                    VehicleID=a.AssignedVehicle,
                    StartPosition=p.location,
                    StartHeading=p.heading,
                    StartTime=p.time_ms,
                    RegionID=region,
                    TaskID=a.TaskID,
                    OptionID=a.OptionID,
                    TimeThreshold=a.TimeThreshold,
                    NeighborLocations=neighbours,
                )
            )
            return
        self._finish(build)

    def _implementation(self, msg: uxtask.TaskImplementationResponse) -> None:
        if not self.builds or self.builds[0].outstanding != msg.ResponseID:
            return
        build = self.builds[0]
        build.outstanding = None
        if not msg.TaskWaypoints:
            text = (
                f"Task [{msg.TaskID}] option [{msg.OptionID}] assigned to vehicle "
                f"[{msg.VehicleID}] reported an empty waypoint list for implementation!"
            )
            build.errors.append(cmasi.KeyValuePair(Key="PlanBuilder", Value=text))
            self.status(cmasi.ServiceStatusType.Error, "PlanBuilder", text)
        else:
            self._append(build, msg)
        self._next_task(build)

    def _append(self, build: Build, msg: uxtask.TaskImplementationResponse) -> None:
        waypoints = list(msg.TaskWaypoints)
        self._apply_overrides(build.request.RequestID, msg, waypoints)
        mission = build.missions.get(msg.VehicleID)
        if mission is not None:
            mission.WaypointList[-1].NextWaypoint = waypoints[0].Number
            mission.WaypointList.extend(waypoints)
        else:
            state = self.states.get(msg.VehicleID)
            actions = [
                cmasi.GimbalAngleAction(
                    PayloadID=g.PayloadID,
                    Azimuth=0.0,
                    Elevation=-60.0,
                    AssociatedTaskList=[msg.TaskID],
                )
                for g in (state.PayloadStateList if state is not None else [])
                if isinstance(g, cmasi.GimbalState)
            ]
            build.missions[msg.VehicleID] = cmasi.MissionCommand(
                CommandID=self._next_command,
                VehicleID=msg.VehicleID,
                FirstWaypoint=waypoints[0].Number,
                WaypointList=waypoints,
                VehicleActionList=actions,
            )
            self._next_command += 1
        p = build.projections[msg.VehicleID]
        p.last_waypoint = waypoints[-1].Number
        p.time_ms = msg.FinalTime
        if msg.FinalLocation is not None:
            p.location = msg.FinalLocation
        p.heading = msg.FinalHeading

    def _apply_overrides(self, rid: int, msg, waypoints: list[cmasi.Waypoint]) -> None:
        for o in self.overrides.get(rid, ()):
            if o.VehicleID == msg.VehicleID and o.TaskID in (0, msg.TaskID):
                for wp in waypoints:
                    wp.Speed = o.Speed
                    wp.Altitude = o.Altitude
                    wp.AltitudeType = o.AltitudeType

    # -- the response -----------------------------------------------------------------------
    def _finish(self, build: Build) -> None:
        self.builds.popleft()
        missions = list(build.missions.values())
        if self.add_loiter:
            for m in missions:
                if not any(
                    isinstance(a, cmasi.LoiterAction)
                    for w in m.WaypointList
                    for a in w.VehicleActionList
                ):
                    self._add_loiter(m)
        if self.turn_type is not None:
            for m in missions:
                for w in m.WaypointList:
                    w.TurnType = self.turn_type
        finals = [
            uxtask.PlanningState(EntityID=v, PlanningPosition=p.location, PlanningHeading=p.heading)
            for v, p in build.projections.items()
        ]
        response = cmasi.AutomationResponse(MissionCommandList=missions, Info=build.errors)
        rid = build.request.RequestID
        self.publish(
            uxtask.UniqueAutomationResponse(
                ResponseID=rid, OriginalResponse=response, FinalStates=finals
            )
        )
        self.status(cmasi.ServiceStatusType.Information, f"UniqueAutomationResponse[{rid}] - sent")
        if self.builds:
            self._next_task(self.builds[0])

    def _add_loiter(self, mission: cmasi.MissionCommand) -> None:
        last = mission.WaypointList[-1]
        state = self.states.get(mission.VehicleID)
        ground = isinstance(state, vehicles.GroundVehicleState | vehicles.SurfaceVehicleState)
        last.VehicleActionList.append(
            cmasi.LoiterAction(
                LoiterType=cmasi.LoiterType.Hover if ground else cmasi.LoiterType.Circular,
                Radius=self.loiter_radius_m,
                Duration=-1,
                Airspeed=last.Speed,
                Location=cmasi.Location3D(
                    Latitude=last.Latitude,
                    Longitude=last.Longitude,
                    Altitude=last.Altitude,
                    AltitudeType=last.AltitudeType,
                ),
                AssociatedTaskList=list(last.AssociatedTasks),
            )
        )
