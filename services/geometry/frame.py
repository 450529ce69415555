"""The flat-earth local frame: north/east metres about one reference point per scenario.

Geometry inside the services is planar (north, east) in metres; lat/lon appear only at the edges.
The reference is chosen once per scenario and handed to every service in its context, so two
services never disagree on where a point is.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

_A = 6378137.0  # WGS-84 semi-major axis, m
_E2 = 6.69437999014e-3  # WGS-84 first eccentricity squared


@dataclass(frozen=True)
class LocalFrame:
    """Tangent-plane approximation at (lat0, lon0), using the WGS-84 radii of curvature there."""

    lat0: float
    lon0: float

    def __post_init__(self) -> None:
        s = math.sin(math.radians(self.lat0))
        w = math.sqrt(1.0 - _E2 * s * s)
        meridian = _A * (1.0 - _E2) / (w**3)
        normal = _A / w * math.cos(math.radians(self.lat0))
        object.__setattr__(self, "_radii", (meridian, normal))  # metres per radian, cached

    def to_ne(self, lat: float, lon: float) -> tuple[float, float]:
        """(north, east) metres of a lat/lon point."""
        m, n = self._radii
        dlon = (lon - self.lon0 + 180.0) % 360.0 - 180.0
        return math.radians(lat - self.lat0) * m, math.radians(dlon) * n

    def to_latlon(self, north: float, east: float) -> tuple[float, float]:
        """lat/lon degrees of a (north, east) point."""
        m, n = self._radii
        lon = self.lon0 + math.degrees(east / n)
        return self.lat0 + math.degrees(north / m), (lon + 180.0) % 360.0 - 180.0

    @classmethod
    def around(cls, points: Iterable[tuple[float, float]]) -> LocalFrame:
        """A frame centred on the bounding box of lat/lon points (origin 0, 0 if there are none)."""
        pts = list(points)
        if not pts:
            return cls(0.0, 0.0)
        lats = [p[0] for p in pts]
        lons = [p[1] for p in pts]
        return cls((min(lats) + max(lats)) / 2.0, (min(lons) + max(lons)) / 2.0)
