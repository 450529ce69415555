"""What the autopilot (sim.autopilot) navigates by between steps: an Orbit to hold (loiter, RTL,
GUIDED) and the NavState of the mission item being flown (its leg, its progress round a loiter
circle, the DO_JUMP counts). Orbit is importable from sim.autopilot too."""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass
class Orbit:
    """A circle to hold: centre (north, east), radius, direction and altitude."""

    centre: tuple[float, float]
    radius: float
    clockwise: bool
    alt: float


@dataclass
class NavState:
    """Progress through the current mission item."""

    leg_start: tuple[float, float] | None = None
    leg_checked: bool = False  # the waypoint leg's start was checked against the aircraft
    arrived: bool = False  # reached the loiter circle of a loiter item
    turned: float = 0.0  # radians flown round a loiter circle
    last_bearing: float | None = None
    arrive_time: float = 0.0
    jumps: dict[int, int] = field(default_factory=dict)  # DO_JUMP seq -> repeats done
    orbit: Orbit | None = None  # the home orbit of a NAV_RETURN_TO_LAUNCH item
    climb_to: tuple[float, float] | None = None  # far end of a take-off's climb-out line

    def circle_progress(
        self,
        centre: tuple[float, float],
        radius: float,
        clockwise: bool,
        pos: tuple[float, float],
        now: float,
    ) -> bool:
        """Progress round a loiter circle: True on the step the aircraft first reaches it
        (within 20 % of the radius, at least 30 m; arrive_time is then now); once there, the
        radians flown in the circle's direction add up in turned."""
        rn, re = pos[0] - centre[0], pos[1] - centre[1]
        d = math.hypot(rn, re)
        if not self.arrived and abs(d - radius) < max(0.2 * radius, 30.0):
            self.arrived, self.arrive_time = True, now
            self.last_bearing = math.atan2(re, rn)
            return True
        if self.arrived:
            bearing = math.atan2(re, rn)
            step = (bearing - self.last_bearing + math.pi) % (2 * math.pi) - math.pi
            self.turned += step if clockwise else -step
            self.last_bearing = bearing
        return False
