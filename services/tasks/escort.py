"""EscortTask (uxas-tasks-extended §8): stay a standoff ahead of (+) or behind (−) a supported
entity along the route it follows.

The route is, in order of preference: the LineOfInterest the task names (RouteID), the supported
entity's current mission (MissionCommand, AutomationResponse or FollowPathCommand, in flight
order), the task's PrescribedWaypoints, or the LineOfInterest nearest to the entity, turned to run
the way it moves. LineOfInterest updates reach the running task. Differences from the original:
a standoff counts as zero only when |Standoff| < 0.1 m (the original's integer ``abs`` makes that
about 1 m), a stopped entity's position along a line is its true arc length (the original counts
segments twice), and a line is also turned when no segment runs the entity's way.
"""

from __future__ import annotations

import math

from services.messages import cmasi, impact
from services.tasks import task_geometry as geo
from services.tasks.dynamic_task import DynamicTaskService
from services.tasks.task_service import register_task

NE = tuple[float, float]
ZERO_STANDOFF_M = 0.1
MOVING_MPS = 1.0  # slower than this the entity's heading says nothing about its way
BACKWARD_M = -0.01  # standoffs below this are behind the entity


def _closest_on_segment(p: NE, a: NE, b: NE) -> tuple[NE, float, float]:
    """(closest point, its distance to p, its fraction along a→b)."""
    dn, de = b[0] - a[0], b[1] - a[1]
    length2 = dn * dn + de * de
    t = 0.0 if length2 == 0.0 else ((p[0] - a[0]) * dn + (p[1] - a[1]) * de) / length2
    t = min(max(t, 0.0), 1.0)
    q = (a[0] + t * dn, a[1] + t * de)
    return q, math.dist(p, q), t


def _heading_gap(a: float, b: float) -> float:
    """Angle between two headings, 0..180°."""
    d = abs(geo.norm_deg(a) - geo.norm_deg(b))
    return min(d, 360.0 - d)


def _aligned(path: list[NE], k: int, heading: float | None) -> bool:
    """Segment k runs within 90° of ``heading`` (None: any segment)."""
    return heading is None or _heading_gap(geo.bearing_deg(path[k], path[k + 1]), heading) <= 90.0


def nearest_segment(path: list[NE], p: NE, heading: float | None) -> tuple[NE, int, int] | None:
    """(closest point, start index, end index) over the segments aligned with ``heading``."""
    best = None
    for k in range(len(path) - 1):
        if not _aligned(path, k, heading):
            continue
        q, d, _ = _closest_on_segment(p, path[k], path[k + 1])
        if best is None or d < best[0]:
            best = (d, q, k)
    return None if best is None else (best[1], best[2], best[2] + 1)


def along(points: list[NE], distance: float) -> NE:
    """The point ``distance`` metres along a polyline; its last point if it is shorter."""
    run = 0.0
    for a, b in zip(points, points[1:], strict=False):
        step = math.dist(a, b)
        if step > 0.0 and run + step >= distance:
            f = (distance - run) / step
            return (a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]))
        run += step
    return points[-1]


def standoff_point(path: list[NE], p: NE, heading: float, speed: float, standoff: float) -> NE:
    """Steps 3–4 of §8: from the closest point of the path (on a segment running the entity's
    way when it moves), walk ``standoff`` metres forward along the path, or back if negative."""
    if not path:
        return p
    found = nearest_segment(path, p, geo.norm_deg(heading) if speed >= MOVING_MPS else None)
    start, a, b = found if found is not None else (p, 0, 0)
    if standoff >= BACKWARD_M:
        return along([start, *path[b:]], standoff)
    return along([start, *path[a::-1]], -standoff)


def arc_position(path: list[NE], p: NE) -> float:
    """Arc length from the path's start to its point closest to p."""
    best, run, best_at = math.inf, 0.0, 0.0
    for a, b in zip(path, path[1:], strict=False):
        _, d, t = _closest_on_segment(p, a, b)
        if d < best:
            best, best_at = d, run + t * math.dist(a, b)
        run += math.dist(a, b)
    return best_at


def oriented_line(line: list[NE], p: NE, heading: float, speed: float) -> list[NE]:
    """A line of interest turned to run the entity's way: when it moves, towards the side of
    the segments aligned with its heading that are nearest; when stopped, towards the line's
    longer remaining part (reversed when the entity is past its middle)."""
    if len(line) < 2:
        return line
    reverse = line[::-1]
    if speed < MOVING_MPS:
        past_half = arc_position(line, p) > geo.polyline_length(line) / 2.0
        return reverse if past_half else line
    h = geo.norm_deg(heading)
    fwd, back = nearest_segment(line, p, h), nearest_segment(reverse, p, h)
    d_fwd = math.dist(p, fwd[0]) if fwd else math.inf
    d_back = math.dist(p, back[0]) if back else math.inf
    return reverse if d_back < d_fwd else line


def polyline_distance(line: list[NE], p: NE) -> float:
    if len(line) == 1:
        return math.dist(line[0], p)
    return min(_closest_on_segment(p, a, b)[1] for a, b in zip(line, line[1:], strict=False))


def flight_order(mission: cmasi.MissionCommand) -> list[cmasi.Waypoint]:
    """The mission's waypoints from FirstWaypoint along NextWaypoint (list order if that chain
    does not hold them all together)."""
    listed = list(mission.WaypointList)
    by_number = {wp.Number: wp for wp in listed}
    if len(by_number) != len(listed) or not listed:
        return listed
    number = mission.FirstWaypoint if mission.FirstWaypoint in by_number else listed[0].Number
    out: list[cmasi.Waypoint] = []
    seen: set[int] = set()
    while number in by_number and number not in seen:
        seen.add(number)
        out.append(by_number[number])
        number = by_number[number].NextWaypoint
    return out if len(out) >= 2 else listed


@register_task
class EscortTaskService(DynamicTaskService):
    """Options and re-plans at the standoff point on the supported entity's route."""

    TYPE_NAME = "EscortTaskService"
    TASK_TYPE = impact.EscortTask

    @property
    def supported_id(self) -> int:
        return self.task.SupportedEntityID

    def non_participants(self) -> set[int]:
        return {self.supported_id}  # an entity does not escort itself

    def start(self) -> None:
        super().start()
        self.on(impact.LineOfInterest, lambda m: self.lines.__setitem__(m.LineID, m))
        self.on(cmasi.FollowPathCommand, self._on_follow_path)
        if self.supported_id not in self.states:
            self.warn(f"no state of supported entity {self.supported_id} yet; no options until one")

    def _on_follow_path(self, msg: cmasi.FollowPathCommand) -> None:
        self._remember_mission(
            cmasi.MissionCommand(
                CommandID=msg.CommandID,
                VehicleID=msg.VehicleID,
                WaypointList=list(msg.WaypointList),
                FirstWaypoint=msg.FirstWaypoint,
            )
        )

    def route_ne(self, here: tuple[float, float]) -> list[tuple[float, float]] | None:
        """The supported entity's route in (north, east); None if the named line is unknown."""
        frame = self.context.frame
        task = self.task
        if task.RouteID != 0:
            line = self.lines.get(task.RouteID)
            return None if line is None else [geo.to_ne(frame, p) for p in line.Line]
        mission = self.missions.get(self.supported_id)
        if mission is not None and mission.WaypointList:
            return [geo.to_ne(frame, wp) for wp in flight_order(mission)]
        if task.PrescribedWaypoints:
            return [geo.to_ne(frame, wp) for wp in task.PrescribedWaypoints]
        lines = [
            [geo.to_ne(frame, p) for p in self.lines[k].Line]
            for k in sorted(self.lines)
            if self.lines[k].Line
        ]
        if not lines:
            return None
        nearest = min(lines, key=lambda line: polyline_distance(line, here))
        state = self.states[self.supported_id]
        return oriented_line(nearest, here, state.Heading, state.Groundspeed)

    def target(self, state: cmasi.EntityState) -> cmasi.Location3D | None:
        """The point ``StandoffDistance`` ahead of (behind) the supported entity on its route;
        the same for every vehicle."""
        supported = self.states.get(self.supported_id)
        if supported is None:
            return None
        where = supported.Location
        standoff = float(self.task.StandoffDistance)
        if abs(standoff) < ZERO_STANDOFF_M:
            return where
        frame = self.context.frame
        here = geo.to_ne(frame, where)
        path = self.route_ne(here)
        if not path:
            return where
        n, e = standoff_point(path, here, supported.Heading, supported.Groundspeed, standoff)
        lat, lon = frame.to_latlon(n, e)
        return cmasi.Location3D(
            Latitude=lat, Longitude=lon, Altitude=where.Altitude, AltitudeType=where.AltitudeType
        )
