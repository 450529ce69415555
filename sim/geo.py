"""Flat-earth geometry: local north/east metres around one reference point, and angle helpers.
Lat/lon appear only at the MAVLink edge; guidance works in metres."""

from __future__ import annotations

import math

EARTH_RADIUS_M = 6378137.0
GRAVITY = 9.80665
FT = 0.3048
KT = 0.514444


class LocalFrame:
    """Equirectangular projection about (lat0, lon0): accurate to centimetres over tens of km."""

    __slots__ = ("lat0", "lon0", "_m_per_deg_lat", "_m_per_deg_lon")

    def __init__(self, lat0_deg: float, lon0_deg: float) -> None:
        self.lat0 = lat0_deg
        self.lon0 = lon0_deg
        phi = math.radians(lat0_deg)
        # WGS84 metres per degree (series expansion), good to 1e-5 relative.
        self._m_per_deg_lat = 111132.92 - 559.82 * math.cos(2 * phi) + 1.175 * math.cos(4 * phi)
        self._m_per_deg_lon = 111412.84 * math.cos(phi) - 93.5 * math.cos(3 * phi)

    def to_ne(self, lat_deg: float, lon_deg: float) -> tuple[float, float]:
        """Lat/lon in degrees to north/east metres from the reference."""
        dlon = (lon_deg - self.lon0 + 180.0) % 360.0 - 180.0
        return (lat_deg - self.lat0) * self._m_per_deg_lat, dlon * self._m_per_deg_lon

    def to_latlon(self, north_m: float, east_m: float) -> tuple[float, float]:
        """North/east metres from the reference to lat/lon in degrees."""
        lon = self.lon0 + east_m / self._m_per_deg_lon
        return self.lat0 + north_m / self._m_per_deg_lat, (lon + 180.0) % 360.0 - 180.0


def wrap_pi(angle_rad: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


def wrap_360(angle_deg: float) -> float:
    """Angle wrapped to [0, 360)."""
    return angle_deg % 360.0


def turn_radius(speed_mps: float, max_bank_deg: float) -> float:
    """Radius of a coordinated level turn at full bank: R = v^2 / (g tan(phi_max))."""
    return speed_mps * speed_mps / (GRAVITY * math.tan(math.radians(max_bank_deg)))


def line_path_proportion(
    a: tuple[float, float], b: tuple[float, float], p: tuple[float, float]
) -> float:
    """How far p is along the leg a -> b (0 at a, 1 on the line through b square to the leg), as
    ArduPilot's Location::line_path_proportion; 1 when a and b coincide (the leg is done)."""
    dn, de = b[0] - a[0], b[1] - a[1]
    d2 = dn * dn + de * de
    if d2 < 1e-3:
        return 1.0
    return (dn * (p[0] - a[0]) + de * (p[1] - a[1])) / d2
