"""The sim's own flight modes. The autopilot flies these; each dialect (sim.dialects) says how an
autopilot numbers them on the wire (HEARTBEAT custom_mode, SET_MODE, MAV_CMD_DO_SET_MODE)."""

from __future__ import annotations

import enum


class FlightMode(enum.Enum):
    """What the autopilot is doing, independent of any autopilot's numbering."""

    MANUAL = "MANUAL"  # reported only: the sim has no pilot, so it is never entered
    AUTO = "AUTO"  # fly the uploaded mission
    LOITER = "LOITER"  # circle where the mode was entered
    RTL = "RTL"  # fly home and circle it
    GUIDED = "GUIDED"  # fly to a commanded point (DO_REPOSITION) and circle it
    TAKEOFF = "TAKEOFF"  # climb out to the take-off altitude, then LOITER
    LAND = "LAND"  # land at the landing point (home unless told otherwise)


#: Modes a ground station may select (MANUAL needs a pilot the sim does not have).
SETTABLE = frozenset(
    {
        FlightMode.AUTO,
        FlightMode.LOITER,
        FlightMode.RTL,
        FlightMode.GUIDED,
        FlightMode.TAKEOFF,
        FlightMode.LAND,
    }
)
