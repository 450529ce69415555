"""COMMAND_LONG / COMMAND_INT handling and the mode-setting messages, each answered with a
COMMAND_ACK. Mode numbers, MISSION_START and set-current follow the vehicle's dialect
(sim.dialects: ArduPlane or PX4)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from sim import items as it
from sim import telemetry as tm
from sim.modes import SETTABLE, FlightMode

if TYPE_CHECKING:
    from sim.vehicle import SimVehicle

ACCEPTED, TEMPORARILY_REJECTED, DENIED, UNSUPPORTED, FAILED = 0, 1, 2, 3, 4

NAV_RETURN_TO_LAUNCH = 20
DO_SET_MODE, DO_JUMP, DO_CHANGE_SPEED = 176, 177, 178
DO_REPOSITION = 192
DO_SET_MISSION_CURRENT = 224
MISSION_START = 300
COMPONENT_ARM_DISARM = 400
GET_HOME_POSITION = 410
GET_MESSAGE_INTERVAL, SET_MESSAGE_INTERVAL, REQUEST_MESSAGE = 510, 511, 512
REQUEST_PROTOCOL_VERSION, REQUEST_AUTOPILOT_CAPABILITIES = 519, 520
FORCE_DISARM_MAGIC = 21196
LANDED_ON_GROUND, LANDED_IN_AIR = 1, 2  # MAV_LANDED_STATE


def _position(msg, home_alt: float) -> tuple[float, float, float | None] | None:
    """lat, lon (deg) and MSL altitude (m, None = keep) of a positional command. COMMAND_INT
    follows its frame; COMMAND_LONG altitudes are taken as MSL (MAV_FRAME_GLOBAL)."""
    if msg.get_type() == "COMMAND_INT":
        if msg.x == 0 and msg.y == 0:
            return None
        z = msg.z if math.isfinite(msg.z) else None
        if z is not None and msg.frame in it.RELATIVE_FRAMES:
            z += home_alt
        elif msg.frame not in it.GLOBAL_FRAMES:
            z = None
        return msg.x * 1e-7, msg.y * 1e-7, z
    lat, lon = msg.param5, msg.param6
    if not (math.isfinite(lat) and math.isfinite(lon)) or (lat == 0 and lon == 0):
        return None
    return lat, lon, msg.param7 if math.isfinite(msg.param7) else None


def set_mode_result(v: SimVehicle, mode: FlightMode | None) -> int:
    """Enter mode (decoded by the dialect); the MAV_RESULT of the attempt."""
    if mode is None or mode not in SETTABLE:
        return UNSUPPORTED
    return ACCEPTED if v.autopilot.set_mode(mode) else DENIED


def set_mode_message(v: SimVehicle, base_mode: int, custom_mode: int) -> int:
    """SET_MODE (#11): the packed custom_mode, flagged by MAV_MODE_FLAG_CUSTOM_MODE_ENABLED."""
    return set_mode_result(v, v.dialect.decode_set_mode(int(base_mode), int(custom_mode)))


def handle(v: SimVehicle, msg) -> None:
    """Execute a COMMAND_LONG or COMMAND_INT addressed to us and send its COMMAND_ACK."""
    result = execute(v, msg)
    v.send(
        v.link.mav.command_ack_encode(
            msg.command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()
        )
    )
    v.after_command(msg.command)


def execute(v: SimVehicle, msg) -> int:
    """Run one command; returns its MAV_RESULT."""
    ap = v.autopilot
    c, p1, p2 = msg.command, msg.param1, msg.param2
    if c == COMPONENT_ARM_DISARM:
        if p1 >= 0.5:
            ap.armed = True
            return ACCEPTED
        on_ground = getattr(ap, "landed_state", LANDED_IN_AIR) == LANDED_ON_GROUND
        if on_ground or int(p2) == FORCE_DISARM_MAGIC:
            ap.armed = False  # in the air the sim keeps circling; the mission pauses
            return ACCEPTED
        return DENIED  # an aircraft in flight refuses a normal disarm (both autopilots do)
    if c == DO_SET_MODE:
        return set_mode_result(v, v.dialect.decode_do_set_mode(p1, p2, msg.param3))
    if c == MISSION_START:
        first = p1 if math.isfinite(p1) else -1.0
        return ACCEPTED if v.dialect.mission_start(ap, first) else DENIED
    if c == DO_SET_MISSION_CURRENT:
        return ACCEPTED if ap.set_current(int(p1)) else DENIED
    if c == DO_CHANGE_SPEED:
        if not p2 > 0:
            return ACCEPTED if p2 == -1 else DENIED
        ap.change_speed(p2)
        return ACCEPTED
    if c == DO_REPOSITION:
        pos = _position(msg, v.home_alt)
        if pos is None:
            return DENIED
        lat, lon, alt = pos
        if p1 > 0:
            ap.change_speed(p1)
        ap.reposition(lat, lon, alt, msg.param3 if math.isfinite(msg.param3) else 0.0)
        return ACCEPTED
    if c == NAV_RETURN_TO_LAUNCH:
        ap.return_to_launch()
        return ACCEPTED
    if c == SET_MESSAGE_INTERVAL:
        return ACCEPTED if v.telemetry.set_interval(int(p1), p2, v.sim_time) else UNSUPPORTED
    if c == GET_MESSAGE_INTERVAL:
        mid = int(p1)
        v.send(v.link.mav.message_interval_encode(mid, v.telemetry.interval_us(mid)))
        return ACCEPTED
    if c == REQUEST_MESSAGE:
        return ACCEPTED if v.send_now(int(p1)) else UNSUPPORTED
    if c == GET_HOME_POSITION:
        v.send_now(tm.HOME_POSITION)
        return ACCEPTED
    if c == REQUEST_AUTOPILOT_CAPABILITIES:
        v.send_now(tm.AUTOPILOT_VERSION)
        return ACCEPTED
    return UNSUPPORTED
