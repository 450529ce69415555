"""Telemetry: which messages the vehicle streams, at what interval (sim seconds, changeable by
SET_MESSAGE_INTERVAL), and how each is built from the vehicle's state."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from sim import wind
from sim.link import mavlink

if TYPE_CHECKING:
    from sim.vehicle import SimVehicle

HEARTBEAT, SYS_STATUS, SYSTEM_TIME = 0, 1, 2
ATTITUDE, GLOBAL_POSITION_INT, MISSION_CURRENT = 30, 33, 42
VFR_HUD, BATTERY_STATUS, AUTOPILOT_VERSION = 74, 147, 148
FENCE_STATUS, WIND, HOME_POSITION, EXTENDED_SYS_STATE = 162, 168, 242, 245
PROTOCOL_VERSION = 300

#: message id -> default interval in sim seconds (0 = off until requested).
DEFAULT_INTERVALS = {
    HEARTBEAT: 1.0,
    SYS_STATUS: 1.0,
    SYSTEM_TIME: 1.0,
    ATTITUDE: 0.25,
    GLOBAL_POSITION_INT: 0.25,
    MISSION_CURRENT: 1.0,
    VFR_HUD: 0.5,
    BATTERY_STATUS: 1.0,
    FENCE_STATUS: 1.0,
    WIND: 1.0,  # ArduPlane streams WIND in EXTRA3 (SRn_EXTRA3, 1 Hz by default)
    HOME_POSITION: 5.0,
    EXTENDED_SYS_STATE: 0.0,
    AUTOPILOT_VERSION: 0.0,
}

MAV_TYPE_FIXED_WING = 1
MAV_STATE_STANDBY, MAV_STATE_ACTIVE = 3, 4
MAV_LANDED_STATE_ON_GROUND, MAV_LANDED_STATE_IN_AIR = 1, 2


class Telemetry:
    """Interval schedule per message id, in sim time."""

    def __init__(self) -> None:
        self.intervals = dict(DEFAULT_INTERVALS)
        self._next = {mid: 0.0 for mid in self.intervals}

    def set_interval(self, msg_id: int, interval_us: float, now: float) -> bool:
        """SET_MESSAGE_INTERVAL semantics: -1 off, 0 default, >0 microseconds."""
        if msg_id not in DEFAULT_INTERVALS:
            return False
        if interval_us < 0:
            self.intervals[msg_id] = 0.0
        elif interval_us == 0:
            self.intervals[msg_id] = DEFAULT_INTERVALS[msg_id]
        else:
            self.intervals[msg_id] = max(interval_us * 1e-6, 0.001)
        self._next[msg_id] = now
        return True

    def interval_us(self, msg_id: int) -> int:
        """The current interval for MESSAGE_INTERVAL (-1 = off, 0 = unknown message)."""
        if msg_id not in self.intervals:
            return 0
        iv = self.intervals[msg_id]
        return int(iv * 1e6) if iv > 0 else -1

    def due(self, now: float) -> list[int]:
        """Message ids whose time has come; reschedules them."""
        out = []
        for mid, iv in self.intervals.items():
            if iv > 0 and now >= self._next[mid]:
                out.append(mid)
                nxt = self._next[mid] + iv
                self._next[mid] = nxt if nxt > now else now + iv
        return out


def build(v: SimVehicle, msg_id: int) -> mavlink.MAVLink_message | None:
    """The message msg_id describing vehicle v now, or None if v has nothing to say."""
    m = v.link.mav
    s = v.fdm.state
    ap = v.autopilot
    t_ms = int(v.sim_time * 1000)
    d = v.dialect
    if msg_id == HEARTBEAT:
        # identity, base_mode flags and custom_mode in the autopilot's own numbering
        on_ground = (
            getattr(ap, "landed_state", MAV_LANDED_STATE_IN_AIR) == MAV_LANDED_STATE_ON_GROUND
        )
        return m.heartbeat_encode(
            MAV_TYPE_FIXED_WING,
            d.autopilot,
            d.base_mode(ap.mode, ap.armed),
            d.custom_mode(ap.mode),
            MAV_STATE_STANDBY if on_ground else MAV_STATE_ACTIVE,
        )
    if msg_id == GLOBAL_POSITION_INT:
        # hdg is the vehicle's heading (yaw), as MAVLink defines it and ArduPilot sends it; in
        # wind it differs from the course over ground, which vx/vy carry.
        heading = math.degrees(s.yaw) % 360.0
        return m.global_position_int_encode(
            t_ms,
            int(round(s.lat_deg * 1e7)),
            int(round(s.lon_deg * 1e7)),
            int(round(s.alt_m * 1000)),
            int(round((s.alt_m - v.home_alt) * 1000)),
            int(round(s.v_north * 100)),
            int(round(s.v_east * 100)),
            int(round(s.v_down * 100)),
            int(round(heading * 100)) % 36000,
        )
    if msg_id == ATTITUDE:
        yaw = (s.yaw + math.pi) % (2 * math.pi) - math.pi
        return m.attitude_encode(t_ms, s.roll, s.pitch, yaw, s.p, s.q, s.r)
    if msg_id == VFR_HUD:
        return m.vfr_hud_encode(
            s.airspeed,
            math.hypot(s.v_north, s.v_east),
            int(math.degrees(s.yaw) % 360.0),
            int(round(s.throttle * 100)),
            s.alt_m,
            -s.v_down,
        )
    if msg_id == SYS_STATUS:
        sensors = 0x0020 | 0x0008 | 0x0001 | 0x0002 | 0x0004 | 0x8000 | 0x2000 | 0x1000
        return m.sys_status_encode(
            sensors,
            sensors,
            sensors,
            200,
            int(v.battery_voltage() * 1000),
            int(v.battery_current() * 100),
            int(v.battery_remaining()),
            0,
            0,
            0,
            0,
            0,
            0,
        )
    if msg_id == BATTERY_STATUS:
        # The fuel tank as ArduPilot's FuelFlow monitor reports it (sim.energy): function and
        # type UNKNOWN as ArduPilot sends them, 1.0 V, "cA" = L/h x 100, "mAh" = mL burnt.
        cells = [int(v.battery_voltage() * 1000)] + [65535] * 9
        return m.battery_status_encode(
            0,
            0,
            0,
            32767,
            cells,
            int(v.battery_current() * 100),
            int(v.energy.consumed_ml()),
            -1,
            int(v.battery_remaining()),
        )
    if msg_id == SYSTEM_TIME:
        return m.system_time_encode(int((v.epoch_s + v.sim_time) * 1e6), t_ms)
    if msg_id == HOME_POSITION:
        lat, lon = v.home_latlon
        return m.home_position_encode(
            int(round(lat * 1e7)),
            int(round(lon * 1e7)),
            int(round(v.home_alt * 1000)),
            0.0,
            0.0,
            0.0,
            [1.0, 0.0, 0.0, 0.0],
            0.0,
            0.0,
            0.0,
            int(v.sim_time * 1e6),
        )
    if msg_id == MISSION_CURRENT:
        # seq, total and state as the dialect counts them (ArduPilot: total leaves out home)
        c = d.mission_current(len(ap.mission), ap.current, ap.complete, ap.in_mission_mode)
        return m.mission_current_encode(c.seq, c.total, c.state, c.in_mission_mode)
    if msg_id == FENCE_STATUS:
        f = v.fence
        if not f.zones:
            return None
        return m.fence_status_encode(
            int(f.breached),
            min(f.breach_count, 65535),
            3 if f.breached else 0,
            f.breach_time_ms,
            0,
        )
    if msg_id == WIND:
        # ardupilotmega.xml: direction "that wind is coming from", speed "in ground plane";
        # speed_z as ArduPilot fills it (the wind's NED down component). The sim knows the wind:
        # it reports the steady wind, what an estimator converges to under the turbulence.
        from_deg, speed = wind.from_velocity(*v.fdm.wind.air_velocity())
        return m.wind_encode(from_deg, speed, 0.0)
    if msg_id == EXTENDED_SYS_STATE:
        # vtol_state 0 (not a VTOL); landed_state as the autopilot tracks it (IN_AIR by default)
        return m.extended_sys_state_encode(
            0, int(getattr(ap, "landed_state", MAV_LANDED_STATE_IN_AIR))
        )
    if msg_id == AUTOPILOT_VERSION:
        return m.autopilot_version_encode(
            d.capabilities,
            d.flight_sw_version,
            0,
            0,
            0,
            [0] * 8,
            [0] * 8,
            [0] * 8,
            0,
            0,
            v.sysid,
        )
    return None
