"""The low-energy failsafe, as each autopilot documents it, acting on the fuel (sim.energy).

One threshold comes from the vehicle TOML: `low_energy_pct`, the energy left at which the aircraft
turns for home. It is mapped onto each autopilot's own parameters, so that the defaults give
"low energy: return home; then land there before the fuel is gone":

ArduPilot (ArduPlane; AP_BattMonitor_Params.cpp, Plane values of BATT_FS_LOW_ACT/BATT_FS_CRT_ACT:
0 None, 1 RTL, 2 Land, 3 Terminate, 4 QLand, 5 Parachute, 6 Loiter to QLand, 7 AUTOLAND or RTL):
  BATT_LOW_MAH = low_energy_pct of BATT_CAPACITY   -> BATT_FS_LOW_ACT = 1 (RTL)
  BATT_CRT_MAH = half of that                      -> BATT_FS_CRT_ACT = 7 (AUTOLAND or RTL)
  The fuel monitor's "mAh" are millilitres (AP_BattMonitor_FuelFlow). AP_BattMonitor reports each
  level once, "Battery 1 is low 1.00V used 3321 mAh" (check_failsafes), and calls the vehicle's
  handler only when the level rises. Plane's handler (events.cpp handle_battery_failsafe) never
  interrupts a landing; Land (2) jumps to the mission's landing sequence (DO_LAND_START) when
  there is one, else falls through to RTL. AUTOLAND (ArduPlane 4.6's mode 26, action 7) lands
  at home into the take-off direction; here it is the sim's LAND mode, landing at home, which
  the ArduPilot dialect reports in its own number for LAND (sim.dialects.ardupilot).
PX4 (commander_params.c COM_LOW_BAT_ACT: 0 Warning, 2 Land mode, 3 Return at critical level,
land at emergency level; BAT_LOW_THR / BAT_CRIT_THR / BAT_EMERGEN_THR are fractions):
  BAT_LOW_THR = 1.5 x low_energy_pct (warning only, as in PX4: "Low battery level! Return advised")
  BAT_CRIT_THR = low_energy_pct          -> Return (COM_LOW_BAT_ACT = 3)
  BAT_EMERGEN_THR = half of it           -> Land
  PX4 acts at CRITICAL, not LOW, so its critical level is the TOML threshold: both autopilots turn
  home at the same fuel. Texts as PX4's commander words them (commander's battery_failsafe():
  "Critical battery level!, executing RTL", "Dangerous battery level!, landing").

A GCS that re-commands AUTO during a failsafe: both autopilots let it (ArduPilot's handler runs
only when the level rises; PX4's failsafe allows a user takeover by mode switch), so the sim
does the same: the mission goes on until the next level, whose action is taken then, once.

Fuel exhausted anyway (failsafe disabled or not enough fuel to get home): JSBSim stops the
engine; the autopilot says so once (STATUSTEXT CRITICAL) and glides: the speed loop keeps the
cruise airspeed with pitch alone, as ArduPlane's TECS does without thrust, with the wings level
toward home (RTL), rather than holding altitude into a stall."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum, IntEnum
from typing import TYPE_CHECKING

from sim import items as it
from sim.energy import EnergyModel
from sim.modes import FlightMode
from sim.params import Param, Params

if TYPE_CHECKING:
    from sim.autopilot import Autopilot
    from sim.vehicle import SimVehicle

SEVERITY_EMERGENCY, SEVERITY_CRITICAL, SEVERITY_WARNING = 0, 2, 4

# ArduPlane BATT_FS_*_ACT values (Plane)
AP_NONE, AP_RTL, AP_LAND, AP_TERMINATE, AP_AUTOLAND_OR_RTL = 0, 1, 2, 3, 7
AP_FUEL_MONITOR = 11  # BATT_MONITOR 11: FuelFlow
# PX4 COM_LOW_BAT_ACT values
PX4_WARNING, PX4_LAND, PX4_RETURN_THEN_LAND = 0, 2, 3
#: How far below the low threshold the next level sits (ArduPilot critical, PX4 emergency).
NEXT_LEVEL_FRACTION = 0.5
#: PX4's warning-only level above its critical (return) level.
PX4_WARNING_FACTOR = 1.5


class Level(IntEnum):
    """Energy state, in the order it gets worse (PX4's battery_status warning levels)."""

    NONE = 0
    LOW = 1
    CRITICAL = 2
    EMERGENCY = 3


class Action(Enum):
    """What the autopilot does about a level."""

    NONE = "none"  # reported, nothing done
    RTL = "rtl"  # fly home and circle there
    LAND_SEQUENCE = "land_sequence"  # AUTO from the mission's landing sequence, else RTL
    LAND_HOME = "land_home"  # land at home (ArduPlane AUTOLAND, PX4 Land after Return)
    TERMINATE = "terminate"  # disarm (ArduPlane Terminate without ADVANCED_FAILSAFE)


@dataclass(frozen=True)
class Reaction:
    """One failsafe event: the level reached, what to do, and the STATUSTEXT."""

    level: Level
    action: Action
    text: str
    severity: int


# ---- parameters --------------------------------------------------------------------------------
def ardupilot_params(low_pct: float, capacity_ml: float) -> dict[str, Param]:
    """ArduPlane's battery-monitor parameters for a fuel tank, thresholds from low_pct."""
    low = capacity_ml * low_pct / 100.0
    return {
        "BATT_MONITOR": Param(
            AP_FUEL_MONITOR, read_only=True, doc="11 FuelFlow: mAh are mL, amps are L/h"
        ),
        "BATT_CAPACITY": Param(
            round(capacity_ml), read_only=True, doc="usable fuel of the full tanks, mL"
        ),
        "BATT_LOW_MAH": Param(round(low), 0, capacity_ml, doc="fuel left for the low failsafe"),
        "BATT_CRT_MAH": Param(
            round(low * NEXT_LEVEL_FRACTION), 0, capacity_ml, doc="fuel left for critical"
        ),
        "BATT_FS_LOW_ACT": Param(
            AP_RTL, 0, 7, doc="0 none, 1 RTL, 2 Land, 3 Terminate, 7 AUTOLAND"
        ),
        "BATT_FS_CRT_ACT": Param(
            AP_AUTOLAND_OR_RTL, 0, 7, doc="0 none, 1 RTL, 2 Land, 3 Terminate, 7 AUTOLAND"
        ),
    }


def px4_params(low_pct: float) -> dict[str, Param]:
    """PX4's battery failsafe parameters, thresholds (fractions) from low_pct."""
    crit = low_pct / 100.0
    warn = min(PX4_WARNING_FACTOR * crit, (1.0 + crit) / 2.0)
    return {
        "BAT_LOW_THR": Param(warn, 0, 1, doc="fraction left: warning"),
        "BAT_CRIT_THR": Param(crit, 0, 1, doc="fraction left: COM_LOW_BAT_ACT acts"),
        "BAT_EMERGEN_THR": Param(crit * NEXT_LEVEL_FRACTION, 0, 1, doc="fraction left: land"),
        "COM_LOW_BAT_ACT": Param(
            PX4_RETURN_THEN_LAND,
            0,
            3,
            doc="0 warning, 2 land, 3 return at critical, land at emergency",
        ),
    }


def energy_params(autopilot: str, low_pct: float, capacity_ml: float) -> dict[str, Param]:
    """The energy failsafe's parameter entries for the dialect named autopilot."""
    if autopilot == "ardupilot":
        return ardupilot_params(low_pct, capacity_ml)
    if autopilot == "px4":
        return px4_params(low_pct)
    raise ValueError(f"no energy failsafe for autopilot {autopilot!r}")


# ---- levels and reactions ----------------------------------------------------------------------
def ardupilot_level(params: Params, remaining_ml: float) -> Level:
    """AP_BattMonitor's capacity check: remaining mAh below BATT_CRT_MAH / BATT_LOW_MAH (0 off)."""
    crt, low = params["BATT_CRT_MAH"], params["BATT_LOW_MAH"]
    if crt > 0 and remaining_ml < crt:
        return Level.CRITICAL
    if low > 0 and remaining_ml < low:
        return Level.LOW
    return Level.NONE


def px4_level(params: Params, fraction: float) -> Level:
    """PX4's battery warning from the remaining fraction and BAT_*_THR."""
    if fraction < params["BAT_EMERGEN_THR"]:
        return Level.EMERGENCY
    if fraction < params["BAT_CRIT_THR"]:
        return Level.CRITICAL
    if fraction < params["BAT_LOW_THR"]:
        return Level.LOW
    return Level.NONE


_AP_ACTIONS = {
    AP_NONE: Action.NONE,
    AP_RTL: Action.RTL,
    AP_LAND: Action.LAND_SEQUENCE,
    AP_TERMINATE: Action.TERMINATE,
    AP_AUTOLAND_OR_RTL: Action.LAND_HOME,
}


def ardupilot_reaction(params: Params, level: Level, consumed_ml: float, volts: float) -> Reaction:
    """What ArduPlane does on reaching level (LOW or CRITICAL)."""
    name = "low" if level == Level.LOW else "critical"
    key = "BATT_FS_LOW_ACT" if level == Level.LOW else "BATT_FS_CRT_ACT"
    # QuadPlane and parachute actions fall back to fixed-wing ones on a plane without them.
    action = _AP_ACTIONS.get(int(params[key]), Action.RTL)
    text = f"Battery 1 is {name} {volts:.2f}V used {consumed_ml:.0f} mAh"
    return Reaction(level, action, text, SEVERITY_WARNING)


def px4_reaction(params: Params, level: Level) -> Reaction:
    """What PX4's commander does on reaching level, by COM_LOW_BAT_ACT."""
    act = int(params["COM_LOW_BAT_ACT"])
    if level == Level.LOW:
        return Reaction(level, Action.NONE, "Low battery level! Return advised", SEVERITY_CRITICAL)
    if level == Level.CRITICAL:
        if act == PX4_RETURN_THEN_LAND:
            return Reaction(
                level, Action.RTL, "Critical battery level!, executing RTL", SEVERITY_CRITICAL
            )
        if act == PX4_LAND:
            return Reaction(
                level, Action.LAND_HOME, "Critical battery level!, landing", SEVERITY_EMERGENCY
            )
        return Reaction(
            level, Action.NONE, "Critical battery level!, landing advised", SEVERITY_CRITICAL
        )
    if act in (PX4_LAND, PX4_RETURN_THEN_LAND):
        return Reaction(
            level, Action.LAND_HOME, "Dangerous battery level!, landing", SEVERITY_EMERGENCY
        )
    return Reaction(
        level, Action.NONE, "Dangerous battery level!, please land!", SEVERITY_EMERGENCY
    )


class EnergyWatch:
    """The failsafe's memory for one aircraft: each level is acted on once, as it is reached
    (levels only get worse: fuel is not refilled in flight), and the fuel-out once."""

    def __init__(self, autopilot: str) -> None:
        if autopilot not in ("ardupilot", "px4"):
            raise ValueError(f"no energy failsafe for autopilot {autopilot!r}")
        self.autopilot = autopilot
        self.level = Level.NONE
        self.fuel_out_reported = False
        self.ticks = 0  # check() calls, for its rate divider

    def level_now(self, params: Params, energy: EnergyModel) -> Level:
        """The level the autopilot's own check gives for the fuel left now."""
        if self.autopilot == "ardupilot":
            return ardupilot_level(params, energy.remaining_ml())
        return px4_level(params, energy.remaining_pct() / 100.0)

    def update(self, params: Params, energy: EnergyModel) -> list[Reaction]:
        """New failsafe events since the last call (empty almost always)."""
        level = self.level_now(params, energy)
        if level <= self.level:
            return []
        self.level = level
        if self.autopilot == "ardupilot":
            return [ardupilot_reaction(params, level, energy.consumed_ml(), energy.voltage())]
        return [px4_reaction(params, level)]

    def fuel_out(self, energy: EnergyModel) -> bool:
        """True once, when the engine has stopped for want of fuel."""
        if self.fuel_out_reported or not energy.fuel_out:
            return False
        self.fuel_out_reported = True
        return True


# ---- acting on a vehicle -----------------------------------------------------------------------
#: Control steps between two energy checks (SimVehicle.step runs at 30 Hz: a 10 Hz check).
CHECK_DIVIDER = 3
#: The glide's sink-rate limit, m/s: enough for the speed loop never to run short of airspeed.
GLIDE_MAX_SINK_MPS = 8.0
#: How far below the aircraft the glide's altitude command sits, m (always descending).
GLIDE_TARGET_BELOW_M = 1000.0
ENGINE_OUT_TEXT = {
    # AP_ICEngine's words when a running engine stops by itself.
    "ardupilot": "Uncommanded engine stop",
    "px4": "Engine stopped: fuel exhausted",
}


class GlideController:
    """The inner loops with no thrust: always descending, at the cruise airspeed held by pitch
    (ArduPlane's TECS controls speed with pitch alone when it has no throttle)."""

    def __init__(self, inner, speed_mps: float) -> None:
        self.inner = inner
        self.speed = speed_mps
        inner.max_climb = max(inner.max_climb, GLIDE_MAX_SINK_MPS)

    def update(self, s, dt: float, bank_cmd: float, alt_cmd: float, speed_cmd: float):
        """The inner loops' step with the glide's altitude and speed commands."""
        return self.inner.update(s, dt, bank_cmd, s.alt_m - GLIDE_TARGET_BELOW_M, self.speed)

    def __getattr__(self, name: str):
        return getattr(self.inner, name)


def attach(v: SimVehicle) -> None:
    """Give SimVehicle v its fuel model, its energy parameters and the failsafe's memory."""
    init = v.spec.initial
    v.energy = EnergyModel(v.fdm.fdm, init.energy_pct if init is not None else 100.0)
    v.energy_watch = EnergyWatch(v.spec.autopilot)
    v.params.add(energy_params(v.spec.autopilot, v.spec.low_energy_pct, v.energy.capacity_ml()))


def check(v: SimVehicle) -> None:
    """SimVehicle.step's hook: every CHECK_DIVIDER steps, act on a new energy level once and
    on the engine stopping once. Disarmed, the level is only noted, as PX4 notes the battery
    warning at arming: arming with a low tank does not RTL on the runway, a worse level acts."""
    watch: EnergyWatch = v.energy_watch
    watch.ticks += 1
    if watch.ticks % CHECK_DIVIDER:
        return
    if not v.autopilot.armed:
        watch.level = max(watch.level, watch.level_now(v.params, v.energy))
        return
    for reaction in watch.update(v.params, v.energy):
        v.statustext(reaction.text, reaction.severity)
        act(v, reaction.action)
    if watch.fuel_out(v.energy):
        v.statustext(ENGINE_OUT_TEXT[watch.autopilot], SEVERITY_CRITICAL)
        glide(v)


def act(v: SimVehicle, action: Action) -> None:
    """Carry out a failsafe action on vehicle v; a landing under way is never interrupted."""
    ap = v.autopilot
    if action == Action.NONE or _landing(ap):
        return
    if action == Action.TERMINATE:
        ap.armed = False
    elif action == Action.LAND_SEQUENCE:
        seq = next((i.seq for i in ap.mission if i.command == it.DO_LAND_START), None)
        if seq is None or not (ap.set_current(seq) and ap.set_mode(FlightMode.AUTO)):
            ap.set_mode(FlightMode.RTL)
    elif action == Action.LAND_HOME:
        if not ap.set_mode(FlightMode.LAND):
            ap.set_mode(FlightMode.RTL)
    else:
        ap.set_mode(FlightMode.RTL)
    v.after_command(0)


def glide(v: SimVehicle) -> None:
    """Engine out: glide toward home (RTL) at the cruise airspeed, unless already landing."""
    ap = v.autopilot
    if not isinstance(ap.ctl, GlideController):
        ap.ctl = GlideController(ap.ctl, v.spec.cruise_speed_mps)
    if not _landing(ap):
        ap.set_mode(FlightMode.RTL)
        v.after_command(0)


def _landing(ap: Autopilot) -> bool:
    """Committed to a landing: LAND mode, or a NAV_LAND item being flown in AUTO."""
    if ap.mode == FlightMode.LAND:
        return True
    if ap.mode != FlightMode.AUTO or ap.complete or not ap.mission:
        return False
    return ap.mission[ap.current].command == it.NAV_LAND
