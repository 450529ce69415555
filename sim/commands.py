"""COMMAND_LONG / COMMAND_INT handling and the mode-setting messages, each answered with a
COMMAND_ACK. Modes use ArduPlane numbering (the vehicle reports MAV_AUTOPILOT_ARDUPILOTMEGA)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from sim import autopilot as apm
from sim import items as it
from sim import telemetry as tm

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


def set_mode_from(v: SimVehicle, base_mode: float, custom_mode: float) -> int:
    """DO_SET_MODE / SET_MODE: the custom mode when flagged, else the AUTO/GUIDED base flags."""
    base, custom = int(base_mode), int(custom_mode)
    ap = v.autopilot
    if base & tm.FLAG_CUSTOM:
        mode = custom
    elif base & tm.FLAG_AUTO:
        mode = apm.MODE_AUTO
    elif base & tm.FLAG_GUIDED:
        mode = apm.MODE_GUIDED
    else:
        return DENIED
    if mode not in apm.SETTABLE_MODES:
        return UNSUPPORTED
    return ACCEPTED if ap.set_mode(mode) else DENIED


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
        if int(p2) == FORCE_DISARM_MAGIC:
            ap.armed = False  # in the air the sim keeps circling; the mission pauses
            return ACCEPTED
        return DENIED  # an aircraft in flight refuses a normal disarm
    if c == DO_SET_MODE:
        return set_mode_from(v, p1, p2)
    if c == MISSION_START:
        return ACCEPTED if ap.start_mission(int(p1) if p1 >= 1 else 0) else DENIED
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
