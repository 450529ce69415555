"""Wind for the simulated aircraft: the "from" convention and putting the steady wind and the
turbulence into JSBSim's atmosphere. The limits and the FROM_DEG/SPEED_MPS parser live with the
vehicle definitions (vehicles.spec), which check the TOML and are shared with the CLI.

Convention (meteorology, MAVLink WIND, CMASI AirVehicleState.WindDirection): the direction is
where the wind comes FROM, degrees true. Wind from 270 blows toward the east, so the air moves
with velocity (north 0, east +speed). JSBSim's atmosphere/wind-{north,east,down}-fps is that
air velocity (NED, the way the air moves)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from vehicles.spec import TURBULENCE_LEVELS

#: Turbulence level -> (JSBSim milspec probability-of-exceedance index, wind speed at 20 ft in
#: m/s). MIL-F-8785C names light, moderate and severe for exceedance probabilities 1e-2, 1e-3
#: and 1e-5 (rows 3, 4 and 6 of JSBSim's FGWinds table) and low-altitude W20 of 15, 30 and 45
#: knots; JSBSim's ttMilspec (atmosphere/turb-type 3) is the Dryden form of that standard.
TURBULENCE = {
    "none": (0, 0.0),
    "light": (3, 15 * 0.514444),
    "moderate": (4, 30 * 0.514444),
    "severe": (6, 45 * 0.514444),
}
assert set(TURBULENCE) == set(TURBULENCE_LEVELS)
TURB_TYPE_MILSPEC = 3
FT = 0.3048


@dataclass(frozen=True)
class Wind:
    """Steady wind (from direction, speed) and a turbulence level."""

    from_deg: float = 0.0
    speed_mps: float = 0.0
    turbulence: str = "none"

    def air_velocity(self) -> tuple[float, float]:
        """(north, east) m/s the air moves with: opposite to the direction it comes from."""
        t = math.radians(self.from_deg)
        return (-self.speed_mps * math.cos(t), -self.speed_mps * math.sin(t))

    @property
    def calm(self) -> bool:
        """No steady wind and no turbulence: leave JSBSim's atmosphere alone."""
        return self.speed_mps == 0.0 and self.turbulence == "none"


def from_velocity(north: float, east: float) -> tuple[float, float]:
    """(from_deg in [0, 360), horizontal speed) of air moving with velocity (north, east)."""
    speed = math.hypot(north, east)
    if speed < 1e-9:
        return 0.0, 0.0
    return math.degrees(math.atan2(-east, -north)) % 360.0, speed


def apply(fdm, wind: Wind) -> None:
    """Set JSBSim's steady wind and turbulence on an FGFDMExec (NED air velocity in ft/s)."""
    north, east = wind.air_velocity()
    fdm["atmosphere/wind-north-fps"] = north / FT
    fdm["atmosphere/wind-east-fps"] = east / FT
    fdm["atmosphere/wind-down-fps"] = 0.0
    severity, w20 = TURBULENCE[wind.turbulence]
    if severity:
        fdm["atmosphere/turb-type"] = TURB_TYPE_MILSPEC
        fdm["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = w20 / FT
        fdm["atmosphere/turbulence/milspec/severity"] = severity
    else:
        fdm["atmosphere/turb-type"] = 0
