"""AngledAreaSearchTask (extended §4): a lawnmower over an AreaOfInterest at a given SweepAngle,
one option for each of the area's four corners a vehicle may start from.

Lanes run along the SweepAngle, spaced by 0.9 of the camera footprint's width (optionally held
between the TaskOptions SearchLaneWidthMin_m and SearchLaneWidthMax_m), within the request's
keep-in zones and outside its keep-outs; the route planner costs them and routes the turns.
StartPoint is not used, as in the original: the four corner options cover where to start.
"""

from __future__ import annotations

import math

from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from services.geometry.finite import non_finite
from services.geometry.frame import LocalFrame
from services.messages import cmasi, impact, route, uxtask
from services.tasks import task_geometry as geo
from services.tasks.area_search import LANE_OVERLAP, clip_lane, lane_passes, piece_legs
from services.tasks.impact_point_search import flyable
from services.tasks.payloads import has_camera
from services.tasks.task_service import OptionPlan, TaskService, register_task
from services.tasks.zone_limits import allowed_area

ELEVATION_DEG = -60.0
CORNERS = 4
MAX_LANES = 500  # a footprint far smaller than the area: refuse rather than plan for minutes
MAX_FOOTPRINT_M = 100_000.0

Point2 = tuple[float, float]
Pass = tuple[Point2, Point2, float]  # lane start, lane end (north, east), heading


def _centre(points: list[Point2]) -> Point2:
    return sum(p[0] for p in points) / len(points), sum(p[1] for p in points) / len(points)


def _mirror(p: Point2, centre: Point2, heading_deg: float) -> Point2:
    """``p`` reflected across the line through ``centre`` along ``heading_deg``."""
    un, ue = math.cos(math.radians(heading_deg)), math.sin(math.radians(heading_deg))
    dn, de = p[0] - centre[0], p[1] - centre[1]
    along = dn * un + de * ue
    return centre[0] + 2.0 * along * un - dn, centre[1] + 2.0 * along * ue - de


def lane_count(boundary: list[Point2], heading_deg: float, spacing: float) -> float:
    """How many lanes the area is wide across the sweep direction."""
    psi = math.radians(heading_deg)
    across = [e * math.cos(psi) - n * math.sin(psi) for n, e in boundary]
    return (max(across) - min(across)) / spacing


def corner_passes(
    boundary: list[Point2],
    heading_deg: float,
    spacing: float,
    lead: float,
    trail: float,
    from_left: bool,
    first_up: bool,
) -> list[Pass]:
    """The lanes of the §6.3 raster flown from one corner: starting on the left (−e') or right
    side of the sweep direction, with the first lane along the heading ("up") or against it.

    ``lane_passes`` always starts on the left of its heading, going up. Turning the heading
    round starts on the right going down; mirroring the area across the sweep axis swaps the
    sides back, and mirroring the lanes again puts them on the real area."""
    heading = heading_deg if first_up else heading_deg + 180.0
    if from_left == first_up:
        return lane_passes(boundary, heading, spacing, lead, trail)
    centre = _centre(boundary)
    mirrored = [_mirror(p, centre, heading_deg) for p in boundary]
    passes = lane_passes(mirrored, heading, spacing, lead, trail)
    return [
        (_mirror(a, centre, heading_deg), _mirror(b, centre, heading_deg), h) for a, b, h in passes
    ]


def raster_legs(
    passes: list[Pass],
    allowed: BaseGeometry | None,
    frame: LocalFrame,
    config: cmasi.EntityConfiguration,
) -> list[route.RouteConstraints]:
    """Route constraints from RouteID 2: each lane piece inside the allowed airspace, joined to
    the previous one by a turn leg, at the vehicle's nominal altitude."""
    pieces = [(a, b, h) for start, end, h in passes for a, b in clip_lane(start, end, allowed)]
    return piece_legs(pieces, frame, config)


def usable_spacing(f: uxtask.SensorFootprint) -> float:
    """Lane spacing from a footprint, 0 if the footprint is empty or its sizes are not finite
    numbers of metres a camera can see."""
    values = (f.WidthCenter, f.HorizontalToLeadingEdge, f.HorizontalToTrailingEdge)
    if not all(math.isfinite(v) and abs(v) <= MAX_FOOTPRINT_M for v in values):
        return 0.0
    spacing = LANE_OVERLAP * f.WidthCenter
    return spacing if spacing > 0.01 else 0.0


@register_task
class AngledAreaSearchTaskService(TaskService):
    """Four corner-start lawnmower options per vehicle, costed by the route planner."""

    TYPE_NAME = "AngledAreaSearchTaskService"
    TASK_TYPE = impact.AngledAreaSearchTask

    def __init__(self, context=None, name: str | None = None, task: cmasi.Task | None = None):
        super().__init__(context, name, task)
        self.boundary: list[Point2] = []
        self.unresolved = ""

    def start(self) -> None:
        """Resolve the area once, from what CreateNewService bundled (§1.1)."""
        super().start()
        self.unresolved = self._resolve()
        if self.unresolved:
            self.error(self.unresolved)

    def _resolve(self) -> str:
        aid = self.task.SearchAreaID
        aoi = self.areas.get(aid)
        if aoi is None:
            return f"AreaOfInterest {aid} (SearchAreaID) is unknown; send it before the task"
        if not isinstance(aoi.Area, (cmasi.Polygon, cmasi.Circle, cmasi.Rectangle)):
            return f"AreaOfInterest {aid} has no Area (Polygon, Circle or Rectangle)"
        if non_finite(aoi):
            return f"AreaOfInterest {aid}: {non_finite(aoi)} is not a finite number"
        pts = geo.distinct_points(geo.boundary_ne(self.context.frame, aoi.Area))
        if len(pts) > 1 and math.dist(pts[0], pts[-1]) < 0.01:
            pts.pop()  # a closed polygon repeats its first point
        if len(pts) < 3 or Polygon([(e, n) for n, e in pts]).area < 1.0:
            return f"AreaOfInterest {aid} has {len(pts)} distinct points and no area"
        self.boundary = pts
        return ""

    def capable(self, config: cmasi.EntityConfiguration) -> bool:
        return flyable(config) and has_camera(
            config, self.task.DesiredWavelengthBands, on_gimbal=True
        )

    def heading(self) -> float:
        """The sweep direction, for every area shape (the original uses a rectangle's Rotation
        instead); the rectangle itself keeps its Rotation."""
        return geo.norm_deg(self.task.SweepAngle)

    def build_options(self, configs: list[cmasi.EntityConfiguration]) -> None:
        if self.unresolved:
            self.error(f"no options: {self.unresolved}")
            return
        blank = cmasi.Location3D()
        heading = self.heading()
        requests = []
        for group in self.speed_groups(configs):
            for config in group:
                for _ in range(CORNERS):
                    plan = self.add_option(blank, heading, blank, heading, [config.ID])
                    plan.extra = {"vehicle": config}
                gsd = self.task.GroundSampleDistance
                requests.append(
                    uxtask.FootprintRequest(
                        FootprintRequestID=config.ID,  # the four options share the footprint
                        VehicleID=config.ID,
                        EligibleWavelengths=list(self.task.DesiredWavelengthBands),
                        # the task's GSD is asked for (the original leaves it out)
                        GroundSampleDistances=[gsd] if gsd >= 0.01 else [],
                        ElevationAngles=[math.radians(ELEVATION_DEG)],
                    )
                )
        self.request_footprints(requests, self._on_footprint_response)

    def lane_width_limits(self) -> tuple[float, float] | None:
        """(min, max) lane spacing from the TaskOptions, when both are set and max > min."""
        limits = []
        for name in ("SearchLaneWidthMin_m", "SearchLaneWidthMax_m"):
            text = self.task_options.get(name, "").strip()
            try:
                limits.append(int(float(text)) if text else -1)
            except ValueError:
                self.warn(f"TaskOption {name}='{text}' is not a number; ignored")
                limits.append(-1)
        lo, hi = limits
        if lo > 0 and hi > 0 and hi > lo:
            return float(lo), float(hi)
        if (lo > 0) != (hi > 0):
            self.warn("only one of SearchLaneWidthMin_m/SearchLaneWidthMax_m is set; not used")
        return None

    def _on_footprint_response(self, msg: uxtask.SensorFootprintResponse) -> None:
        chosen: dict[int, uxtask.SensorFootprint] = {}
        for f in msg.Footprints:  # one per wavelength band asked: the first usable one
            if f.FootprintResponseID not in chosen and usable_spacing(f) > 0.0:
                chosen[f.FootprintResponseID] = f
        limits = self.lane_width_limits()
        allowed = allowed_area(self, self.request_region())
        passes: dict[tuple, list[Pass]] = {}  # vehicles with the same footprint share lanes
        refused: set[int] = set()
        for oid in sorted(self.options):
            plan = self.options[oid]
            config = plan.extra["vehicle"]
            f = chosen.get(config.ID)
            if f is None:
                if config.ID not in refused:
                    self.error(f"lane spacing is zero: vehicle {config.ID} has no footprint")
                refused.add(config.ID)
                del self.options[oid]
                continue
            spacing = usable_spacing(f)
            if limits is not None:
                spacing = min(max(spacing, limits[0]), limits[1])
            if lane_count(self.boundary, self.heading(), spacing) > MAX_LANES:
                if config.ID not in refused:
                    self.error(f"vehicle {config.ID}: over {MAX_LANES} lanes of {spacing:.1f} m")
                refused.add(config.ID)
                del self.options[oid]
                continue
            legs = self._legs(plan, spacing, f, allowed, passes)
            if not legs:
                self.warn(f"option {oid}: no lane lies in allowed airspace")
                del self.options[oid]
                continue
            plan.legs = legs
            opt = plan.option
            opt.StartLocation, opt.StartHeading = legs[0].StartLocation, legs[0].StartHeading
            opt.EndLocation, opt.EndHeading = legs[-1].EndLocation, legs[-1].EndHeading
            self.request_option_costs(plan, config.ID)

    def _legs(
        self,
        plan: OptionPlan,
        spacing: float,
        f: uxtask.SensorFootprint,
        allowed: BaseGeometry | None,
        cache: dict[tuple, list[Pass]],
    ) -> list[route.RouteConstraints]:
        """The option's corner: OptionID mod 4 as the original numbers them (10 → 2, 11 → 3,
        12 → 0, 13 → 1); 1 and 3 start on the left, 0 and 3 fly their first lane down."""
        k = plan.option.OptionID % CORNERS
        lead, trail = f.HorizontalToLeadingEdge, f.HorizontalToTrailingEdge
        key = (k, spacing, lead, trail)
        if key not in cache:
            cache[key] = corner_passes(
                self.boundary, self.heading(), spacing, lead, trail, k in (1, 3), k in (1, 2)
            )
        return raster_legs(cache[key], allowed, self.context.frame, plan.extra["vehicle"])
