"""KeepInZone / KeepOutZone boundaries as shapely polygons in the local frame.

Planar coordinates are (x, y) = (east, north) metres, so shapely's counter-clockwise is the usual
map orientation. Every shape is converted so that the planner never cuts the real zone: a Circle
becomes a circumscribed polygon, a Rectangle keeps its rotation, keep-out Padding grows the zone.
"""

from __future__ import annotations

import math

import shapely
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from services.geometry.finite import non_finite
from services.geometry.frame import LocalFrame
from services.messages import cmasi

CIRCLE_SIDES = 24


class ZoneError(ValueError):
    """A zone boundary that cannot become a polygon (missing, degenerate, self-crossing)."""


def to_xy(frame: LocalFrame, loc: cmasi.Location3D) -> tuple[float, float]:
    """(east, north) metres of a Location3D."""
    north, east = frame.to_ne(loc.Latitude, loc.Longitude)
    return east, north


def circumscribed_circle(cx: float, cy: float, radius: float, sides: int = CIRCLE_SIDES) -> Polygon:
    """A regular polygon whose edges are tangent to the circle, so it contains the whole circle."""
    r = radius / math.cos(math.pi / sides)
    pts = [
        (cx + r * math.sin(2 * math.pi * k / sides), cy + r * math.cos(2 * math.pi * k / sides))
        for k in range(sides)
    ]
    return Polygon(pts)


def rectangle(cx: float, cy: float, width: float, height: float, rotation_deg: float) -> Polygon:
    """Width east-west and Height north-south, then rotated clockwise about the centre."""
    th = math.radians(rotation_deg)
    c, s = math.cos(th), math.sin(th)
    corners = []
    for dx, dy in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
        x, y = dx * width / 2.0, dy * height / 2.0
        corners.append((cx + x * c + y * s, cy - x * s + y * c))
    return Polygon(corners)


def boundary_polygon(geom: cmasi.AbstractGeometry | None, frame: LocalFrame) -> Polygon:
    """The polygon of a zone Boundary (Polygon, Circle or Rectangle) in local metres."""
    if isinstance(geom, cmasi.Polygon):
        pts = [to_xy(frame, p) for p in geom.BoundaryPoints]
        if len(pts) < 3:
            raise ZoneError(f"polygon has {len(pts)} boundary points, needs at least 3")
        poly = Polygon(pts)
    elif isinstance(geom, cmasi.Circle):
        if geom.Radius <= 0:
            raise ZoneError(f"circle radius {geom.Radius} is not positive")
        poly = circumscribed_circle(*to_xy(frame, geom.CenterPoint), geom.Radius)
    elif isinstance(geom, cmasi.Rectangle):
        if geom.Width <= 0 or geom.Height <= 0:
            raise ZoneError(f"rectangle {geom.Width} x {geom.Height} m is degenerate")
        poly = rectangle(*to_xy(frame, geom.CenterPoint), geom.Width, geom.Height, geom.Rotation)
    else:
        raise ZoneError(f"unsupported boundary {type(geom).__name__}")
    if not poly.is_valid:
        raise ZoneError(f"boundary is not a simple polygon ({shapely.is_valid_reason(poly)})")
    if poly.area <= 1.0:
        raise ZoneError("boundary encloses less than 1 m²")
    return shapely.geometry.polygon.orient(poly, 1.0)


def grow(poly: BaseGeometry, distance: float) -> BaseGeometry:
    """Offset outward (negative: inward) with mitred corners: never cuts a corner of the zone and
    keeps the vertex count of the original."""
    if distance == 0:
        return poly
    return poly.buffer(distance, join_style="mitre", mitre_limit=10.0)


def zone_polygon(zone: cmasi.AbstractZone, frame: LocalFrame) -> Polygon:
    """The area a zone forbids (keep-out, grown by its Padding) or allows (keep-in, as given)."""
    bad = non_finite(zone)
    if bad:
        raise ZoneError(f"{bad} is not a finite number")
    poly = boundary_polygon(zone.Boundary, frame)
    if isinstance(zone, cmasi.KeepOutZone) and zone.Padding > 0:
        poly = grow(poly, float(zone.Padding))
    return poly
