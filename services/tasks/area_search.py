"""AreaSearchTask (§6.3): a lawnmower over the area, lanes spaced by the camera footprint.

Options: per vehicle and sweep heading. The footprint comes from the SensorManager; the lanes
(minus keep-out zones, within keep-in zones) are costed and later flown through the route planner,
which also routes the turns between lanes.
"""

from __future__ import annotations

import math

from shapely.geometry import LineString, Polygon
from shapely.geometry.base import BaseGeometry

from services.messages import cmasi, route, uxtask
from services.tasks import task_geometry as geo
from services.tasks.payloads import gimbal_ids, has_camera
from services.tasks.task_service import (
    OptionPlan,
    TaskService,
    register_task,
)
from services.tasks.zone_limits import allowed_area

LANE_OVERLAP = 0.9  # lane spacing as a fraction of the footprint width
MIN_PIECE_M = 1.0


def lane_passes(
    boundary: list[tuple[float, float]],
    heading_deg: float,
    spacing: float,
    lead: float,
    trail: float,
) -> list[tuple[tuple[float, float], tuple[float, float], float]]:
    """Lanes as (start, end, heading) in (north, east), alternating up (ψ) and down (ψ+180°).

    The area is rotated so that the sweep direction is +n'; each lane e' = const is cut by the
    boundary (first to last crossing) and extended so the footprint covers its ends."""
    cn = sum(p[0] for p in boundary) / len(boundary)
    ce = sum(p[1] for p in boundary) / len(boundary)
    psi = math.radians(heading_deg)
    c, s = math.cos(psi), math.sin(psi)
    rot = [((n - cn) * c + (e - ce) * s, (e - ce) * c - (n - cn) * s) for n, e in boundary]
    area = Polygon([(e, n) for n, e in rot]).buffer(0)
    e_min = min(p[1] for p in rot)
    e_max = max(p[1] for p in rot)
    n_min = min(p[0] for p in rot) - 1.0
    n_max = max(p[0] for p in rot) + 1.0
    if (e_max - e_min) / 2.0 < spacing:
        lanes_e = [(e_min + e_max) / 2.0]
    else:
        lanes_e, e = [], e_min + spacing / 2.0
        while e < e_max:
            lanes_e.append(e)
            e += spacing
    out = []
    up = True
    for e in lanes_e:
        cut = area.intersection(LineString([(e, n_min), (e, n_max)]))
        if cut.is_empty:
            continue
        lo, hi = cut.bounds[1], cut.bounds[3]
        if up:
            a, b, h = (lo - lead, e), (hi - trail, e), heading_deg
        else:
            a, b, h = (hi + lead, e), (lo + trail, e), heading_deg + 180.0
        back = [(cn + n * c - ee * s, ce + n * s + ee * c) for n, ee in (a, b)]
        out.append((back[0], back[1], geo.norm_deg(h)))
        up = not up
    return out


def clip_lane(
    start: tuple[float, float], end: tuple[float, float], allowed: BaseGeometry | None
) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """The pieces of a lane inside the allowed airspace, in flying order."""
    if allowed is None:
        return [(start, end)]
    line = LineString([(start[1], start[0]), (end[1], end[0])])
    cut = line.intersection(allowed)
    parts = getattr(cut, "geoms", [cut])
    pieces = []
    for part in parts:
        if not isinstance(part, LineString) or part.length < MIN_PIECE_M:
            continue
        (e0, n0), (e1, n1) = part.coords[0], part.coords[-1]
        a, b = (n0, e0), (n1, e1)
        if math.dist(a, start) > math.dist(b, start):
            a, b = b, a
        pieces.append((a, b))
    pieces.sort(key=lambda p: math.dist(p[0], start))
    return pieces


@register_task
class CmasiAreaSearchTaskService(TaskService):
    """Lawnmower options per vehicle × heading, costed by the route planner."""

    TYPE_NAME = "CmasiAreaSearchTaskService"
    TASK_TYPE = cmasi.AreaSearchTask

    def check_task(self, task: cmasi.AreaSearchTask) -> str | None:
        area = task.SearchArea
        if not isinstance(area, (cmasi.Polygon, cmasi.Circle, cmasi.Rectangle)):
            return "no SearchArea (Polygon, Circle or Rectangle)"
        pts = geo.distinct_points(geo.boundary_ne(self.context.frame, area))
        if len(pts) < 3 or Polygon([(e, n) for n, e in pts]).area < 1.0:
            return f"SearchArea has {len(pts)} distinct points and no area; needs at least 3"
        return None

    def capable(self, config: cmasi.EntityConfiguration) -> bool:
        return has_camera(config, self.task.DesiredWavelengthBands, on_gimbal=True)

    def view_angles(self) -> list[tuple[float, float]]:
        if self.task.ViewAngleList:
            return geo.wedge_samples(self.task.ViewAngleList, -90.0, -1.0)
        return [(h, -60.0) for h in geo.all_headings()]

    def build_options(self, configs: list[cmasi.EntityConfiguration]) -> None:
        frame = self.context.frame
        blank = cmasi.Location3D()
        requests = []
        for group in self.speed_groups(configs):
            for heading, elevation in self.view_angles():
                for config in group:
                    plan = self.add_option(blank, heading, blank, heading, [config.ID])
                    plan.extra = {"heading": heading, "vehicle": config}
                    requests.append(
                        uxtask.FootprintRequest(
                            FootprintRequestID=plan.option.OptionID,
                            VehicleID=config.ID,
                            EligibleWavelengths=list(self.task.DesiredWavelengthBands),
                            GroundSampleDistances=[
                                g for g in [self.task.GroundSampleDistance] if g >= 0.01
                            ],
                            ElevationAngles=[math.radians(elevation)],
                        )
                    )
        self.boundary = geo.distinct_points(geo.boundary_ne(frame, self.task.SearchArea))
        self.request_footprints(requests, self._on_footprint_response)

    def _on_footprint_response(self, msg: uxtask.SensorFootprintResponse) -> None:
        by_option = {f.FootprintResponseID: f for f in msg.Footprints}
        allowed = allowed_area(self, self.request_region())
        self._pieces: dict[tuple, list] = {}  # vehicles with the same footprint share lanes
        for oid in sorted(self.options):
            plan = self.options[oid]
            f = by_option.get(oid)
            spacing = LANE_OVERLAP * f.WidthCenter if f is not None else 0.0
            legs = self._legs(plan, spacing, f, allowed) if spacing > 0.01 else []
            if not legs:
                self.warn(
                    f"option {oid}: no usable footprint or lanes for vehicle "
                    f"{plan.extra['vehicle'].ID}"
                )
                del self.options[oid]
                continue
            plan.legs = legs
            opt = plan.option
            opt.StartLocation, opt.StartHeading = legs[0].StartLocation, legs[0].StartHeading
            opt.EndLocation, opt.EndHeading = legs[-1].EndLocation, legs[-1].EndHeading
            self.request_option_costs(plan, plan.extra["vehicle"].ID)

    def _legs(
        self,
        plan: OptionPlan,
        spacing: float,
        f: uxtask.SensorFootprint,
        allowed: BaseGeometry | None,
    ) -> list[route.RouteConstraints]:
        """Lane pieces (with their heading) joined by turns, RouteIDs from 2."""
        config = plan.extra["vehicle"]
        frame = self.context.frame
        key = (
            plan.extra["heading"],
            spacing,
            f.HorizontalToLeadingEdge,
            f.HorizontalToTrailingEdge,
        )
        pieces = self._pieces.get(key)
        if pieces is None:
            lanes = lane_passes(self.boundary, *key)
            pieces = [
                (a, b, h) for start, end, h in lanes for a, b in clip_lane(start, end, allowed)
            ]
            self._pieces[key] = pieces
        return piece_legs(pieces, frame, config)

    def while_active(self, state: cmasi.EntityState, first: bool) -> None:
        """Point the camera straight down for the whole search."""
        config = self.configs.get(state.ID)
        if first and config is not None:
            actions = [
                cmasi.GimbalAngleAction(
                    AssociatedTaskList=[self.task_id], PayloadID=g, Elevation=-90.0
                )
                for g in gimbal_ids(config)
            ]
            if actions:
                self.command(state.ID, actions)


def piece_legs(
    pieces: list[tuple[tuple[float, float], tuple[float, float], float]],
    frame,
    config: cmasi.EntityConfiguration,
) -> list[route.RouteConstraints]:
    """Route constraints from RouteID 2 for lane pieces (start, end, heading): each piece, and
    between two pieces the turn from one's end to the next one's start, headings held, at the
    vehicle's nominal altitude."""

    def point(p: tuple[float, float]) -> cmasi.Location3D:
        return geo.location(frame, p, config.NominalAltitude, config.NominalAltitudeType)

    legs: list[route.RouteConstraints] = []
    for k, (a, b, h) in enumerate(pieces):
        if k > 0:
            _, prev_end, prev_heading = pieces[k - 1]
            legs.append(_leg(len(legs) + 2, point(prev_end), prev_heading, point(a), h))
        legs.append(_leg(len(legs) + 2, point(a), h, point(b), h))
    return legs


def _leg(
    rid: int, a: cmasi.Location3D, ha: float, b: cmasi.Location3D, hb: float
) -> route.RouteConstraints:
    return route.RouteConstraints(
        RouteID=rid,
        StartLocation=a,
        StartHeading=ha,
        UseStartHeading=True,
        EndLocation=b,
        EndHeading=hb,
        UseEndHeading=True,
    )
