"""PX4's conventions (MAV_AUTOPILOT_PX4, MAV_TYPE_FIXED_WING).

Sources:
- custom_mode packs PX4's px4_custom_mode union: main mode in bits 16..23, sub mode in bits
  24..31 (px4_custom_mode.h: MAIN_MODE_MANUAL 1 ... AUTO 4; AUTO sub modes READY 1, TAKEOFF 2,
  LOITER 3, MISSION 4, RTL 5, LAND 6), e.g. AUTO.MISSION = 4<<16 | 4<<24 = 0x04040000. MAVSDK
  decodes it the same way (to_flight_mode_from_px4_mode).
- HEARTBEAT base_mode as PX4's commander reports it: CUSTOM_MODE_ENABLED, and in the AUTO modes
  AUTO|GUIDED|STABILIZE; SAFETY_ARMED when armed.
- MAV_CMD_DO_SET_MODE: param1 base mode (MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, MAVSDK adds
  SAFETY_ARMED when armed), param2 main mode, param3 sub mode (MAVSDK make_command_px4_mode);
  without the custom flag, MAV_MODE_FLAG_AUTO_ENABLED asks for AUTO.MISSION (commander).
- MAV_CMD_MISSION_START: commander switches to AUTO.MISSION and arms; the navigator makes
  param1 (first_item, when >= 0) the current item.
- DO_REPOSITION flies to the point in Hold (AUTO.LOITER), so GUIDED reports as AUTO.LOITER.
- Missions: no home item; item 0 is the first flown (mavlink.io/en/services/mission.html). A
  finished mission loiters at its last waypoint, still in AUTO.MISSION.
- Parameters (docs.px4.io/main/en/advanced_config/parameter_reference.html): FW_AIRSPD_TRIM /
  _MIN / _MAX, FW_R_LIM, NAV_ACC_RAD, NAV_LOITER_RAD, RTL_RETURN_ALT (climb to it if lower,
  else return at the current altitude), NPFG_PERIOD / NPFG_DAMPING (path following), GF_ACTION
  (0 none, 1 warning, 2 hold, 3 return, 4 terminate, 5 land; terminate is not simulated),
  NAV_DLL_ACT (0 disabled, 1 hold, 2 return, 3 land; 5 terminate and 6 disarm not simulated)
  after COM_DL_LOSS_T seconds without a GCS heartbeat, MIS_TAKEOFF_ALT.
- A geofence breach "Return" flies home: PX4 does not fly to the fence return point
  (PX4/PX4-Autopilot issue #22428), so FENCE_RETURN_POINT is stored but unused here.
"""

from __future__ import annotations

from sim.dialects import (
    FLAG_ARMED,
    FLAG_AUTO,
    FLAG_CUSTOM,
    FLAG_GUIDED,
    FLAG_MANUAL,
    FLAG_STABILIZE,
    Dialect,
    FenceResponse,
)
from sim.link import mavlink
from sim.modes import FlightMode
from sim.params import Airframe, Param, Params

MAV_AUTOPILOT_PX4 = 12
MAIN_MANUAL, MAIN_ALTCTL, MAIN_POSCTL, MAIN_AUTO = 1, 2, 3, 4
MAIN_ACRO, MAIN_OFFBOARD, MAIN_STABILIZED = 5, 6, 7
SUB_READY, SUB_TAKEOFF, SUB_LOITER, SUB_MISSION, SUB_RTL, SUB_LAND = 1, 2, 3, 4, 5, 6


def pack(main: int, sub: int = 0) -> int:
    """PX4's custom_mode from a main and a sub mode."""
    return (main & 0xFF) << 16 | (sub & 0xFF) << 24


def unpack(custom_mode: int) -> tuple[int, int]:
    """(main mode, sub mode) of a PX4 custom_mode."""
    return (custom_mode >> 16) & 0xFF, (custom_mode >> 24) & 0xFF


_ENCODE = {
    FlightMode.MANUAL: (MAIN_MANUAL, 0),
    FlightMode.AUTO: (MAIN_AUTO, SUB_MISSION),
    FlightMode.LOITER: (MAIN_AUTO, SUB_LOITER),
    FlightMode.GUIDED: (MAIN_AUTO, SUB_LOITER),  # a reposition is flown in Hold
    FlightMode.RTL: (MAIN_AUTO, SUB_RTL),
    FlightMode.TAKEOFF: (MAIN_AUTO, SUB_TAKEOFF),
    FlightMode.LAND: (MAIN_AUTO, SUB_LAND),
}
_DECODE = {
    SUB_MISSION: FlightMode.AUTO,
    SUB_LOITER: FlightMode.LOITER,
    SUB_RTL: FlightMode.RTL,
    SUB_TAKEOFF: FlightMode.TAKEOFF,
    SUB_LAND: FlightMode.LAND,
}
_SUB_NAMES = {SUB_READY: "READY", SUB_TAKEOFF: "TAKEOFF", SUB_LOITER: "LOITER"}
_SUB_NAMES |= {SUB_MISSION: "MISSION", SUB_RTL: "RTL", SUB_LAND: "LAND"}
_GF_ACTION = {2: FlightMode.LOITER, 3: FlightMode.RTL, 5: FlightMode.LAND}
_DLL_ACTION = {1: FlightMode.LOITER, 2: FlightMode.RTL, 3: FlightMode.LAND}


class Px4Dialect(Dialect):
    """PX4 v1.15 fixed-wing as seen over MAVLink."""

    name = "px4"
    autopilot = MAV_AUTOPILOT_PX4
    home_at_zero = False
    flight_sw_version = (1 << 24) | (15 << 16) | (0 << 8) | 255  # v1.15.0, official
    capabilities = (
        mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT
        | mavlink.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
        | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT
        | mavlink.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
        | mavlink.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_GLOBAL_INT
        | mavlink.MAV_PROTOCOL_CAPABILITY_MAVLINK2
        | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE
        | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_RALLY
    )
    NAMES = {
        "cruise": "FW_AIRSPD_TRIM",
        "roll_limit_deg": "FW_R_LIM",
        "wp_radius": "NAV_ACC_RAD",
        "loiter_radius": "NAV_LOITER_RAD",
        "rtl_radius": "NAV_LOITER_RAD",
        "l1_period": "NPFG_PERIOD",
        "l1_damping": "NPFG_DAMPING",
        "takeoff_alt": "MIS_TAKEOFF_ALT",
    }

    # ---- modes -------------------------------------------------------------------------------
    def custom_mode(self, mode: FlightMode) -> int:
        return pack(*_ENCODE[mode])

    def base_mode(self, mode: FlightMode, armed: bool) -> int:
        if mode is FlightMode.MANUAL:
            base = FLAG_CUSTOM | FLAG_MANUAL
        else:
            base = FLAG_CUSTOM | FLAG_AUTO | FLAG_GUIDED | FLAG_STABILIZE
        return base | (FLAG_ARMED if armed else 0)

    def decode_custom_mode(self, custom_mode: int) -> FlightMode | None:
        main, sub = unpack(int(custom_mode))
        return _DECODE.get(sub) if main == MAIN_AUTO else None

    def decode_do_set_mode(self, p1: float, p2: float, p3: float) -> FlightMode | None:
        base = int(p1)
        if base & FLAG_CUSTOM:
            return self.decode_custom_mode(pack(int(p2), int(p3)))
        if base & FLAG_AUTO:
            return FlightMode.AUTO
        return None

    def mode_name(self, mode: FlightMode) -> str:
        main, sub = _ENCODE[mode]
        return "MANUAL" if main == MAIN_MANUAL else f"AUTO.{_SUB_NAMES[sub]}"

    # ---- parameters ----------------------------------------------------------------------------
    def params(self, airframe: Airframe) -> Params:
        a = airframe
        sysid, cruise, min_speed, max_speed = a.sysid, a.cruise, a.min_speed, a.max_speed
        max_bank_deg, loiter_radius, speedup = a.max_bank_deg, a.loiter_radius, a.speedup
        return Params(
            {
                "MAV_SYS_ID": Param(sysid, 1, 250, read_only=True, doc="MAVLink system id"),
                "FW_AIRSPD_TRIM": Param(cruise, min_speed, max_speed, doc="cruise airspeed, m/s"),
                "FW_AIRSPD_MIN": Param(min_speed, 1, max_speed, read_only=True, doc="m/s"),
                "FW_AIRSPD_MAX": Param(max_speed, min_speed, 100, read_only=True, doc="m/s"),
                "FW_R_LIM": Param(max_bank_deg, 5, 65, doc="max roll, degrees"),
                "NAV_ACC_RAD": Param(30.0, 1, 1000, doc="acceptance radius when param2 is 0, m"),
                "NAV_LOITER_RAD": Param(loiter_radius, 25, 10000, doc="loiter radius, m"),
                "RTL_RETURN_ALT": Param(
                    60.0, 0, 10000, doc="return altitude above home, m (climb to it if lower)"
                ),
                "NPFG_PERIOD": Param(17.0, 5, 60, doc="path-following period, s"),
                "NPFG_DAMPING": Param(0.75, 0.5, 1.0, doc="path-following damping ratio"),
                "GF_ACTION": Param(
                    1.0,
                    0,
                    5,
                    doc="breach: 0 none, 1 warning, 2 hold, 3 return, 5 land",
                    choices=(0, 1, 2, 3, 5),
                ),  # fmt: skip
                "NAV_DLL_ACT": Param(
                    0.0, 0, 3, doc="GCS loss: 0 off, 1 hold, 2 return, 3 land", choices=(0, 1, 2, 3)
                ),
                "COM_DL_LOSS_T": Param(
                    10.0, 5, 300, doc="wall s without a GCS HEARTBEAT before NAV_DLL_ACT"
                ),
                "MIS_TAKEOFF_ALT": Param(50.0, 0, 1000, doc="take-off climb, m above home"),
                # BAT_*_THR and COM_LOW_BAT_ACT are appended by sim.failsafes.attach().
                "SIM_SPEEDUP": Param(speedup, read_only=True, doc="sim per wall time, 0 unpaced"),
            }
        )

    def rtl_altitude(self, params: Params, home_alt: float, alt: float) -> float:
        return max(alt, home_alt + params["RTL_RETURN_ALT"])

    def gcs_loss(self, params: Params) -> float | None:
        return params["COM_DL_LOSS_T"] if int(params["NAV_DLL_ACT"]) in _DLL_ACTION else None

    def gcs_loss_action(self, params: Params, mode: FlightMode) -> FlightMode | None:
        action = _DLL_ACTION.get(int(params["NAV_DLL_ACT"]))
        if action is None or action is mode:
            return None
        if action is FlightMode.LOITER and mode in (FlightMode.RTL, FlightMode.LAND):
            return None  # never from a return or a landing back to a hold
        return action

    def fence_action(self, params: Params) -> FenceResponse | None:
        mode = _GF_ACTION.get(int(params["GF_ACTION"]))
        return FenceResponse(mode) if mode is not None else None

    # ---- missions ----------------------------------------------------------------------------
    def mission_start(self, ap, first: float) -> bool:
        if not ap.mission:
            return False
        ap.armed = True
        if first >= 0 and not ap.set_current(int(first)):
            return False
        return ap.set_mode(FlightMode.AUTO)
