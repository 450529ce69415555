"""Planar helpers the tasks share: heading sampling (§6), bearings, and search-area boundaries.

All positions are (north, east) metres in the scenario's LocalFrame; headings are degrees
clockwise from north.
"""

from __future__ import annotations

import math

from services.geometry.frame import LocalFrame
from services.messages import cmasi

HEADING_STEP_DEG = 22.5
_TOL = 1e-9


def norm_deg(heading: float) -> float:
    """A heading in [0, 360)."""
    h = math.fmod(heading, 360.0)
    if h < 0.0:
        h += 360.0
    return 0.0 if abs(h - 360.0) < 1e-9 else h


def bearing_deg(a: tuple[float, float], b: tuple[float, float]) -> float:
    """Heading from a to b, in [0, 360)."""
    return norm_deg(math.degrees(math.atan2(b[1] - a[1], b[0] - a[0])))


def all_headings() -> list[float]:
    """The 16 default approach headings 0, 22.5, …, 337.5."""
    return [k * HEADING_STEP_DEG for k in range(16)]


def _sweep(centre: float, extent: float) -> list[float]:
    lo, hi = centre - extent / 2.0, centre + extent / 2.0
    out, k = [], 0
    while lo + k * HEADING_STEP_DEG <= hi + _TOL:
        out.append(lo + k * HEADING_STEP_DEG)
        k += 1
    return out or [centre]


def wedge_samples(
    wedges: list[cmasi.Wedge], el_min: float, el_max: float
) -> list[tuple[float, float]]:
    """(azimuth, elevation) degree pairs of every wedge, 22.5° apart, elevation clamped."""
    pairs: list[tuple[float, float]] = []
    for w in wedges:
        centre = norm_deg(w.AzimuthCenterline)
        for az in _sweep(centre, abs(w.AzimuthExtent)):
            for el in _sweep(w.VerticalCenterline, abs(w.VerticalExtent)):
                pairs.append((az, min(max(el, el_min), el_max)))
    return pairs


def missing(loc: cmasi.Location3D | None) -> bool:
    """A location that was not given: absent, or the reader's default at exactly (0°, 0°)."""
    return loc is None or (loc.Latitude == 0.0 and loc.Longitude == 0.0)


def to_ne(frame: LocalFrame, loc: cmasi.Location3D) -> tuple[float, float]:
    return frame.to_ne(loc.Latitude, loc.Longitude)


def location(
    frame: LocalFrame, ne: tuple[float, float], altitude: float, kind: cmasi.AltitudeType
) -> cmasi.Location3D:
    lat, lon = frame.to_latlon(ne[0], ne[1])
    return cmasi.Location3D(Latitude=lat, Longitude=lon, Altitude=altitude, AltitudeType=kind)


def boundary_ne(
    frame: LocalFrame, geometry: cmasi.AbstractGeometry | None
) -> list[tuple[float, float]]:
    """Vertices of a search area in local metres (empty if the geometry is missing or unknown).

    Circles become 36 points every 10°; rectangles are rotated clockwise by ``Rotation`` (the
    original ignores the rotation, §6.3 [quirk])."""
    if isinstance(geometry, cmasi.Polygon):
        return [to_ne(frame, p) for p in geometry.BoundaryPoints]
    if isinstance(geometry, cmasi.Circle):
        cn, ce = to_ne(frame, geometry.CenterPoint)
        r = float(geometry.Radius)
        if r <= 0.0:
            return []
        return [
            (cn + r * math.cos(math.radians(a)), ce + r * math.sin(math.radians(a)))
            for a in range(0, 360, 10)
        ]
    if isinstance(geometry, cmasi.Rectangle):
        cn, ce = to_ne(frame, geometry.CenterPoint)
        hw, hh = geometry.Width / 2.0, geometry.Height / 2.0
        if hw <= 0.0 or hh <= 0.0:
            return []
        rot = math.radians(geometry.Rotation)
        c, s = math.cos(rot), math.sin(rot)
        corners = [(hh, -hw), (hh, hw), (-hh, hw), (-hh, -hw)]  # (north, east) before rotation
        return [(cn + n * c - e * s, ce + n * s + e * c) for n, e in corners]
    return []


def distinct_points(
    points: list[tuple[float, float]], tol_m: float = 0.01
) -> list[tuple[float, float]]:
    """Drop consecutive repeats (real files repeat the last line point)."""
    out: list[tuple[float, float]] = []
    for p in points:
        if not out or math.dist(out[-1], p) > tol_m:
            out.append(p)
    return out


def polyline_length(points: list[tuple[float, float]]) -> float:
    return sum(math.dist(a, b) for a, b in zip(points, points[1:], strict=False))
