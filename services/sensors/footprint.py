"""Camera footprint geometry (§2.5): what a gimballed camera sees on flat ground.

Angles in the formulas are radians; the SensorFootprint reports HorizontalFOV and GimbalElevation
in degrees. Elevation is from the horizon, negative looking down.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

MIN_ALTITUDE_M = 10.0
ANY_GSD = 1000.0  # m/px: "any resolution will do"


def _ratio(num: float, den: float) -> float:
    """num / den, or 0 where the denominator vanishes (edge on the horizon)."""
    return num / den if abs(den) > 1e-12 else 0.0


def gsd(altitude: float, elevation_rad: float, hfov_rad: float, h_res: int, v_res: int) -> float:
    """Ground sample distance at the image centre: slant range times one pixel's angle."""
    slant = _ratio(altitude, math.sin(-elevation_rad))
    pixels = min(h_res, v_res)
    alpha = hfov_rad / pixels if pixels > 0 else math.pi / 2.0
    return slant * math.sin(alpha)


@dataclass(frozen=True)
class Footprint:
    """Distances on the ground from the point below the vehicle, along the look direction."""

    aspect_ratio: float
    horizontal_to_leading_edge: float
    horizontal_to_trailing_edge: float
    horizontal_to_center: float
    width_center: float
    slant_range_to_center: float


def footprint(
    altitude: float, elevation_rad: float, hfov_rad: float, h_res: int, v_res: int
) -> Footprint:
    """Leading (far) and trailing (near) edges, centre distance and width at the centre."""
    aspect = h_res / v_res if v_res > 0 else 1.0
    vfov = hfov_rad / aspect
    far = min(max(elevation_rad + vfov / 2.0, -math.pi), 0.0)
    near = min(max(elevation_rad - vfov / 2.0, -math.pi), 0.0)
    slant = _ratio(altitude, math.sin(-elevation_rad))
    return Footprint(
        aspect_ratio=aspect,
        horizontal_to_leading_edge=_ratio(altitude, math.tan(-far)),
        horizontal_to_trailing_edge=_ratio(altitude, math.tan(-near)),
        horizontal_to_center=_ratio(altitude, math.tan(-elevation_rad)),
        width_center=2.0 * slant * math.tan(hfov_rad / 2.0),
        slant_range_to_center=slant,
    )
