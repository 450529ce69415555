"""LineSearchTask (§6.2): fly beside a line so the camera, at its view angle, looks along it.

Per speed/altitude group and view angle: the line is simplified, offset to where the vehicle must
be for the camera to see it, and flown forward and reversed (two options, one ``+( )``).
"""

from __future__ import annotations

import math
from collections.abc import Callable

from shapely.geometry import LineString, Point

from services.messages import cmasi, route
from services.tasks import task_geometry as geo
from services.tasks.payloads import gimbal_ids, has_camera
from services.tasks.task_service import TaskService, register_task
from services.tasks.zone_limits import allowed_area, inside

SEGMENT_PER_POINT_M = 200.0
STARE_UPDATE_M = 50.0

Point2 = tuple[float, float]


def _deviation(a: Point2, p: Point2, b: Point2) -> float:
    """Distance of p from the chord a–b."""
    ab = math.dist(a, b)
    if ab < 1e-9:
        return math.dist(a, p)
    return abs((b[0] - a[0]) * (a[1] - p[1]) - (a[0] - p[0]) * (b[1] - a[1])) / ab


def simplify(points: list[Point2], per_point_m: float = SEGMENT_PER_POINT_M) -> list[Point2]:
    """Drop collinear points, then the least-deviating interior points until at most one point
    per ``per_point_m`` of line (at least the two ends) remain."""
    pts = [
        p
        for k, p in enumerate(points)
        if k in (0, len(points) - 1) or _deviation(points[k - 1], p, points[k + 1]) > 0.01
    ]
    keep = max(2, int(geo.polyline_length(pts) / per_point_m))
    while len(pts) > keep:
        k = min(range(1, len(pts) - 1), key=lambda i: _deviation(pts[i - 1], pts[i], pts[i + 1]))
        del pts[k]
    return pts


def offset_line(
    points: list[Point2], azimuth_deg: float, elevation_deg: float, height: float
) -> list[Point2]:
    """Where the vehicle flies for a camera at (azimuth from the travel direction, elevation) to
    look at the line: ``d = height / tan|el|`` away, behind by d·cos(az) and to the side opposite
    the look direction by d·sin(az)."""
    el = abs(elevation_deg)
    d = 0.0 if el < 1.0 or el > 89.0 else height / math.tan(math.radians(el))
    if d <= 0.0:
        return list(points)
    az = math.radians(azimuth_deg)
    side, back = d * math.sin(az), d * math.cos(az)
    if abs(side) > 1e-6:
        shifted = LineString([(e, n) for n, e in points]).offset_curve(side, join_style="mitre")
        if shifted.geom_type != "LineString" or shifted.is_empty:
            return list(points)
        pts = [(n, e) for e, n in shifted.coords]
    else:
        pts = list(points)
    out = []
    for k, p in enumerate(pts):
        a, b = pts[max(k - 1, 0)], pts[min(k + 1, len(pts) - 1)]
        length = math.dist(a, b) or 1.0
        out.append((p[0] - back * (b[0] - a[0]) / length, p[1] - back * (b[1] - a[1]) / length))
    return out


def polyline_legs(
    path: list[Point2], point: Callable[[Point2], cmasi.Location3D]
) -> list[route.RouteConstraints]:
    """One straight route constraint per segment of ``path``, RouteIDs from 2, each along its
    own bearing (headings not held: the planner flies it as the line goes)."""
    return [
        route.RouteConstraints(
            RouteID=k + 2,
            StartLocation=point(a),
            StartHeading=geo.bearing_deg(a, b),
            UseStartHeading=False,
            EndLocation=point(b),
            EndHeading=geo.bearing_deg(a, b),
            UseEndHeading=False,
        )
        for k, (a, b) in enumerate(zip(path, path[1:], strict=False))
    ]


@register_task
class CmasiLineSearchTaskService(TaskService):
    """Options: per group and view angle, the offset line forward and reversed."""

    TYPE_NAME = "CmasiLineSearchTaskService"
    TASK_TYPE = cmasi.LineSearchTask

    def __init__(self, context=None, name: str | None = None, task: cmasi.Task | None = None):
        super().__init__(context, name, task)
        self._stared: dict[int, Point2] = {}

    def check_task(self, task: cmasi.LineSearchTask) -> str | None:
        pts = geo.distinct_points([geo.to_ne(self.context.frame, p) for p in task.PointList])
        if len(pts) < 2:
            return f"PointList has {len(pts)} distinct point(s); a line needs at least 2"
        return None

    def capable(self, config: cmasi.EntityConfiguration) -> bool:
        return has_camera(config, self.task.DesiredWavelengthBands)

    def view_angles(self) -> list[tuple[float, float]]:
        if self.task.ViewAngleList:
            return geo.wedge_samples(self.task.ViewAngleList, -90.0, 10.0)
        return [(45.0, -60.0)]

    def line(self) -> list[Point2]:
        frame = self.context.frame
        return geo.distinct_points([geo.to_ne(frame, p) for p in self.task.PointList])

    def build_options(self, configs: list[cmasi.EntityConfiguration]) -> None:
        ground = min(p.Altitude for p in self.task.PointList)
        line = simplify(self.line())
        allowed = allowed_area(self, self.request_region())
        both = "LineSearchOneDirection" not in self.task_options
        for g, group in enumerate(self.speed_groups(configs)):
            lead = group[0]
            for a, (az, el) in enumerate(self.view_angles()):
                for forward in (True, False) if both else (True,):
                    pts = line if forward else line[::-1]
                    path = offset_line(pts, az, el, lead.NominalAltitude - ground)
                    path = [p for p in path if inside(allowed, *p)]
                    if len(path) < 2:
                        self.warn(f"view angle {az}°/{el}°: the offset line lies in keep-out zones")
                        continue
                    self._add(path, group, (g, a))

    def _add(self, path: list[Point2], group: list[cmasi.EntityConfiguration], key: tuple) -> None:
        lead = group[0]
        frame = self.context.frame

        def point(p: Point2) -> cmasi.Location3D:
            return geo.location(frame, p, lead.NominalAltitude, lead.NominalAltitudeType)

        legs = polyline_legs(path, point)
        speed = lead.NominalSpeed
        cost = int(geo.polyline_length(path) / speed * 1000.0) if speed > 0 else 0
        self.add_option(
            legs[0].StartLocation,
            legs[0].StartHeading,
            legs[-1].EndLocation,
            legs[-1].EndHeading,
            [c.ID for c in group],
            cost,
            legs,
            group=key,
        )

    def while_active(self, state: cmasi.EntityState, first: bool) -> None:
        """Stare at the point of the line nearest the vehicle, updated as it moves along."""
        config = self.configs.get(state.ID)
        if config is None:
            return
        here = geo.to_ne(self.context.frame, state.Location)
        line = LineString([(e, n) for n, e in self.line()])
        near = line.interpolate(line.project(Point(here[1], here[0])))
        target = (near.y, near.x)
        last = self._stared.get(state.ID)
        if not first and last is not None and math.dist(last, target) < STARE_UPDATE_M:
            return
        self._stared[state.ID] = target
        gimbals = gimbal_ids(config)
        stare = cmasi.GimbalStareAction(
            AssociatedTaskList=[self.task_id],
            PayloadID=gimbals[-1] if gimbals else 0,
            Starepoint=geo.location(
                self.context.frame,
                target,
                min(p.Altitude for p in self.task.PointList),
                cmasi.AltitudeType.MSL,
            ),
        )
        self.command(state.ID, [stare])
