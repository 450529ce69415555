"""PatternSearchTask (extended §5): a Spiral, Sector or Sweep pattern around a search point,
sized by the task's Extent and spaced by the camera footprint.

- Spiral: the camera's aim point spirals out from the centre, 0.9 lane spacings per turn, until
  it is past the Extent; the vehicle flies the same spiral but never closer to the centre than
  SpiralCenterRadius_m (TaskOption, 200 m), the camera staring inward at the aim point.
- Sector: straight passes through the centre, α = spacing/Extent apart, alternating direction.
- Sweep: parallel north-south lanes across the square of side 2·Extent about the centre (the
  original plans nothing for it and then names an option it never sends).

Every vehicle of the request gets an option (the original only the first of each speed group);
the route planner costs the legs, so that keep-out zones count, and routes the turns.
"""

from __future__ import annotations

import math

from shapely.geometry import LineString, Point
from shapely.geometry.base import BaseGeometry

from services.messages import cmasi, impact, route, uxnative, uxtask
from services.tasks import task_geometry as geo
from services.tasks.angled_area_search import (
    ELEVATION_DEG,
    MAX_LANES,
    Pass,
    Point2,
    raster_legs,
    usable_spacing,
)
from services.tasks.area_search import lane_passes
from services.tasks.impact_point_search import (
    check_search_location,
    flyable,
    on_earth,
    search_location,
)
from services.tasks.line_search import STARE_UPDATE_M
from services.tasks.payloads import gimbal_ids, has_camera
from services.tasks.task_service import OptionPlan, TaskService, register_task
from services.tasks.zone_limits import allowed_area, inside

Pattern = impact.AreaSearchPattern
SPIRAL_STEP_M = 50.0  # aim point travel between waypoints, and the first turn's radius
SPIRAL_CENTRE_RADIUS_M = 200.0
MAX_SPIRAL_POINTS = 5000
CAMERA_ELEVATION_DEG = -80.0  # Sector and Sweep: the camera looks nearly straight down


def spiral(
    centre: Point2, extent: float, spacing: float, centre_radius: float
) -> tuple[list[Point2], list[Point2]]:
    """(waypoints, aim points) of the spiral, counter-clockwise from east of the centre.

    The aim point's radius grows by 0.45·spacing per half turn; successive aim points are 50 m
    apart along it. Empty lists if it would take more than MAX_SPIRAL_POINTS waypoints."""
    waypoints: list[Point2] = []
    aims: list[Point2] = []
    theta, r_prev = 0.0, 0.0
    while r_prev <= extent + 0.55 * spacing:
        r = SPIRAL_STEP_M if not aims else 0.45 * spacing * (1.0 + theta / math.pi)
        rho = max(r, centre_radius)
        s, c = math.sin(theta), math.cos(theta)
        aims.append((centre[0] + r * s, centre[1] + r * c))
        waypoints.append((centre[0] + rho * s, centre[1] + rho * c))
        if len(waypoints) > MAX_SPIRAL_POINTS:
            return [], []
        theta += SPIRAL_STEP_M / r
        r_prev = r
    return waypoints, aims


def sector_passes(
    centre: Point2, extent: float, spacing: float, lead: float, trail: float
) -> list[Pass]:
    """Passes through the centre at θ = 0, α, 2α… (α = spacing/extent, so neighbours are one
    spacing apart at the Extent), alternating direction so each turn stays at the rim."""
    alpha = spacing / extent
    out: list[Pass] = []
    k = 0
    while k * alpha < math.pi - alpha / 2.0:
        theta = k * alpha
        un, ue = math.sin(theta), math.cos(theta)
        if k % 2 == 0:
            a = (centre[0] - (extent + lead) * un, centre[1] - (extent + lead) * ue)
            b = (centre[0] + (extent - trail) * un, centre[1] + (extent - trail) * ue)
        else:
            a = (centre[0] + (extent + lead) * un, centre[1] + (extent + lead) * ue)
            b = (centre[0] - (extent - trail) * un, centre[1] - (extent - trail) * ue)
        out.append((a, b, geo.bearing_deg(a, b)))
        k += 1
    return out


def sweep_passes(
    centre: Point2, extent: float, spacing: float, lead: float, trail: float
) -> list[Pass]:
    """North-south lanes over the square of side 2·extent about the point: as many lanes as it
    takes, centred on it, for the swaths to reach both sides (lanes laid from one side, as the
    area raster does, can leave up to half a spacing unseen at the other)."""
    n, e = centre
    half = max(1, math.ceil(2.0 * extent / spacing - 1e-9)) * spacing / 2.0
    box = [(n + extent, e - half), (n + extent, e + half)]
    box += [(n - extent, e + half), (n - extent, e - half)]
    return lane_passes(box, 0.0, spacing, lead, trail)


def aim_point(waypoints: list[Point2], aims: list[Point2], here: Point2) -> Point2:
    """Where the camera looks from ``here``: the vehicle projected on the waypoint path, at the
    same fraction of the matching aim-point segment."""
    path = LineString([(e, n) for n, e in waypoints])
    along = path.project(Point(here[1], here[0]))
    for k in range(len(waypoints) - 1):
        seg = math.dist(waypoints[k], waypoints[k + 1])
        if along <= seg or k == len(waypoints) - 2:
            t = min(max(along / seg, 0.0), 1.0) if seg > 0.0 else 0.0
            a, b = aims[k], aims[k + 1]
            return a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])
        along -= seg
    return aims[0]


@register_task
class PatternSearchTaskService(TaskService):
    """One pattern option per vehicle, costed by the route planner."""

    TYPE_NAME = "PatternSearchTaskService"
    TASK_TYPE = impact.PatternSearchTask

    def __init__(self, context=None, name: str | None = None, task: cmasi.Task | None = None):
        super().__init__(context, name, task)
        self.search_location: cmasi.Location3D | None = None
        self.unresolved = ""
        self._flying: dict[int, OptionPlan] = {}  # vehicle → the option implemented for it
        self._stared: dict[int, Point2] = {}

    def check_task(self, task: impact.PatternSearchTask) -> str | None:
        if task.Extent < 0.0:
            return f"Extent {task.Extent:g} m is negative"
        return check_search_location(task) or None

    def start(self) -> None:
        """Resolve the point once, from what CreateNewService bundled (§1.1)."""
        super().start()
        self.search_location, self.unresolved = search_location(self.task, self.points)
        if self.unresolved:
            self.error(self.unresolved)

    def capable(self, config: cmasi.EntityConfiguration) -> bool:
        return flyable(config) and has_camera(
            config, self.task.DesiredWavelengthBands, on_gimbal=True
        )

    def centre_radius(self) -> float:
        text = self.task_options.get("SpiralCenterRadius_m", "").strip()
        try:
            value = float(text) if text else 0.0
        except ValueError:
            self.warn(f"TaskOption SpiralCenterRadius_m='{text}' is not a number; ignored")
            value = 0.0
        return value if math.isfinite(value) and value > 0.0 else SPIRAL_CENTRE_RADIUS_M

    def build_options(self, configs: list[cmasi.EntityConfiguration]) -> None:
        if self.unresolved:
            self.error(f"no options: {self.unresolved}")
            return
        pattern = self.task.Pattern
        if pattern != Pattern.Spiral and self.task.Extent <= 0.0:
            self.error(f"no options: a {pattern.name} pattern needs an Extent > 0")
            return
        blank = cmasi.Location3D()
        gsd = self.task.GroundSampleDistance
        requests = []
        for group in self.speed_groups(configs):
            for config in group:
                plan = self.add_option(blank, 0.0, blank, 0.0, [config.ID])
                plan.extra = {"vehicle": config}
                requests.append(
                    uxtask.FootprintRequest(
                        FootprintRequestID=plan.option.OptionID,
                        VehicleID=config.ID,
                        EligibleWavelengths=list(self.task.DesiredWavelengthBands),
                        GroundSampleDistances=[gsd] if gsd >= 0.01 else [],
                        ElevationAngles=[math.radians(ELEVATION_DEG)],
                    )
                )
        self.request_footprints(requests, self._on_footprint_response)

    def _on_footprint_response(self, msg: uxtask.SensorFootprintResponse) -> None:
        chosen: dict[int, uxtask.SensorFootprint] = {}
        for f in msg.Footprints:  # one per wavelength band asked: the first usable one
            if f.FootprintResponseID not in chosen and usable_spacing(f) > 0.0:
                chosen[f.FootprintResponseID] = f
        allowed = allowed_area(self, self.request_region())
        for oid in sorted(self.options):
            plan = self.options[oid]
            vid = plan.extra["vehicle"].ID
            f = chosen.get(oid)
            legs = self._legs(plan, f, allowed) if f is not None else []
            if not legs:
                why = "no footprint" if f is None else "no pattern leg in allowed airspace"
                self.warn(f"option {oid} (vehicle {vid}): {why}; dropped")
                del self.options[oid]
                continue
            plan.legs = legs
            opt = plan.option
            opt.StartLocation, opt.StartHeading = legs[0].StartLocation, legs[0].StartHeading
            opt.EndLocation, opt.EndHeading = legs[-1].EndLocation, legs[-1].EndHeading
            self.request_option_costs(plan, vid)

    def _legs(
        self, plan: OptionPlan, f: uxtask.SensorFootprint, allowed: BaseGeometry | None
    ) -> list[route.RouteConstraints]:
        """The option's on-task legs for its vehicle's footprint (RouteIDs from 2)."""
        frame = self.context.frame
        config = plan.extra["vehicle"]
        centre = geo.to_ne(frame, self.search_location)
        extent = float(self.task.Extent)
        spacing = usable_spacing(f)
        lead, trail = f.HorizontalToLeadingEdge, f.HorizontalToTrailingEdge
        if self.task.Pattern == Pattern.Spiral:
            return self._spiral_legs(plan, centre, extent, spacing, allowed)
        if 2.0 * extent / spacing > MAX_LANES:
            self.warn(f"option {plan.option.OptionID}: over {MAX_LANES} passes of {spacing:.1f} m")
            return []
        if self.task.Pattern == Pattern.Sector:
            passes = sector_passes(centre, extent, spacing, lead, trail)
        else:
            passes = sweep_passes(centre, extent, spacing, lead, trail)
        return raster_legs(passes, allowed, frame, config)

    def _spiral_legs(
        self,
        plan: OptionPlan,
        centre: Point2,
        extent: float,
        spacing: float,
        allowed: BaseGeometry | None,
    ) -> list[route.RouteConstraints]:
        """Straight legs between the spiral's waypoints; waypoints in keep-out zones (or out of
        the keep-ins) are left out and the planner routes round them."""
        waypoints, aims = spiral(centre, extent, spacing, self.centre_radius())
        if not waypoints:
            self.warn(
                f"option {plan.option.OptionID}: a spiral of {spacing:.1f} m spacing out to "
                f"{extent:g} m takes over {MAX_SPIRAL_POINTS} waypoints"
            )
        kept = [(w, a) for w, a in zip(waypoints, aims, strict=True) if inside(allowed, *w)]
        plan.extra["waypoints"] = [w for w, _ in kept]
        plan.extra["aims"] = [a for _, a in kept]
        config = plan.extra["vehicle"]
        frame = self.context.frame

        def point(p: Point2) -> cmasi.Location3D:
            return geo.location(frame, p, config.NominalAltitude, config.NominalAltitudeType)

        legs = []
        for k, ((a, _), (b, _)) in enumerate(zip(kept, kept[1:], strict=False)):
            h = geo.bearing_deg(a, b)
            legs.append(
                route.RouteConstraints(
                    RouteID=k + 2,
                    StartLocation=point(a),
                    StartHeading=h,
                    UseStartHeading=False,
                    EndLocation=point(b),
                    EndHeading=h,
                    UseEndHeading=False,
                )
            )
        return legs

    def adjust_waypoints(
        self,
        waypoints: list[cmasi.Waypoint],
        plan: OptionPlan,
        req: uxtask.TaskImplementationRequest,
    ) -> None:
        """Remember which option this vehicle flies: the camera follows that option's pattern
        (the original follows the last spiral implemented, whichever vehicle got it)."""
        self._flying[req.VehicleID] = plan
        self._stared.pop(req.VehicleID, None)

    def while_active(self, state: cmasi.EntityState, first: bool) -> None:
        """Spiral: stare at the aim point matching the vehicle's place on the spiral (re-aimed
        each 50 m); Sector/Sweep: look down ahead. Video records from the first state on."""
        config = self.configs.get(state.ID)
        if config is None or self.search_location is None or not on_earth(state.Location):
            return
        gimbals = gimbal_ids(config)
        payload = gimbals[0] if gimbals else 0
        actions: list[cmasi.VehicleAction] = []
        if first:
            actions += self._stream_action(config)
        plan = self._flying.get(state.ID)
        if plan is not None and "aims" in plan.extra:
            frame = self.context.frame
            here = geo.to_ne(frame, state.Location)
            target = aim_point(plan.extra["waypoints"], plan.extra["aims"], here)
            last = self._stared.get(state.ID)
            if first or last is None or math.dist(last, target) >= STARE_UPDATE_M:
                self._stared[state.ID] = target
                where = self.search_location
                actions.append(
                    cmasi.GimbalStareAction(
                        AssociatedTaskList=[self.task_id],
                        PayloadID=payload,
                        Starepoint=geo.location(frame, target, where.Altitude, where.AltitudeType),
                    )
                )
        elif first:
            actions.append(
                cmasi.GimbalAngleAction(
                    AssociatedTaskList=[self.task_id],
                    PayloadID=payload,
                    Azimuth=0.0,
                    Elevation=CAMERA_ELEVATION_DEG,
                )
            )
        if actions:
            self.command(state.ID, actions)
        if first:
            self.publish(uxnative.VideoRecord(Record=True))

    def _stream_action(self, config: cmasi.EntityConfiguration) -> list[cmasi.VehicleAction]:
        """Switch the video stream to the camera of the first wanted band, if one was asked
        for (per vehicle; the original does it once for the whole service)."""
        bands = self.task.DesiredWavelengthBands
        if not bands:
            return []
        for p in config.PayloadConfigurationList:
            if isinstance(p, cmasi.CameraConfiguration) and p.SupportedWavelengthBand == bands[0]:
                return [
                    cmasi.VideoStreamAction(
                        AssociatedTaskList=[self.task_id], VideoStreamID=0, ActiveSensor=p.PayloadID
                    )
                ]
        return []
