"""Inner control loops for the airframe: bank and pitch attitude to aileron/elevator/rudder, and a
simple energy loop (altitude -> climb rate -> pitch, airspeed -> throttle). JSBSim's packaged
autopilots have no autothrottle, so the sim closes every loop itself."""

from __future__ import annotations

import math
from dataclasses import dataclass

from sim.fdm import FdmState
from sim.geo import GRAVITY


def clamp(x: float, lo: float, hi: float) -> float:
    """x limited to [lo, hi]."""
    return lo if x < lo else hi if x > hi else x


@dataclass
class Gains:
    """Loop gains, tuned for the J3Cub at 19..34 m/s (see tools/bench/sim.py for the figures)."""

    roll_kp: float = 5.0  # aileron per rad of bank error
    roll_ki: float = 1.0
    roll_kd: float = 1.0  # aileron per rad/s of roll rate
    roll_rate_limit: float = math.radians(30.0)  # bank command slew, rad/s
    pitch_kp: float = 3.0  # elevator per rad of pitch error
    pitch_ki: float = 1.5
    pitch_kd: float = 0.6
    yaw_kbeta: float = 4.0  # rudder per rad of sideslip
    yaw_kr: float = -1.0  # rudder per rad/s of yaw-rate error (coordinated-turn rate)
    alt_kp: float = 0.25  # climb rate (m/s) per metre of altitude error
    climb_kp: float = 0.05  # pitch (rad) per m/s of climb-rate error
    climb_ki: float = 0.02
    speed_kp: float = 0.3  # throttle per m/s of airspeed error
    speed_ki: float = 0.06
    climb_throttle: float = 0.06  # throttle per m/s of commanded climb
    turn_pitch: float = 0.15  # pitch (rad) per unit of load-factor increase in a turn
    max_pitch: float = math.radians(15.0)
    min_pitch: float = math.radians(-12.0)


class Controller:
    """Turns (bank, altitude, airspeed) commands into normalised stick and throttle."""

    def __init__(
        self, trim_elevator: float, trim_throttle: float, max_climb_mps: float, gains: Gains
    ) -> None:
        self.g = gains
        self.trim_elevator = trim_elevator
        self.trim_throttle = trim_throttle
        self.max_climb = max_climb_mps
        self._roll_i = 0.0
        self._pitch_i = 0.0
        self._climb_i = 0.0
        self._speed_i = 0.0
        self._throttle = trim_throttle
        self._bank = 0.0

    def update(
        self, s: FdmState, dt: float, bank_cmd: float, alt_cmd: float, speed_cmd: float
    ) -> tuple[float, float, float, float]:
        """One control step; returns (aileron, elevator, rudder, throttle)."""
        g = self.g
        # Lateral: bank attitude with roll-rate damping, rudder against sideslip and yaw rate error.
        step = g.roll_rate_limit * dt
        self._bank = clamp(bank_cmd, self._bank - step, self._bank + step)
        e_roll = self._bank - s.roll
        self._roll_i = clamp(self._roll_i + e_roll * dt * g.roll_ki, -0.2, 0.2)
        aileron = clamp(g.roll_kp * e_roll - g.roll_kd * s.p + self._roll_i, -1.0, 1.0)
        v = max(s.true_airspeed, 5.0)
        r_cmd = GRAVITY * math.tan(s.roll) / v * math.cos(s.roll)
        rudder = clamp(-g.yaw_kbeta * s.beta + g.yaw_kr * (r_cmd - s.r), -1.0, 1.0)
        # Vertical: altitude error -> climb-rate command -> pitch; turns need extra lift.
        climb_cmd = clamp(g.alt_kp * (alt_cmd - s.alt_m), -self.max_climb, self.max_climb)
        # Airspeed has priority: short of speed, trade climb for speed (pitch down).
        deficit = max(0.0, speed_cmd - s.airspeed - 1.0)
        climb_cmd = min(climb_cmd, self.max_climb * max(0.0, 1.0 - deficit / 3.0))
        surplus = max(0.0, s.airspeed - speed_cmd - 1.0)
        climb_cmd = max(climb_cmd, -self.max_climb * max(0.0, 1.0 - surplus / 3.0))
        e_climb = climb_cmd - (-s.v_down)
        if not (self._throttle >= 1.0 and e_climb > 0):
            self._climb_i = clamp(self._climb_i + e_climb * dt * g.climb_ki, -0.15, 0.25)
        turn_lift = g.turn_pitch * (1.0 / max(math.cos(s.roll), 0.5) - 1.0)
        flight_path = math.asin(clamp(climb_cmd / v, -0.5, 0.5))
        pitch_cmd = clamp(
            g.climb_kp * e_climb + self._climb_i + flight_path + turn_lift,
            g.min_pitch,
            g.max_pitch,
        )
        e_pitch = pitch_cmd - s.pitch
        self._pitch_i = clamp(self._pitch_i + e_pitch * dt * g.pitch_ki, -0.4, 0.4)
        elevator = clamp(
            self.trim_elevator - (g.pitch_kp * e_pitch - g.pitch_kd * s.q + self._pitch_i),
            -1.0,
            1.0,
        )
        # Airspeed by throttle, with feed-forward for commanded climbs.
        e_speed = speed_cmd - s.airspeed
        self._speed_i = clamp(self._speed_i + e_speed * dt * g.speed_ki, -0.5, 0.5)
        throttle = clamp(
            self.trim_throttle
            + g.speed_kp * e_speed
            + self._speed_i
            + g.climb_throttle * climb_cmd,
            0.0,
            1.0,
        )
        self._throttle = throttle
        return aileron, elevator, rudder, throttle
