"""ImpactLineSearchTask (extended §3): the LineSearch of §6.2 along a LineOfInterest.

Differences from the CMASI task: the line is the bundled LineOfInterest of LineID, the default
view is 10° off the travel direction (not 45°), the line keeps a point per 50 m (not 200 m), the
offset uses the vehicle's nominal altitude as its height above the line, and the camera keeps
staring at the line while the vehicle flies the option it was given.
"""

from __future__ import annotations

import math

from shapely.geometry import LineString, Point

from services.geometry.finite import non_finite
from services.messages import cmasi, impact, uxnative, uxtask
from services.tasks import task_geometry as geo
from services.tasks.impact_point_search import cost_ms, flyable, on_earth
from services.tasks.line_search import STARE_UPDATE_M, offset_line, polyline_legs, simplify
from services.tasks.payloads import gimbal_ids, has_camera
from services.tasks.task_service import OptionPlan, TaskService, register_task
from services.tasks.zone_limits import allowed_area, inside

SEGMENT_PER_POINT_M = 50.0
DEFAULT_VIEW = (10.0, -60.0)  # (azimuth from the travel direction, elevation), degrees

Point2 = tuple[float, float]


@register_task
class ImpactLineSearchTaskService(TaskService):
    """Options: per group and view angle, the offset line forward and reversed."""

    TYPE_NAME = "ImpactLineSearchTaskService"
    TASK_TYPE = impact.ImpactLineSearchTask

    def __init__(self, context=None, name: str | None = None, task: cmasi.Task | None = None):
        super().__init__(context, name, task)
        self.line: list[Point2] = []  # the LOI in local metres, consecutive repeats dropped
        self.line_3d: LineString | None = None  # (east, north, altitude), for stare altitudes
        self.altitude_type = cmasi.AltitudeType.MSL
        self.unresolved = ""
        self._flying: dict[int, OptionPlan] = {}  # vehicle → the option implemented for it
        self._stared: dict[int, Point2] = {}

    def start(self) -> None:
        """Resolve the line once, from what CreateNewService bundled (§1.1)."""
        super().start()
        self.unresolved = self._resolve()
        if self.unresolved:
            self.error(self.unresolved)

    def _resolve(self) -> str:
        loi = self.lines.get(self.task.LineID)
        if loi is None:
            return f"LineOfInterest {self.task.LineID} (LineID) is unknown; send it before the task"
        if non_finite(loi):
            return f"LineOfInterest {loi.LineID}: {non_finite(loi)} is not a finite number"
        frame = self.context.frame
        pts: list[tuple[float, float, float]] = []
        for p in loi.Line:
            n, e = geo.to_ne(frame, p)
            if not pts or math.dist(pts[-1][:2], (n, e)) > 0.01:
                pts.append((n, e, float(p.Altitude)))
        if len(pts) < 2:
            return f"LineOfInterest {loi.LineID} has {len(pts)} distinct point(s); a line needs 2"
        self.line = [(n, e) for n, e, _ in pts]
        self.line_3d = LineString([(e, n, a) for n, e, a in pts])
        self.altitude_type = loi.Line[0].AltitudeType
        return ""

    def capable(self, config: cmasi.EntityConfiguration) -> bool:
        # as the original, the wanted wavelength bands are not passed on: any camera will do
        return flyable(config) and has_camera(config, [])

    def view_angles(self) -> list[tuple[float, float]]:
        if self.task.ViewAngleList:
            return geo.wedge_samples(self.task.ViewAngleList, -90.0, 10.0)
        return [DEFAULT_VIEW]

    def build_options(self, configs: list[cmasi.EntityConfiguration]) -> None:
        if self.unresolved:
            self.error(f"no options: {self.unresolved}")
            return
        line = simplify(self.line, SEGMENT_PER_POINT_M)
        allowed = allowed_area(self, self.request_region())
        both = "LineSearchOneDirection" not in self.task_options
        for g, group in enumerate(self.speed_groups(configs)):
            height = group[0].NominalAltitude  # above the line: no ground altitude subtracted
            for a, (az, el) in enumerate(self.view_angles()):
                ways = [line, line[::-1]] if both else [line]
                paths = []
                for pts in ways:
                    path = offset_line(pts, az, el, height)
                    paths.append([p for p in path if inside(allowed, *p)])
                if any(len(p) < 2 for p in paths):
                    self.warn(f"view angle {az:g}°/{el:g}°: the offset line lies in keep-out zones")
                    continue
                for pts, path in zip(ways, paths, strict=True):
                    self._add(path, pts, group, (g, a))

    def _add(
        self,
        path: list[Point2],
        line: list[Point2],
        group: list[cmasi.EntityConfiguration],
        key: tuple[int, int],
    ) -> None:
        """One option flying ``path`` (the offset of ``line``, in the same order)."""
        lead = group[0]
        frame = self.context.frame

        def point(p: Point2) -> cmasi.Location3D:
            return geo.location(frame, p, lead.NominalAltitude, lead.NominalAltitudeType)

        legs = polyline_legs(path, point)
        cost = cost_ms(geo.polyline_length(path), lead.NominalSpeed)
        plan = self.add_option(
            legs[0].StartLocation,
            legs[0].StartHeading,
            legs[-1].EndLocation,
            legs[-1].EndHeading,  # also for a 2-point line (the original leaves 0 there)
            [c.ID for c in group],
            cost,
            legs,
            group=key,
        )
        plan.extra = {"path": path, "line": line}

    def adjust_waypoints(
        self,
        waypoints: list[cmasi.Waypoint],
        plan: OptionPlan,
        req: uxtask.TaskImplementationRequest,
    ) -> None:
        """Remember which option this vehicle flies: its camera follows that option's line
        (the original follows the last option implemented, whichever vehicle got it)."""
        self._flying[req.VehicleID] = plan
        self._stared.pop(req.VehicleID, None)

    def stare_point(self, vehicle_id: int, here: Point2) -> Point2:
        """The line point the camera should see: as far along the line as the vehicle is along
        its offset path; the nearest line point if the vehicle flies no option of ours."""
        plan = self._flying.get(vehicle_id)
        if plan is None:
            line = LineString([(e, n) for n, e in self.line])
            near = line.interpolate(line.project(Point(here[1], here[0])))
            return near.y, near.x
        path = LineString([(e, n) for n, e in plan.extra["path"]])
        line = LineString([(e, n) for n, e in plan.extra["line"]])
        progress = path.project(Point(here[1], here[0]), normalized=True)
        at = line.interpolate(progress, normalized=True)
        return at.y, at.x

    def while_active(self, state: cmasi.EntityState, first: bool) -> None:
        """Stare at the line beside the vehicle (re-aimed each 50 m) and record video."""
        config = self.configs.get(state.ID)
        if config is None or not self.line or not on_earth(state.Location):
            return
        frame = self.context.frame
        target = self.stare_point(state.ID, geo.to_ne(frame, state.Location))
        last = self._stared.get(state.ID)
        if not first and last is not None and math.dist(last, target) < STARE_UPDATE_M:
            return
        self._stared[state.ID] = target
        z = self.line_3d.interpolate(self.line_3d.project(Point(target[1], target[0]))).z
        gimbals = gimbal_ids(config)
        stare = cmasi.GimbalStareAction(
            AssociatedTaskList=[self.task_id],
            PayloadID=gimbals[0] if gimbals else 0,
            Starepoint=geo.location(frame, target, z, self.altitude_type),
        )
        self.command(state.ID, [stare])
        if first or last is None:
            self.publish(uxnative.VideoRecord(Record=True))
