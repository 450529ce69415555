"""The autopilot a vehicle's HEARTBEAT names, and the conventions the gcs speaks to it in: its
flight modes in its own words, the custom_mode that asks for AUTO / LOITER / RTL / GUIDED /
TAKEOFF / LAND and the MAV_CMD_DO_SET_MODE params that carry it, and whether mission item 0 is
the vehicle's home (ArduPilot) or the first item flown (PX4).

An autopilot neither ArduPilot nor PX4 (e.g. MAV_AUTOPILOT_GENERIC) is read with PX4's packed
main/sub numbering and flies item 0, which is what the gcs did before it knew of dialects.
"""

from __future__ import annotations

from dataclasses import dataclass

from services.messages import cmasi

MAV_AUTOPILOT_GENERIC = 0
MAV_AUTOPILOT_ARDUPILOTMEGA = 3
MAV_AUTOPILOT_PX4 = 12
AUTOPILOT_NAMES = {MAV_AUTOPILOT_GENERIC: "Generic", MAV_AUTOPILOT_ARDUPILOTMEGA: "ArduPilot",
                   MAV_AUTOPILOT_PX4: "PX4"}  # fmt: skip

MAV_MODE_FLAG_CUSTOM_MODE_ENABLED = 1
MAV_MODE_FLAG_GUIDED_ENABLED = 8
MAV_MODE_FLAG_STABILIZE_ENABLED = 16
MAV_MODE_FLAG_AUTO_ENABLED = 4
MAV_MODE_FLAG_MANUAL_INPUT_ENABLED = 64
MAV_TYPE_FIXED_WING = 1
# ArduPlane's own vehicle types: plain wings and the QuadPlane VTOL types it reports
PLANE_TYPES = frozenset({MAV_TYPE_FIXED_WING, 19, 20, 21, 22, 23, 24, 25})

# ArduPlane's mode numbers and names (ArduPlane/mode.h enum Number; name() of each mode class).
ARDUPLANE_MODES = {
    0: "MANUAL", 1: "CIRCLE", 2: "STABILIZE", 3: "TRAINING", 4: "ACRO", 5: "FBWA", 6: "FBWB",
    7: "CRUISE", 8: "AUTOTUNE", 10: "AUTO", 11: "RTL", 12: "LOITER", 13: "TAKEOFF",
    14: "AVOID_ADSB", 15: "GUIDED", 16: "INITIALISING", 17: "QSTABILIZE", 18: "QHOVER",
    19: "QLOITER", 20: "QLAND", 21: "QRTL", 22: "QAUTOTUNE", 23: "QACRO", 24: "THERMAL",
    25: "LOITER_ALT_QLAND", 26: "AUTOLAND",
}  # fmt: skip
PLANE_CIRCLE, PLANE_AUTO, PLANE_RTL, PLANE_LOITER = 1, 10, 11, 12
PLANE_TAKEOFF, PLANE_GUIDED = 13, 15
PLANE_LOITER_MODES = frozenset({PLANE_RTL, PLANE_LOITER, PLANE_GUIDED, PLANE_CIRCLE})

# PX4's custom_mode: main mode in bits 16..23, sub mode in bits 24..31
# (src/modules/commander/px4_custom_mode.h, union px4_custom_mode).
PX4_MAIN = {1: "MANUAL", 2: "ALTCTL", 3: "POSCTL", 4: "AUTO", 5: "ACRO", 6: "OFFBOARD",
            7: "STABILIZED", 8: "RATTITUDE", 9: "SIMPLE", 10: "TERMINATION"}  # fmt: skip
PX4_MAIN_POSCTL, PX4_MAIN_AUTO = 3, 4
PX4_AUTO_SUB = {1: "READY", 2: "TAKEOFF", 3: "LOITER", 4: "MISSION", 5: "RTL", 6: "LAND",
                7: "RTGS", 8: "FOLLOW_TARGET", 9: "PRECLAND", 10: "VTOL_TAKEOFF"}  # fmt: skip
PX4_POSCTL_SUB = {0: "", 1: "ORBIT", 2: "SLOW"}
PX4_SUB_TAKEOFF, PX4_SUB_LOITER, PX4_SUB_MISSION, PX4_SUB_RTL, PX4_SUB_LAND = 2, 3, 4, 5, 6
PX4_LOITER_SUBS = frozenset({PX4_SUB_LOITER, PX4_SUB_RTL})

INTENTS = ("AUTO", "LOITER", "RTL", "GUIDED", "TAKEOFF", "LAND")
PLANE_MODE_OF = {"AUTO": PLANE_AUTO, "LOITER": PLANE_LOITER, "RTL": PLANE_RTL,
                 "GUIDED": PLANE_GUIDED, "TAKEOFF": PLANE_TAKEOFF}  # fmt: skip
# PX4 flies a GCS reposition (MAV_CMD_DO_REPOSITION, ArduPilot's GUIDED) in Hold = AUTO.LOITER
# (docs.px4.io/main/en/flight_modes_fw/hold.html); OFFBOARD would need a setpoint stream.
PX4_MODE_OF = {"AUTO": PX4_SUB_MISSION, "LOITER": PX4_SUB_LOITER, "RTL": PX4_SUB_RTL,
               "GUIDED": PX4_SUB_LOITER, "TAKEOFF": PX4_SUB_TAKEOFF,
               "LAND": PX4_SUB_LAND}  # fmt: skip


def is_ardupilot(autopilot: int) -> bool:
    return autopilot == MAV_AUTOPILOT_ARDUPILOTMEGA


def autopilot_name(autopilot: int) -> str:
    """The autopilot's name: ArduPilot, PX4, Generic, or "MAV_AUTOPILOT n" for the others."""
    return AUTOPILOT_NAMES.get(autopilot, f"MAV_AUTOPILOT {autopilot}")


def reads_as_px4(autopilot: int) -> bool:
    """True for an autopilot the gcs has no table of its own for: its modes are read with PX4's
    numbering and its mission item 0 is flown (the gcs's behaviour before dialects)."""
    return autopilot not in (MAV_AUTOPILOT_ARDUPILOTMEGA, MAV_AUTOPILOT_PX4)


def home_at_zero(autopilot: int) -> bool:
    """ArduPilot keeps home as mission item 0: it overwrites whatever is uploaded there and AUTO
    starts at item 1 (ardupilot.org/plane/docs/common-mavlink-mission-command-messages-mav_cmd.html,
    AP_Mission: "index 0 is home"). PX4 and the others fly item 0."""
    return is_ardupilot(autopilot)


def _base_mode_name(base_mode: int) -> str:
    """A vehicle without custom modes: the strongest MAV_MODE_FLAG it sets."""
    for flag, name in (
        (MAV_MODE_FLAG_AUTO_ENABLED, "AUTO"),
        (MAV_MODE_FLAG_GUIDED_ENABLED, "GUIDED"),
        (MAV_MODE_FLAG_STABILIZE_ENABLED, "STABILIZE"),
        (MAV_MODE_FLAG_MANUAL_INPUT_ENABLED, "MANUAL"),
    ):
        if base_mode & flag:
            return name
    return "NONE"


def px4_custom_mode(main: int, sub: int = 0) -> int:
    """PX4's packed custom_mode of a main and sub mode."""
    return (main & 0xFF) << 16 | (sub & 0xFF) << 24


def mode_name(
    autopilot: int,
    custom_mode: int,
    base_mode: int = MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
    vehicle_type: int = MAV_TYPE_FIXED_WING,
) -> str:
    """The HEARTBEAT's flight mode in the autopilot's own words: ArduPlane "AUTO", "FBWA"...;
    PX4 "AUTO.MISSION", "POSCTL"...; "MODE n" for a number the autopilot does not define."""
    if not base_mode & MAV_MODE_FLAG_CUSTOM_MODE_ENABLED and custom_mode == 0:
        return _base_mode_name(base_mode)
    if is_ardupilot(autopilot):
        if vehicle_type in PLANE_TYPES:
            return ARDUPLANE_MODES.get(custom_mode, f"MODE {custom_mode}")
        return f"MODE {custom_mode}"  # Copter, Rover... number their modes otherwise
    main, sub = (custom_mode >> 16) & 0xFF, (custom_mode >> 24) & 0xFF
    if main not in PX4_MAIN:
        return f"MODE {custom_mode:#x}"
    subs = {PX4_MAIN_AUTO: PX4_AUTO_SUB, PX4_MAIN_POSCTL: PX4_POSCTL_SUB}.get(main, {})
    sub_name = subs.get(sub, str(sub) if sub else "")
    return f"{PX4_MAIN[main]}.{sub_name}" if sub_name else PX4_MAIN[main]


@dataclass(frozen=True)
class ModeCommand:
    """How to ask an autopilot for a mode: the HEARTBEAT custom_mode it will then report, and
    MAV_CMD_DO_SET_MODE (176) params 1..3."""

    custom_mode: int
    params: tuple[float, float, float]


def custom_mode_for(autopilot: int, intent: str) -> ModeCommand:
    """The mode that does ``intent`` ("AUTO", "LOITER", "RTL", "GUIDED", "TAKEOFF", "LAND") on
    this autopilot. DO_SET_MODE: ArduPilot param1 = MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, param2 =
    the mode number; PX4 param1 = the same flag, param2 = main mode, param3 = sub mode (as
    mavsdk's make_command_flight_mode sends them). ValueError for an intent the autopilot has no
    mode for (ArduPlane lands through a mission's NAV_LAND, it has no fixed-wing LAND mode)."""
    if intent not in INTENTS:
        raise ValueError(f"unknown mode {intent!r}: one of {', '.join(INTENTS)}")
    flag = float(MAV_MODE_FLAG_CUSTOM_MODE_ENABLED)
    if is_ardupilot(autopilot):
        if intent not in PLANE_MODE_OF:
            raise ValueError(f"ArduPlane has no {intent} mode: land through a mission's NAV_LAND")
        number = PLANE_MODE_OF[intent]
        return ModeCommand(number, (flag, float(number), 0.0))
    sub = PX4_MODE_OF[intent]
    packed = px4_custom_mode(PX4_MAIN_AUTO, sub)
    return ModeCommand(packed, (flag, float(PX4_MAIN_AUTO), float(sub)))


def navigation_mode(autopilot: int, base_mode: int, custom_mode: int) -> cmasi.NavigationMode:
    """The NavigationMode of a HEARTBEAT: Waypoint while flying a mission (ArduPlane AUTO, PX4
    AUTO.MISSION), Loiter while holding/circling/returning, FlightDirector otherwise."""
    if not base_mode & MAV_MODE_FLAG_CUSTOM_MODE_ENABLED and custom_mode == 0:
        return cmasi.NavigationMode.FlightDirector
    if is_ardupilot(autopilot):
        if custom_mode == PLANE_AUTO:
            return cmasi.NavigationMode.Waypoint
        if custom_mode in PLANE_LOITER_MODES:
            return cmasi.NavigationMode.Loiter
        return cmasi.NavigationMode.FlightDirector
    main, sub = (custom_mode >> 16) & 0xFF, (custom_mode >> 24) & 0xFF
    if main == PX4_MAIN_AUTO and sub == PX4_SUB_MISSION:
        return cmasi.NavigationMode.Waypoint
    if main == PX4_MAIN_AUTO and sub in PX4_LOITER_SUBS:
        return cmasi.NavigationMode.Loiter
    return cmasi.NavigationMode.FlightDirector


#: Modes in which the autopilot takes the aircraft home or down: ArduPlane RTL, QLAND, QRTL,
#: AUTOLAND; PX4 AUTO.RTL, AUTO.LAND, AUTO.PRECLAND.
PLANE_HOMEWARD = frozenset({PLANE_RTL, 20, 21, 26})
PX4_HOMEWARD_SUBS = frozenset({PX4_SUB_RTL, PX4_SUB_LAND, 9})


def is_homeward_mode(autopilot: int, base_mode: int, custom_mode: int) -> bool:
    """True when the HEARTBEAT says the vehicle returns home or lands (an RTL or a landing
    mode): after a failsafe, what the autopilot decided must not be undone by a mission start."""
    if not base_mode & MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
        return False
    if is_ardupilot(autopilot):
        return custom_mode in PLANE_HOMEWARD
    main, sub = (custom_mode >> 16) & 0xFF, (custom_mode >> 24) & 0xFF
    return main == PX4_MAIN_AUTO and sub in PX4_HOMEWARD_SUBS


def is_mission_mode(autopilot: int, base_mode: int, custom_mode: int) -> bool:
    """True when the HEARTBEAT says the vehicle flies its mission (AUTO / AUTO.MISSION)."""
    return navigation_mode(autopilot, base_mode, custom_mode) == cmasi.NavigationMode.Waypoint
