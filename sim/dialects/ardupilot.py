"""ArduPlane's conventions (MAV_AUTOPILOT_ARDUPILOTMEGA, MAV_TYPE_FIXED_WING).

Sources:
- Mode numbers: ArduPlane's Mode::Number, the PLANE_MODE enum of ardupilotmega.xml
  (ardupilot.org/plane/docs/flight-modes.html): MANUAL 0, CIRCLE 1, ..., AUTO 10, RTL 11,
  LOITER 12, TAKEOFF 13, GUIDED 15, AUTOLAND 26 (ArduPlane 4.6's fixed-wing AUTOLAND mode,
  mode_autoland.cpp: an approach into the take-off direction and a landing at home).
- HEARTBEAT base_mode as ArduPlane's send_heartbeat builds it: CUSTOM_MODE_ENABLED always,
  GUIDED|STABILIZE in the navigating modes, MANUAL_INPUT with stick mixing (the default), and
  never AUTO_ENABLED ("does not match what APM does in any mode").
- Mission item 0 is home: "the first mission command (index 0) is the home location"
  (ardupilot.org/plane/docs/common-mavlink-mission-command-messages-mav_cmd.html); whatever a GCS
  uploads at seq 0 is overwritten by home, AUTO starts at 1 (AP_Mission's
  AP_MISSION_FIRST_REAL_COMMAND), and AP_Mission::set_current_cmd turns 0 into 1 ("the user wants
  to completely restart the mission") and refuses a mission holding home only.
- MISSION_CURRENT.total excludes home (GCS_MAVLINK::send_mission_current, as the MAVLink
  message definition asks); on completion ArduPlane's exit_mission_callback switches to RTL
  ("Mission complete, changing mode to RTL").
- MAV_CMD_MISSION_START: ArduPlane sets AUTO and ignores the item params (GCS_Mavlink.cpp).
- MAV_CMD_DO_SET_MODE: param1 base mode with MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, param2 the mode
  number (GCS_MAVLINK::_set_mode_common; what MAVSDK's make_command_ardupilot_mode sends).
- Fence: FENCE_ACTION 0 report only, 1 RTL (home or a rally point), 6 GUIDED to the fence
  return point (ArduPlane fence.cpp; ardupilot.org/plane/docs/geofencing.html).
- GCS failsafe: FS_GCS_ENABL, FS_LONG_TIMEOUT, FS_LONG_ACTN 0 continue in AUTO (RTL in other
  modes), 1 RTL (ardupilot.org/plane/docs/apms-failsafe-function.html).
"""

from __future__ import annotations

from sim import items as it
from sim.dialects import (
    FLAG_ARMED,
    FLAG_CUSTOM,
    FLAG_GUIDED,
    FLAG_MANUAL,
    FLAG_STABILIZE,
    MISSION_STATE_ACTIVE,
    MISSION_STATE_COMPLETE,
    MISSION_STATE_NO_MISSION,
    MISSION_STATE_NOT_STARTED,
    MISSION_STATE_PAUSED,
    Dialect,
    FenceResponse,
    MissionCurrent,
)
from sim.link import mavlink
from sim.modes import FlightMode
from sim.params import Airframe, Params, default_params

MAV_AUTOPILOT_ARDUPILOTMEGA = 3
PLANE_MANUAL, PLANE_CIRCLE, PLANE_AUTO, PLANE_RTL = 0, 1, 10, 11
PLANE_LOITER, PLANE_TAKEOFF, PLANE_GUIDED, PLANE_AUTOLAND = 12, 13, 15, 26

_ENCODE = {
    FlightMode.MANUAL: PLANE_MANUAL,
    FlightMode.AUTO: PLANE_AUTO,
    FlightMode.RTL: PLANE_RTL,
    FlightMode.LOITER: PLANE_LOITER,
    FlightMode.TAKEOFF: PLANE_TAKEOFF,
    FlightMode.GUIDED: PLANE_GUIDED,
    FlightMode.LAND: PLANE_AUTOLAND,  # a mission landing is a NAV_LAND flown in AUTO
}
_DECODE = {
    PLANE_AUTO: FlightMode.AUTO,
    PLANE_RTL: FlightMode.RTL,
    PLANE_LOITER: FlightMode.LOITER,
    PLANE_CIRCLE: FlightMode.LOITER,  # CIRCLE: a gentle circle where it is, as LOITER here
    PLANE_TAKEOFF: FlightMode.TAKEOFF,
    PLANE_GUIDED: FlightMode.GUIDED,
    PLANE_AUTOLAND: FlightMode.LAND,
}
_NAMES = {PLANE_MANUAL: "MANUAL", PLANE_AUTO: "AUTO", PLANE_RTL: "RTL", PLANE_LOITER: "LOITER"}
_NAMES |= {PLANE_TAKEOFF: "TAKEOFF", PLANE_GUIDED: "GUIDED", PLANE_AUTOLAND: "AUTOLAND"}


class ArduPilotDialect(Dialect):
    """ArduPlane 4.6 as seen over MAVLink. home_at_zero=False keeps the sim's earlier mission
    conventions (no home item, item 0 flown, AUTO loitering at the end) for a GCS that uploads
    its plan from seq 0; see sim.dialects.ARDUPILOT_HOME_AT_ZERO."""

    name = "ardupilot"
    autopilot = MAV_AUTOPILOT_ARDUPILOTMEGA
    flight_sw_version = (
        (4 << 24) | (6 << 16) | (2 << 8) | 255
    )  # 4.6.2, FIRMWARE_VERSION_TYPE_OFFICIAL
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
        "cruise": "AIRSPEED_CRUISE",
        "roll_limit_deg": "ROLL_LIMIT_DEG",
        "wp_radius": "WP_RADIUS",
        "loiter_radius": "WP_LOITER_RAD",
        "rtl_radius": "RTL_RADIUS",
        "l1_period": "NAVL1_PERIOD",
        "l1_damping": "NAVL1_DAMPING",
        "takeoff_alt": "TKOFF_ALT",
    }

    def __init__(self, home_at_zero: bool = True) -> None:
        self.home_at_zero = home_at_zero

    # ---- modes -------------------------------------------------------------------------------
    def custom_mode(self, mode: FlightMode) -> int:
        return _ENCODE[mode]

    def base_mode(self, mode: FlightMode, armed: bool) -> int:
        base = FLAG_CUSTOM | FLAG_MANUAL  # stick mixing on: manual input in every mode
        if mode is not FlightMode.MANUAL:
            base |= FLAG_STABILIZE | FLAG_GUIDED
        return base | (FLAG_ARMED if armed else 0)

    def decode_custom_mode(self, custom_mode: int) -> FlightMode | None:
        return _DECODE.get(int(custom_mode))

    def decode_do_set_mode(self, p1: float, p2: float, p3: float) -> FlightMode | None:
        if int(p1) & FLAG_CUSTOM:
            return self.decode_custom_mode(int(p2))
        return None  # ArduPilot takes a mode change only as a custom mode

    def mode_name(self, mode: FlightMode) -> str:
        return _NAMES.get(_ENCODE[mode], mode.value)

    # ---- parameters ----------------------------------------------------------------------------
    def params(self, airframe: Airframe) -> Params:
        return default_params(airframe)

    def rtl_altitude(self, params: Params, home_alt: float, alt: float) -> float:
        rel = params["RTL_ALTITUDE"]  # metres above home; -1 = return at the current altitude
        return home_alt + rel if rel >= 0 else alt

    def gcs_loss(self, params: Params) -> float | None:
        return params["FS_LONG_TIMEOUT"] if params["FS_GCS_ENABL"] >= 0.5 else None

    def gcs_loss_action(self, params: Params, mode: FlightMode) -> FlightMode | None:
        if int(params["FS_LONG_ACTN"]) == 1:
            return None if mode is FlightMode.RTL else FlightMode.RTL
        # 0: "continue" in AUTO (a landing is flown in AUTO too); RTL from any other mode
        if mode in (FlightMode.AUTO, FlightMode.RTL, FlightMode.LAND):
            return None
        return FlightMode.RTL

    def fence_enabled(self, params: Params) -> bool:
        return params["FENCE_ENABLE"] >= 0.5

    def fence_action(self, params: Params) -> FenceResponse | None:
        action = int(params["FENCE_ACTION"])
        if action == 1:
            return FenceResponse(FlightMode.RTL)
        if action == 6:
            return FenceResponse(FlightMode.GUIDED, to_return_point=True)
        return None

    # ---- missions ----------------------------------------------------------------------------
    def stored_mission(self, items: list[it.Item], home: it.Item) -> list[it.Item]:
        if not self.home_at_zero:
            return list(items)
        return [home, *items[1:]]  # seq 0 is kept as a slot, its content replaced by home

    def set_current_seq(self, seq: int, count: int) -> int | None:
        if not self.home_at_zero:
            return super().set_current_seq(seq, count)
        if count <= 1 or not 0 <= seq < count:
            return None
        return max(seq, 1)

    def mission_start(self, ap, first: float) -> bool:
        return ap.set_mode(FlightMode.AUTO)

    def mission_end(self) -> FlightMode | None:
        return FlightMode.RTL if self.home_at_zero else None

    def mission_current(
        self, count: int, current: int, complete: bool, in_auto: bool
    ) -> MissionCurrent:
        if not self.home_at_zero:
            return super().mission_current(count, current, complete, in_auto)
        total = max(count - 1, 0)  # home is not counted
        mode = 1 if in_auto else 2
        if total == 0:
            return MissionCurrent(0, 0, MISSION_STATE_NO_MISSION, mode)
        if complete:
            state = MISSION_STATE_COMPLETE
        elif in_auto:
            state = MISSION_STATE_ACTIVE
        else:
            state = MISSION_STATE_PAUSED if current > 1 else MISSION_STATE_NOT_STARTED
        return MissionCurrent(max(current, 1), total, state, mode)
