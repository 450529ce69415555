"""OsmPlannerService: ground-vehicle routes along the roads of an OpenStreetMap file.

Serves RoutePlanRequests (broadcast or sent to ``GroundPathPlanner``) for vehicles that have a
GroundVehicleConfiguration, replying to the sender. Each leg snaps start and end to the nearest
road node and drives the shortest road path; cost = (snaps + road length) / NominalSpeed.
"""

from __future__ import annotations

from services.geometry.roads import RoadError, RoadNetwork
from services.geometry.zones import to_xy
from services.messages import cmasi, route, vehicles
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
