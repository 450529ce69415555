"""WaypointPlanManagerService: serves one vehicle's mission in segments as it flies (spec §8).

Autopilots hold a limited number of waypoints, so a long MissionCommand is cut into segments of
``NumberWaypointsToServe`` that overlap by ``NumberWaypointsOverlap``; when the vehicle's
CurrentWaypoint moves into the next segment, that segment is sent (at most one per second).
Fixes over the original: the examples' ``param.turnType`` is honoured, TurnType is applied only
when configured, and ``SetLastWaypointSpeedTo0`` also zeroes the final loiter's airspeed.
"""

from __future__ import annotations

import copy

from services.messages import cmasi
from services.service import Service, register


@register
class WaypointPlanManagerService(Service):
    TYPE_NAME = "WaypointPlanManagerService"

    def configure(self, element=None, **attrs) -> None:
        super().configure(element, **attrs)
        self.vehicle_id = int(self.param("VehicleID", self.context.entity_id, int))
        self.serve = max(1, int(self.param("NumberWaypointsToServe", 100000, int)))
        self.overlap = max(2, int(self.param("NumberWaypointsOverlap", 3, int)))
        self.loiter_radius = float(self.param("DefaultLoiterRadius_m", 200.0, float))
        self.loiter_segments = bool(self.param("AddLoiterToEndOfSegments", False, bool))
        self.loiter_mission = bool(self.param("AddLoiterToEndOfMission", False, bool))
        self.loop_back = bool(self.param("LoopBackToFirstTask", False, bool))
        self.last_speed_zero = bool(self.param("SetLastWaypointSpeedTo0", False, bool))
        self.gimbal_id = int(self.param("GimbalPayloadId", -1, int))
        turn = self.config.get("TurnType") or self.config.get("param.turnType")
        self.turn_type = None
        if turn:
            flyover = turn.strip() == "FlyOver"
            self.turn_type = cmasi.TurnType.FlyOver if flyover else cmasi.TurnType.TurnShort
        self.name = f"{self.TYPE_NAME}-{self.vehicle_id}"

    def start(self) -> None:
        if not hasattr(self, "vehicle_id"):
            self.configure()
        self.segments: list[cmasi.MissionCommand] = []
        self.segment_index: int | None = None  # index of the segment last queued
        self.queued: cmasi.MissionCommand | None = None
        self._next_command = 1
        self.on(cmasi.AutomationResponse, self._response)
        self.on(cmasi.MissionCommand, self._mission)
        self.on(cmasi.AirVehicleState, self._state)
        self.call_every(1000, self._publish_queued)

    def busy(self) -> bool:
        return self.queued is not None

    def _response(self, msg: cmasi.AutomationResponse) -> None:
        for cmd in msg.MissionCommandList:
            if cmd is not None and cmd.VehicleID == self.vehicle_id:
                self._mission(cmd)

    def _mission(self, cmd: cmasi.MissionCommand) -> None:
        if cmd.VehicleID != self.vehicle_id or not cmd.WaypointList:
            return
        waypoints = [copy.deepcopy(w) for w in cmd.WaypointList]
        self._finish_plan(waypoints)
        self.segments = self._cut(waypoints, cmd)
        first = cmd.FirstWaypoint or waypoints[0].Number
        index = next(
            (
                i
                for i, s in enumerate(self.segments)
                if any(w.Number == first for w in s.WaypointList)
            ),
            0,
        )
        self.segment_index = index
        seg = copy.deepcopy(self.segments[index])
        if any(w.Number == first for w in seg.WaypointList):
            seg.FirstWaypoint = first
        self.queued = seg

    def _finish_plan(self, waypoints: list[cmasi.Waypoint]) -> None:
        if self.turn_type is not None:
            for w in waypoints:
                w.TurnType = self.turn_type
        last = waypoints[-1]
        if self.loiter_mission:
            last.VehicleActionList.append(self._loiter(last, 0.0 if self.last_speed_zero else None))
        if self.gimbal_id > 0:
            last.VehicleActionList.append(
                cmasi.GimbalAngleAction(PayloadID=self.gimbal_id, Elevation=-60.0)
            )
        if self.last_speed_zero:
            last.Speed = 0.0
        if self.loop_back:
            last.NextWaypoint = waypoints[0].Number

    def _loiter(self, w: cmasi.Waypoint, airspeed: float | None = None) -> cmasi.LoiterAction:
        return cmasi.LoiterAction(
            LoiterType=cmasi.LoiterType.Circular,
            Radius=self.loiter_radius,
            Duration=-1,
            Airspeed=w.Speed if airspeed is None else airspeed,
            Location=cmasi.Location3D(
                Latitude=w.Latitude,
                Longitude=w.Longitude,
                Altitude=w.Altitude,
                AltitudeType=w.AltitudeType,
            ),
        )

    def _cut(
        self, waypoints: list[cmasi.Waypoint], cmd: cmasi.MissionCommand
    ) -> list[cmasi.MissionCommand]:
        chunks: list[list[cmasi.Waypoint]] = []
        i = 0
        while i < len(waypoints):
            chunk = waypoints[i : i + self.serve]
            chunks.append(chunk)
            if i + self.serve >= len(waypoints):
                break
            i += max(1, self.serve - self.overlap)
        segments = []
        for k, chunk in enumerate(chunks):
            chunk = [copy.deepcopy(w) for w in chunk]
            if self.loiter_segments and k < len(chunks) - 1:
                chunk[-1].VehicleActionList.append(self._loiter(chunk[-1]))
            first = chunk[1].Number if len(chunk) > 1 and k > 0 else chunk[0].Number
            segments.append(
                cmasi.MissionCommand(
                    CommandID=self._fresh_command(),
                    VehicleID=self.vehicle_id,
                    Status=cmasi.CommandStatusType.Approved,
                    FirstWaypoint=first,
                    WaypointList=chunk,
                    VehicleActionList=[copy.deepcopy(a) for a in cmd.VehicleActionList]
                    if k == 0
                    else [],
                )
            )
        return segments

    def _fresh_command(self) -> int:
        n = self._next_command
        self._next_command += 1
        return n

    def _state(self, state: cmasi.AirVehicleState) -> None:
        if state.ID != self.vehicle_id or not self.segments:
            return
        wp = state.CurrentWaypoint
        holding = [
            i for i, s in enumerate(self.segments) if any(w.Number == wp for w in s.WaypointList)
        ]
        if not holding:
            return
        inner = [i for i in holding if self.segments[i].WaypointList[0].Number != wp]
        index = (inner or holding)[-1]
        if index == self.segment_index:
            return
        self.segment_index = index
        seg = copy.deepcopy(self.segments[index])
        if seg.WaypointList[0].Number != wp:
            seg.FirstWaypoint = wp
        self.queued = seg

    def _publish_queued(self) -> None:
        if self.queued is not None:
            seg, self.queued = self.queued, None
            self.publish(seg)
