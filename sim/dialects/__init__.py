"""Autopilot dialects: the conventions a simulated aircraft keeps on the wire so that a ground
station written for that autopilot works unchanged. One module per autopilot, chosen by name
(vehicles.spec.AUTOPILOTS, `autopilot = "ardupilot" | "px4"` in a vehicle TOML):

    dialect_for("ardupilot") -> sim.dialects.ardupilot.ArduPilotDialect
    dialect_for("px4")       -> sim.dialects.px4.Px4Dialect

A dialect says: the HEARTBEAT identity and mode numbers (and their reverse for SET_MODE and
MAV_CMD_DO_SET_MODE), the mission conventions (home at item 0 or not, the first flown item,
MISSION_CURRENT, what happens when the mission ends), the parameter table with the autopilot's
own names, and how those parameters decide the GCS-loss and fence actions."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

from sim import items as it
from sim.modes import FlightMode
from sim.params import Airframe, Params

#: ArduPilot's home-at-item-0 convention, on by default as on a real ArduPilot (and the gcs writes
#: home at seq 0 for it). False keeps the sim's earlier conventions (item 0 flown, no home item,
#: AUTO loitering at the end) for an old GCS script that uploads its plan from seq 0; `python -m
#: sim` and SimRunner take it per run (ardupilot_home_at_zero).
ARDUPILOT_HOME_AT_ZERO = True

MISSION_STATE_NO_MISSION, MISSION_STATE_NOT_STARTED, MISSION_STATE_ACTIVE = 1, 2, 3
MISSION_STATE_PAUSED, MISSION_STATE_COMPLETE = 4, 5
# MAV_MODE_FLAG bits
FLAG_CUSTOM, FLAG_TEST, FLAG_AUTO, FLAG_GUIDED = 1, 2, 4, 8
FLAG_STABILIZE, FLAG_HIL, FLAG_MANUAL, FLAG_ARMED = 16, 32, 64, 128


@dataclass(frozen=True)
class FenceResponse:
    """What a breach makes the autopilot do: a mode, and whether GUIDED heads for the fence
    return point (else home)."""

    mode: FlightMode
    to_return_point: bool = False


@dataclass(frozen=True)
class MissionCurrent:
    """The fields of one MISSION_CURRENT."""

    seq: int
    total: int
    state: int
    in_mission_mode: int  # mission_mode: 1 in a mode that flies the mission, 2 suspended


class Dialect(ABC):
    """Conventions shared by both autopilots; each subclass fills in its own."""

    name = ""
    autopilot = 0  # MAV_AUTOPILOT
    home_at_zero = False
    flight_sw_version = 0
    capabilities = 0
    #: internal setting -> this autopilot's parameter name (see setting()).
    NAMES: dict[str, str] = {}

    # ---- modes -------------------------------------------------------------------------------
    @abstractmethod
    def custom_mode(self, mode: FlightMode) -> int:
        """HEARTBEAT custom_mode for a flight mode."""

    @abstractmethod
    def base_mode(self, mode: FlightMode, armed: bool) -> int:
        """HEARTBEAT base_mode flags for a flight mode."""

    @abstractmethod
    def decode_custom_mode(self, custom_mode: int) -> FlightMode | None:
        """The flight mode a packed custom_mode asks for; None if we do not fly it."""

    @abstractmethod
    def decode_do_set_mode(self, p1: float, p2: float, p3: float) -> FlightMode | None:
        """MAV_CMD_DO_SET_MODE params -> flight mode; None if unsupported."""

    def decode_set_mode(self, base_mode: int, custom_mode: int) -> FlightMode | None:
        """SET_MODE (#11): both autopilots take the packed custom_mode when flagged."""
        if base_mode & FLAG_CUSTOM:
            return self.decode_custom_mode(custom_mode)
        return None

    def mode_name(self, mode: FlightMode) -> str:
        """The mode in the autopilot's own words (STATUSTEXT)."""
        return mode.value

    # ---- parameters ----------------------------------------------------------------------------
    @abstractmethod
    def params(self, airframe: Airframe) -> Params:
        """The parameter table, with this autopilot's names."""

    def setting(self, params: Params, key: str) -> float:
        """An internal setting (cruise, roll_limit_deg, wp_radius, loiter_radius, rtl_radius,
        l1_period, l1_damping) read through this autopilot's parameter name."""
        return params[self.NAMES[key]]

    def set_setting(self, params: Params, key: str, value: float) -> bool:
        """Write an internal setting (e.g. a DO_CHANGE_SPEED that keeps the cruise speed)."""
        return params.set(self.NAMES[key], value)

    @abstractmethod
    def rtl_altitude(self, params: Params, home_alt: float, alt: float) -> float:
        """MSL altitude to return at, from the aircraft's altitude now."""

    @abstractmethod
    def gcs_loss(self, params: Params) -> float | None:
        """Seconds of GCS silence that trigger the GCS-loss failsafe; None when it is off."""

    @abstractmethod
    def gcs_loss_action(self, params: Params, mode: FlightMode) -> FlightMode | None:
        """The mode the GCS-loss failsafe switches to from mode; None = fly on."""

    def fence_enabled(self, params: Params) -> bool:
        """Whether breaches are checked at all."""
        return True

    @abstractmethod
    def fence_action(self, params: Params) -> FenceResponse | None:
        """What a new breach makes the aircraft do; None = report only."""

    # ---- missions ----------------------------------------------------------------------------
    @property
    def first_item(self) -> int:
        """The first mission item AUTO flies (1 when item 0 is home)."""
        return 1 if self.home_at_zero else 0

    def home_item(self, lat: float, lon: float, alt_msl: float) -> it.Item:
        """Item 0 as an autopilot that keeps home in the mission stores it."""
        return it.Item(
            0, it.FRAME_GLOBAL, it.NAV_WAYPOINT, 0, 1, 0.0, 0.0, 0.0, 0.0,
            int(round(lat * 1e7)), int(round(lon * 1e7)), float(alt_msl), it.MISSION,
        )  # fmt: skip

    def stored_mission(self, items: list[it.Item], home: it.Item) -> list[it.Item]:
        """The mission list as stored (and downloaded) after an accepted upload."""
        return list(items)

    def set_current_seq(self, seq: int, count: int) -> int | None:
        """The item MISSION_SET_CURRENT / DO_SET_MISSION_CURRENT seq selects; None = refused."""
        return seq if 0 <= seq < count else None

    @abstractmethod
    def mission_start(self, ap, first: float) -> bool:
        """MAV_CMD_MISSION_START (param1 first_item) on autopilot ap; False = DENIED."""

    def mission_end(self) -> FlightMode | None:
        """The mode the autopilot changes to when the mission is complete (None = stay in
        AUTO, circling the last waypoint)."""
        return None

    def mission_current(
        self, count: int, current: int, complete: bool, in_auto: bool
    ) -> MissionCurrent:
        """MISSION_CURRENT for a stored mission of count items."""
        if count == 0:
            return MissionCurrent(0, 0, MISSION_STATE_NO_MISSION, int(in_auto))
        if complete:
            # seq = total once complete: MAVSDK's mission progress and the gcs read "done".
            return MissionCurrent(count, count, MISSION_STATE_COMPLETE, 1 if in_auto else 2)
        if in_auto:
            state = MISSION_STATE_ACTIVE
        else:
            state = MISSION_STATE_PAUSED if current else MISSION_STATE_NOT_STARTED
        return MissionCurrent(current, count, state, 1 if in_auto else 2)


def dialect_for(name: str, home_at_zero: bool | None = None) -> Dialect:
    """The dialect called name (one of vehicles.spec.AUTOPILOTS). home_at_zero (ArduPilot only):
    None = ARDUPILOT_HOME_AT_ZERO. ValueError with a one-line message for an unknown name."""
    from sim.dialects.ardupilot import ArduPilotDialect
    from sim.dialects.px4 import Px4Dialect

    if name == "ardupilot":
        return ArduPilotDialect(ARDUPILOT_HOME_AT_ZERO if home_at_zero is None else home_at_zero)
    if name == "px4":
        return Px4Dialect()
    raise ValueError(f"unknown autopilot {name!r}: expected ardupilot or px4")
