"""MoveOut (uxas-tasks-extended §1.2): nudge a task point out of keep-out zones.

ImpactPointSearch moves its loiter point, and the dynamic tasks (Watch, Escort, CommRelay) move
their target, so that a vehicle circling there with a loiter ``ring`` stays clear of every
keep-out zone: a point inside a zone goes ``offset`` metres beyond the nearest boundary point, a
point whose ring would touch a zone goes ``offset`` metres out from it.

Differences from the original, on purpose: zones are taken in ZoneID order (the original iterates
a hash map), a circle is the circumscribed polygon every other service uses, the ring is the true
circle (not a 20-gon) and keep-out Padding counts, since it is part of the forbidden airspace.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from shapely.geometry import Point
from shapely.geometry.base import BaseGeometry
from shapely.ops import nearest_points

from services.geometry.frame import LocalFrame
from services.geometry.zones import ZoneError, zone_polygon
from services.messages import cmasi

TOUCH_M = 0.1


def keep_out_polygons(
    zones: Iterable[cmasi.AbstractZone], frame: LocalFrame
) -> list[tuple[int, BaseGeometry]]:
    """(ZoneID, polygon in (east, north) metres) of each usable keep-out zone, by ZoneID.

    Zones whose boundary cannot become a polygon are skipped: the validator and the route
    planner report them."""
    out = []
    for z in sorted(zones, key=lambda z: z.ZoneID):
        if not isinstance(z, cmasi.KeepOutZone):
            continue
        try:
            out.append((z.ZoneID, zone_polygon(z, frame)))
        except ZoneError:
            continue
    return out


def move_out_ne(
    north: float,
    east: float,
    polygons: Iterable[tuple[int, BaseGeometry]] | Iterable[BaseGeometry],
    ring_m: float,
    offset_m: float,
) -> tuple[float, float]:
    """The (north, east) point moved out of the first zone it is inside or whose ring it touches;
    unchanged when it is clear of all of them."""
    p = Point(east, north)
    for entry in polygons:
        poly = entry[1] if isinstance(entry, tuple) else entry
        boundary = poly.exterior
        b = nearest_points(boundary, p)[0]
        if poly.contains(p):
            direction = (b.x - p.x, b.y - p.y)  # towards the boundary and beyond it
        elif p.distance(boundary) < max(ring_m, 0.0) + TOUCH_M:
            direction = (p.x - b.x, p.y - b.y)  # away from the boundary
        else:
            continue
        length = math.hypot(*direction)
        if length < 1e-9:  # exactly on the boundary: go out along the outward normal
            far = Point(b.x + 1e-3, b.y)
            direction = (1.0, 0.0) if not poly.contains(far) else (-1.0, 0.0)
            length = 1.0
        ux, uy = direction[0] / length, direction[1] / length
        return b.y + offset_m * uy, b.x + offset_m * ux
    return north, east


def move_out(
    location: cmasi.Location3D,
    polygons: Iterable[tuple[int, BaseGeometry]],
    ring_m: float,
    offset_m: float,
    frame: LocalFrame,
) -> cmasi.Location3D:
    """A copy of ``location`` moved out as :func:`move_out_ne` says (altitude kept)."""
    n, e = frame.to_ne(location.Latitude, location.Longitude)
    n2, e2 = move_out_ne(n, e, list(polygons), ring_m, offset_m)
    lat, lon = frame.to_latlon(n2, e2)
    if (n2, e2) == (n, e):
        lat, lon = location.Latitude, location.Longitude
    return cmasi.Location3D(
        Latitude=lat,
        Longitude=lon,
        Altitude=location.Altitude,
        AltitudeType=location.AltitudeType,
    )


def r25(speed_mps: float) -> float:
    """The loiter radius the original derives from a speed: the 25° bank turn radius, rounded up
    to 100 m (22 m/s gives 200 m)."""
    if speed_mps <= 0:
        return 0.0
    radius = speed_mps**2 / (9.80665 * math.tan(math.radians(25.0)))
    return math.ceil(radius / 100.0) * 100.0
