"""OsmPlannerService: ground-vehicle routes along the roads of an OpenStreetMap file.

Serves RoutePlanRequests (broadcast or sent to ``GroundPathPlanner``) for vehicles that have a
GroundVehicleConfiguration, replying to the sender. Each leg snaps start and end to the nearest
road node and drives the shortest road path; cost = (snaps + road length) / NominalSpeed.
Also answers, to the sender, EgressRouteRequest (the road nodes just outside a circle, for
CordonTask, uxas-tasks-extended §10) and RoadPointsRequest (the points of each road drive as a
LineOfInterest). Every request is answered, with nothing in it when there is no road network.
"""

from __future__ import annotations

from services.geometry.roads import RoadError, RoadNetwork
from services.geometry.zones import to_xy
from services.messages import cmasi, impact, route, vehicles
from services.routing.plan_answers import answer, failed, refuse
from services.service import Service, register

GROUND_GROUP = "GroundPathPlanner"


@register
class OsmPlannerService(Service):
    TYPE_NAME = "OsmPlannerService"

    def configure(self, element=None, **attrs: str) -> None:
        super().configure(element, **attrs)
        self.osm_file = str(self.param("OsmFile", ""))

    def start(self) -> None:
        if not hasattr(self, "osm_file"):
            self.configure()
        self.speeds: dict[int, float] = {}
        self.roads: RoadNetwork | None = None
        self.problem = ""
        if not self.osm_file:
            self.problem = "no OsmFile configured"
        else:
            try:
                self.roads = RoadNetwork.read(
                    self.context.base_dir / self.osm_file, self.context.frame
                )
            except RoadError as exc:
                self.problem = str(exc)
        if self.problem:
            self.status(cmasi.ServiceStatusType.Error, self.TYPE_NAME, self.problem)
        self.on(vehicles.GroundVehicleConfiguration, self._on_config)
        self.on(route.RoutePlanRequest, self._on_request)
        self.on(route.EgressRouteRequest, self._on_egress)
        self.on(route.RoadPointsRequest, self._on_road_points)
        self.join(GROUND_GROUP)

    def _on_config(self, cfg: vehicles.GroundVehicleConfiguration) -> None:
        self.speeds[cfg.ID] = float(cfg.NominalSpeed)

    def _on_request(self, req: route.RoutePlanRequest) -> None:
        addressed = self.envelope is not None and self.envelope.to == GROUND_GROUP
        speed = self.speeds.get(req.VehicleID)
        if speed is None and not addressed:
            return  # not a ground vehicle: another planner's
        why = self.problem
        if speed is None:
            why = f"unknown ground vehicle {req.VehicleID} (no GroundVehicleConfiguration)"
        elif speed <= 0:
            why = f"vehicle {req.VehicleID} has NominalSpeed {speed:g} m/s"
        if why:
            refuse(self, req, why)
            return
        plans = [self._plan(c, speed, req.IsCostOnlyRequest) for c in req.RouteRequests]
        answer(self, req, plans)

    def _plan(self, leg: route.RouteConstraints, speed: float, cost_only: bool) -> route.RoutePlan:
        frame = self.context.frame
        drive = self.roads.drive(to_xy(frame, leg.StartLocation), to_xy(frame, leg.EndLocation))
        if drive is None:
            return failed(leg.RouteID, "start and end are not connected by road")
        plan = route.RoutePlan(RouteID=leg.RouteID, RouteCost=int(drive.length / speed * 1000))
        if not cost_only:
            alt, alt_type = leg.StartLocation.Altitude, leg.StartLocation.AltitudeType
            for k, (x, y) in enumerate(drive.points, start=1):
                lat, lon = frame.to_latlon(y, x)
                plan.Waypoints.append(
                    cmasi.Waypoint(
                        Latitude=lat,
                        Longitude=lon,
                        Altitude=alt,
                        AltitudeType=alt_type,
                        Number=k,
                        NextWaypoint=k + 1 if k < len(drive.points) else k,
                        Speed=speed,
                        TurnType=cmasi.TurnType.FlyOver,
                    )
                )
        return plan

    def _on_egress(self, req: route.EgressRouteRequest) -> None:
        """The egress nodes of the circle, at the circle centre's altitude; Headings are their
        bearings from the centre (the original leaves them 0)."""
        resp = route.EgressRouteResponse(ResponseID=req.RequestID)
        if self.roads is None:
            self.status(
                cmasi.ServiceStatusType.Error,
                self.TYPE_NAME,
                f"EgressRouteRequest {req.RequestID}: {self.problem}",
            )
        else:
            frame = self.context.frame
            centre = to_xy(frame, req.StartLocation)
            for node, bearing in self.roads.egress(centre, float(req.Radius)):
                x, y = self.roads.pos[node]
                resp.NodeLocations.append(self._location(y, x, req.StartLocation))
                resp.Headings.append(bearing)
        self.reply(resp)

    def _on_road_points(self, req: route.RoadPointsRequest) -> None:
        """One LineOfInterest per RoadPointsConstraints (LineID = RoadPointsID): the start, the
        road nodes of the shortest drive and the end; empty when there is no such drive."""
        resp = route.RoadPointsResponse(ResponseID=req.RequestID)
        frame = self.context.frame
        failures = []
        for c in req.RoadPointsRequests:
            line = impact.LineOfInterest(LineID=c.RoadPointsID)
            drive = None
            if self.roads is not None:
                start, end = to_xy(frame, c.StartLocation), to_xy(frame, c.EndLocation)
                drive = self.roads.drive(start, end)
            if drive is None:
                failures.append(c.RoadPointsID)
            else:
                line.Line = [self._location(y, x, c.StartLocation) for x, y in drive.points]
            resp.RoadPointsResponses.append(line)
        if failures:
            why = self.problem or "start and end are not connected by road"
            self.status(
                cmasi.ServiceStatusType.Error,
                self.TYPE_NAME,
                f"RoadPointsRequest {req.RequestID}: no road points for {failures}: {why}",
            )
        self.reply(resp)

    def _location(self, north: float, east: float, like: cmasi.Location3D) -> cmasi.Location3D:
        lat, lon = self.context.frame.to_latlon(north, east)
        return cmasi.Location3D(
            Latitude=lat, Longitude=lon, Altitude=like.Altitude, AltitudeType=like.AltitudeType
        )
