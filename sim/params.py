"""The vehicle's parameter table, enough for a GCS's parameter fetch and for the settings the
autopilot and fence read: the Param/Params containers, and the ArduPlane table (names and meanings
from ardupilot.org/plane/docs/parameters.html). The PX4 table is sim.dialects.px4's; each dialect
reads its own names (sim.dialects.Dialect.setting)."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass
class Param:
    """One parameter: a float value within [lo, hi]; read-only ones refuse PARAM_SET."""

    value: float
    lo: float = -math.inf
    hi: float = math.inf
    read_only: bool = False
    doc: str = ""
    choices: tuple[float, ...] = ()  # the only values allowed (an enum parameter), if any


class Params:
    """Ordered name -> Param table; index order is stable for PARAM_VALUE param_index."""

    def __init__(self, table: dict[str, Param]) -> None:
        self._table = dict(table)
        self._names = list(self._table)

    def __getitem__(self, name: str) -> float:
        return self._table[name].value

    def __contains__(self, name: str) -> bool:
        return name in self._table

    def __len__(self) -> int:
        return len(self._names)

    def names(self) -> list[str]:
        """Parameter names in index order."""
        return list(self._names)

    def index(self, name: str) -> int:
        """Position of the parameter in the table (its param_index)."""
        return self._names.index(name)

    def name_at(self, index: int) -> str | None:
        """Name at param_index, or None when out of range."""
        return self._names[index] if 0 <= index < len(self._names) else None

    def add(self, table: dict[str, Param]) -> None:
        """Append a subsystem's own entries (e.g. sim.failsafes' energy parameters) after the
        rest, so the indices of the others stay as they were."""
        for name, p in table.items():
            if name in self._table:
                raise ValueError(f"parameter {name} defined twice")
            self._table[name] = p
            self._names.append(name)

    def set(self, name: str, value: float) -> bool:
        """Set a parameter; False (unchanged) if unknown, read-only, non-finite or out of range."""
        p = self._table.get(name)
        if p is None or p.read_only or not math.isfinite(value) or not p.lo <= value <= p.hi:
            return False
        if p.choices and value not in p.choices:
            return False
        p.value = float(value)
        return True


@dataclass(frozen=True)
class Airframe:
    """What one aircraft's parameter table is built from, whichever autopilot names it."""

    sysid: int
    cruise: float  # m/s
    min_speed: float
    max_speed: float
    max_bank_deg: float
    loiter_radius: float  # m
    speedup: float  # sim time per wall time, 0 unpaced


def default_params(a: Airframe) -> Params:
    """The ArduPlane parameter set of one simulated aircraft."""
    sysid, cruise, min_speed, max_speed = a.sysid, a.cruise, a.min_speed, a.max_speed
    max_bank_deg, loiter_radius, speedup = a.max_bank_deg, a.loiter_radius, a.speedup
    return Params(
        {
            "SYSID_THISMAV": Param(sysid, 1, 250, read_only=True, doc="MAVLink system id"),
            "AIRSPEED_CRUISE": Param(cruise, min_speed, max_speed, doc="cruise airspeed, m/s"),
            "AIRSPEED_MIN": Param(min_speed, 1, max_speed, read_only=True, doc="m/s"),
            "AIRSPEED_MAX": Param(max_speed, min_speed, 100, read_only=True, doc="m/s"),
            "ROLL_LIMIT_DEG": Param(max_bank_deg, 5, 60, doc="max bank, degrees"),
            "WP_RADIUS": Param(30.0, 1, 1000, doc="acceptance radius when param2 is 0, m"),
            "WP_LOITER_RAD": Param(loiter_radius, 10, 10000, doc="default loiter radius, m"),
            "RTL_RADIUS": Param(0.0, 0, 10000, doc="loiter radius at home, 0 = WP_LOITER_RAD"),
            "RTL_ALTITUDE": Param(-1.0, -1, 10000, doc="RTL altitude above home, -1 = keep"),
            "FENCE_ENABLE": Param(1.0, 0, 1, doc="check the uploaded fence"),
            "FENCE_ACTION": Param(
                0.0, 0, 6, doc="0 report only, 1 RTL, 6 GUIDED to return pt", choices=(0, 1, 6)
            ),
            "NAVL1_PERIOD": Param(17.0, 5, 60, doc="L1 period, s"),
            "NAVL1_DAMPING": Param(0.75, 0.5, 1.0, doc="L1 damping ratio"),
            "FS_GCS_ENABL": Param(0.0, 0, 1, doc="GCS-loss failsafe: 0 off, 1 on"),
            "FS_LONG_TIMEOUT": Param(
                5.0, 1, 300, doc="wall s without a GCS HEARTBEAT before the failsafe acts"
            ),
            "FS_LONG_ACTN": Param(0.0, 0, 1, doc="GCS-loss action in AUTO: 0 continue, 1 RTL"),
            "TKOFF_ALT": Param(50.0, 0, 1000, doc="TAKEOFF mode climb, m above home"),
            # The energy failsafe's BATT_* entries are appended by sim.failsafes.attach().
            "SIM_SPEEDUP": Param(speedup, read_only=True, doc="sim time per wall time, 0 unpaced"),
        }
    )
