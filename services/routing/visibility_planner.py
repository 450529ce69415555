"""RoutePlannerVisibilityService: aircraft (and surface vehicle) routes through an OperatingRegion.

Answers each RoutePlanRequest with a RoutePlanResponse to its sender: one RoutePlan per
RouteConstraints, cost in ms = visibility path length / NominalSpeed, waypoints unless cost-only.
A leg's cost depends only on its end positions, the region and the vehicle's speed: the
StartHeading / EndHeading of a RouteConstraints are not read (the turn radius shapes the
waypoints of a full plan, never its cost), which lets the cost matrix share legs between
options that differ by heading only and between vehicles of one speed. Cost-only requests are
answered in one batch (:func:`lengths_between`), without a path per leg; the lengths of small ones
are remembered per region map, since a task asks the same on-task legs for every vehicle.
A leg that cannot be flown gets RouteCost -1 and a RouteError while the other legs are answered;
a request that cannot be served at all (unknown vehicle or region, zero speed) gets a
ServiceStatus error and a response whose legs all carry that error, so no requester waits forever.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from services.gc_pause import gc_paused
from services.geometry.smoothing import smooth
from services.geometry.visibility import NoRoute, Route, VisibilityMap
from services.geometry.visibility_batch import distinct_points, lengths_between
from services.geometry.zones import to_xy
from services.messages import cmasi, route, vehicles
from services.routing.leg_columns import CostOnlyPlans, RouteLegs
from services.routing.plan_answers import answer, failed, not_found, refuse
from services.routing.regions import RegionBook
from services.service import Service, register

G = 9.80665  # m/s²
MEMO_LEGS = 512  # cost-only requests up to this many legs have their lengths remembered
MEMO_REQUESTS = 4096  # ... this many of them (the oldest go first)
AIRCRAFT_GROUP = "AircraftPathPlanner"


@dataclass(frozen=True)
class VehicleParams:
    """What the planner needs of a vehicle: nominal speed and minimum turn radius."""

    speed: float
    turn_radius: float


def vehicle_params(cfg: cmasi.EntityConfiguration, offset: float = 0.0) -> VehicleParams:
    """Speed and turn radius R = v²/(g·tan φmax) (+ offset) from an entity configuration."""
    v = float(cfg.NominalSpeed)
    radius = 0.0
    if isinstance(cfg, cmasi.AirVehicleConfiguration):
        bank = math.radians(cfg.NominalFlightProfile.MaxBankAngle)
        if not math.isfinite(bank):
            return VehicleParams(v, math.inf)
        if math.tan(bank) > 0:
            radius = v * v / (G * math.tan(bank))
    return VehicleParams(v, max(0.0, radius + offset))


def _lat_lon(legs: Sequence[route.RouteConstraints]) -> np.ndarray:
    """(start lat, start lon, end lat, end lon) of every leg, one row each."""
    if isinstance(legs, RouteLegs):
        return legs.lat_lon()
    return np.array(
        [
            (c.StartLocation.Latitude, c.StartLocation.Longitude,
             c.EndLocation.Latitude, c.EndLocation.Longitude)
            for c in legs
        ],
        dtype=float,
    ).reshape(-1, 4)  # fmt: skip


@register
class RoutePlannerVisibilityService(Service):
    TYPE_NAME = "RoutePlannerVisibilityService"

    def configure(self, element=None, **attrs: str) -> None:
        super().configure(element, **attrs)
        self.turn_offset = float(self.param("TurnRadiusOffset_m", 0.0, float))
        self.separation = float(self.param("MinimumWaypointSeparation_m", 50.0, float))
        # planned legs keep this far from zone edges, so the flown track (a few metres off the
        # straight legs, more in turns) stays out of keep-outs with a margin
        self.clearance = float(self.param("Clearance_m", 20.0, float))

    def start(self) -> None:
        if not hasattr(self, "separation"):
            self.configure()
        self.book = RegionBook(self.context.frame, self.clearance)
        self.vehicles: dict[int, VehicleParams] = {}
        self.ground: set[int] = set()
        self._memo: dict[tuple[int, bytes], tuple[VisibilityMap, np.ndarray]] = {}
        self.on(cmasi.KeepInZone, self._on_zone)
        self.on(cmasi.KeepOutZone, self._on_zone)
        self.on(cmasi.OperatingRegion, self._on_region)
        self.on(cmasi.EntityConfiguration, self._on_config)
        self.on(route.RoutePlanRequest, self._on_request)
        self.join(AIRCRAFT_GROUP)

    # -- knowledge ----------------------------------------------------------------------------
    def _on_zone(self, zone: cmasi.AbstractZone) -> None:
        error = self.book.add_zone(zone)
        if error:
            self.status(cmasi.ServiceStatusType.Error, self.TYPE_NAME, error)

    def _on_region(self, region: cmasi.OperatingRegion) -> None:
        why = self.book.add_region(region)
        if why and "not received" not in why:
            self.status(cmasi.ServiceStatusType.Error, self.TYPE_NAME, why)

    def _on_config(self, cfg: cmasi.EntityConfiguration) -> None:
        if isinstance(cfg, vehicles.GroundVehicleConfiguration):
            self.ground.add(cfg.ID)
            self.vehicles.pop(cfg.ID, None)
            return
        self.ground.discard(cfg.ID)
        params = vehicle_params(cfg, self.turn_offset)
        if not (math.isfinite(params.speed) and math.isfinite(params.turn_radius)):
            self.vehicles.pop(cfg.ID, None)
            self.status(
                cmasi.ServiceStatusType.Error,
                self.TYPE_NAME,
                f"EntityConfiguration {cfg.ID}: NominalSpeed or MaxBankAngle is not finite",
            )
            return
        self.vehicles[cfg.ID] = params

    # -- requests -----------------------------------------------------------------------------
    def _on_request(self, req: route.RoutePlanRequest) -> None:
        if req.VehicleID in self.ground:
            return  # a ground vehicle: the road planner answers
        params = self.vehicles.get(req.VehicleID)
        vmap, why = self.book.lookup(req.OperatingRegion)
        if params is None:
            why = f"unknown vehicle {req.VehicleID} (no EntityConfiguration received)"
        elif params.speed <= 0:
            why = f"vehicle {req.VehicleID} has NominalSpeed {params.speed:g} m/s"
        if why:
            refuse(self, req, why)
            return
        ll = _lat_lon(req.RouteRequests)
        if req.IsCostOnlyRequest:
            with gc_paused():
                plans = self._costs(vmap, params, req, ll)
            answer(self, req, plans)
            return
        legs = self._legs_xy(ll)
        found = vmap.routes([(tuple(a), tuple(b)) for a, b in legs.tolist()])
        plans = [
            self._plan(vmap, params, c, f, req.IsCostOnlyRequest)
            for c, f in zip(req.RouteRequests, found, strict=True)
        ]
        answer(self, req, plans)

    def _legs_xy(self, ll: np.ndarray) -> np.ndarray:
        """Planar (start, end) of legs given by (lat, lon, lat, lon) rows, as an (n, 2, 2)
        array."""
        xy, ends = self._points_xy(ll)
        return np.array(xy, dtype=float).reshape(-1, 2)[ends].reshape(-1, 2, 2)

    def _points_xy(self, ll: np.ndarray) -> tuple[list[tuple[float, float]], np.ndarray]:
        """The distinct planar points of legs given by (lat, lon, lat, lon) rows, and each
        leg's (start, end) indices among them: the legs of a matrix share few points, each
        converted once."""
        points, inverse = distinct_points(ll.reshape(-1, 2))
        frame = self.context.frame
        xy = [to_xy(frame, cmasi.Location3D(Latitude=lat, Longitude=lon)) for lat, lon in points]
        return xy, inverse.reshape(-1, 2)

    def _lengths(self, vmap: VisibilityMap, region: int, ll: np.ndarray) -> np.ndarray:
        """Leg lengths in metres; those of a small request are remembered, as the same task
        legs come again for every vehicle (an area's sweep lanes)."""
        if len(ll) > MEMO_LEGS:
            return lengths_between(vmap, *self._points_xy(ll))
        key = (region, ll.tobytes())
        hit = self._memo.get(key)
        if hit is not None and hit[0] is vmap:  # a region's map is new when its zones change
            return hit[1]
        lengths = lengths_between(vmap, *self._points_xy(ll))
        if len(self._memo) >= MEMO_REQUESTS:
            self._memo.pop(next(iter(self._memo)))
        self._memo[key] = (vmap, lengths)
        return lengths

    def _costs(
        self,
        vmap: VisibilityMap,
        params: VehicleParams,
        req: route.RoutePlanRequest,
        ll: np.ndarray,
    ) -> CostOnlyPlans:
        """Cost-only plans of a whole request, as columns; a leg with no route gets route()'s
        reason."""
        legs = req.RouteRequests
        ids = legs.ids if isinstance(legs, RouteLegs) else [c.RouteID for c in legs]
        lengths = self._lengths(vmap, req.OperatingRegion, ll)
        costs = (lengths / params.speed * 1000).astype(np.int64)
        errors = {}
        for k in np.flatnonzero(lengths < 0).tolist():  # few legs have no route: why
            a, b = self._legs_xy(ll[k : k + 1])[0].tolist()
            found = vmap.route(tuple(a), tuple(b))
            if isinstance(found, NoRoute):
                costs[k] = -1
                errors[k] = not_found(found.reason)
            else:
                costs[k] = int(found.length / params.speed * 1000)
        return CostOnlyPlans(np.asarray(ids, dtype=np.int64), costs, errors)

    def _plan(
        self,
        vmap: VisibilityMap,
        params: VehicleParams,
        leg: route.RouteConstraints,
        found: Route | NoRoute,
        cost_only: bool,
    ) -> route.RoutePlan:
        frame = self.context.frame
        if not isinstance(found, Route):
            return failed(leg.RouteID, found.reason)
        plan = route.RoutePlan(
            RouteID=leg.RouteID, RouteCost=int(found.length / params.speed * 1000)
        )
        if not cost_only:
            pts = smooth(found.points, params.turn_radius, vmap.safe, self.separation)
            alt, alt_type = leg.StartLocation.Altitude, leg.StartLocation.AltitudeType
            for x, y in pts:
                lat, lon = frame.to_latlon(y, x)
                plan.Waypoints.append(
                    cmasi.Waypoint(Latitude=lat, Longitude=lon, Altitude=alt, AltitudeType=alt_type)
                )
        return plan
