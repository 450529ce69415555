"""The geofence: inclusion/exclusion polygons and circles built from an uploaded FENCE list, and the
breach test. Semantics (stated, as autopilots differ): breached when inside any exclusion zone, or
when inclusion zones exist and the aircraft is inside none of them. What a breach does is the
dialect's (sim.dialects): the FENCE_RETURN_POINT is where ArduPlane's FENCE_ACTION 6 (GUIDED)
flies; PX4 stores it but returns home."""

from __future__ import annotations

import math
from dataclasses import dataclass

from sim import items as it
from sim.geo import LocalFrame

Vec = tuple[float, float]


@dataclass(frozen=True)
class Zone:
    """A polygon (vertices in north/east metres) or a circle (centre, radius)."""

    inclusion: bool
    polygon: tuple[Vec, ...] = ()
    centre: Vec = (0.0, 0.0)
    radius: float = 0.0

    def contains(self, p: Vec) -> bool:
        """Point-in-zone test (ray casting for polygons)."""
        if not self.polygon:
            return math.hypot(p[0] - self.centre[0], p[1] - self.centre[1]) <= self.radius
        inside = False
        pts = self.polygon
        j = len(pts) - 1
        for i in range(len(pts)):
            (ni, ei), (nj, ej) = pts[i], pts[j]
            if (ei > p[1]) != (ej > p[1]):
                n_cross = ni + (p[1] - ei) * (nj - ni) / (ej - ei)
                if p[0] < n_cross:
                    inside = not inside
            j = i
        return inside


def check_list(items: list[it.Item]) -> str | None:
    """Why a FENCE list is malformed (a MAV_MISSION_RESULT name), or None."""
    i = 0
    while i < len(items):
        item = items[i]
        if item.command in (it.FENCE_POLYGON_INCLUSION, it.FENCE_POLYGON_EXCLUSION):
            n = int(item.param1)
            if n < 3 or i + n > len(items):
                return "MAV_MISSION_INVALID_PARAM1"
            if any(x.command != item.command or int(x.param1) != n for x in items[i : i + n]):
                return "MAV_MISSION_INVALID_PARAM1"
            i += n
            continue
        if item.command in (it.FENCE_CIRCLE_INCLUSION, it.FENCE_CIRCLE_EXCLUSION):
            if not item.param1 > 0:
                return "MAV_MISSION_INVALID_PARAM1"
        i += 1
    return None


class Fence:
    """Zones, a return point, and breach bookkeeping for FENCE_STATUS."""

    def __init__(self, frame: LocalFrame) -> None:
        self.frame = frame
        self.zones: list[Zone] = []
        self.return_point: tuple[float, float] | None = None  # lat, lon
        self.breached = False
        self.breach_count = 0
        self.breach_time_ms = 0

    def load(self, items: list[it.Item]) -> None:
        """Rebuild the zones from an accepted FENCE list (assumed valid per check_list)."""
        zones: list[Zone] = []
        self.return_point = None
        i = 0
        while i < len(items):
            item = items[i]
            if item.command in (it.FENCE_POLYGON_INCLUSION, it.FENCE_POLYGON_EXCLUSION):
                n = int(item.param1)
                verts = tuple(self.frame.to_ne(x.lat, x.lon) for x in items[i : i + n])
                zones.append(Zone(item.command == it.FENCE_POLYGON_INCLUSION, polygon=verts))
                i += n
                continue
            if item.command in (it.FENCE_CIRCLE_INCLUSION, it.FENCE_CIRCLE_EXCLUSION):
                zones.append(
                    Zone(
                        item.command == it.FENCE_CIRCLE_INCLUSION,
                        centre=self.frame.to_ne(item.lat, item.lon),
                        radius=float(item.param1),
                    )
                )
            elif item.command == it.FENCE_RETURN_POINT:
                self.return_point = (item.lat, item.lon)
            i += 1
        self.zones = zones
        if not zones:
            self.breached = False

    def is_breach(self, p: Vec) -> bool:
        """True when the point violates the fence."""
        if any(not z.inclusion and z.contains(p) for z in self.zones):
            return True
        inclusions = [z for z in self.zones if z.inclusion]
        return bool(inclusions) and not any(z.contains(p) for z in inclusions)

    def update(self, p: Vec, time_ms: int) -> bool:
        """Check the point; True exactly when a new breach starts."""
        breach = bool(self.zones) and self.is_breach(p)
        started = breach and not self.breached
        if started:
            self.breach_count += 1
            self.breach_time_ms = time_ms
        self.breached = breach
        return started
