"""The autopilot: flight modes, mission execution and the commands the guidance and control loops
follow. Positions are local north/east metres about home; altitudes are metres MSL."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from sim import items as it
from sim.control import Controller, clamp
from sim.fdm import FdmState
from sim.geo import LocalFrame, turn_radius
from sim.guidance import L1Guidance
from sim.params import Params

# ArduPlane custom mode numbers (the autopilot identity is MAV_AUTOPILOT_ARDUPILOTMEGA).
MODE_MANUAL, MODE_CIRCLE, MODE_AUTO, MODE_RTL, MODE_LOITER, MODE_GUIDED = 0, 1, 10, 11, 12, 15
MODE_NAMES = {MODE_AUTO: "AUTO", MODE_RTL: "RTL", MODE_LOITER: "LOITER", MODE_GUIDED: "GUIDED"}
SETTABLE_MODES = {MODE_AUTO, MODE_RTL, MODE_LOITER, MODE_GUIDED, MODE_CIRCLE}


@dataclass
class Orbit:
    """A circle to hold: centre (north, east), radius, direction and altitude."""

    centre: tuple[float, float]
    radius: float
    clockwise: bool
    alt: float


@dataclass
class _NavState:
    """Progress through the current mission item."""

    leg_start: tuple[float, float] | None = None
    arrived: bool = False  # reached the loiter circle of a loiter item
    turned: float = 0.0  # radians flown round a loiter circle
    last_bearing: float | None = None
    arrive_time: float = 0.0
    jumps: dict[int, int] = field(default_factory=dict)  # DO_JUMP seq -> repeats done
    orbit: Orbit | None = None  # the home orbit of a NAV_RETURN_TO_LAUNCH item


class Autopilot:
    """Modes AUTO, LOITER, RTL and GUIDED, the mission, and the loops that fly them."""

    def __init__(
        self,
        frame: LocalFrame,
        home_alt: float,
        controller: Controller,
        params: Params,
        min_speed: float,
        max_speed: float,
    ) -> None:
        self.frame = frame
        self.home_alt = home_alt
        self.ctl = controller
        self.params = params
        self.min_speed, self.max_speed = min_speed, max_speed
        self.guidance = L1Guidance(math.radians(params["ROLL_LIMIT_DEG"]))
        self.mode = MODE_LOITER
        self.armed = True
        self.mission: list[it.Item] = []
        self.current = 0
        self.complete = False
        self.speed_cmd = params["AIRSPEED_CRUISE"]
        self.orbit: Orbit | None = None
        self.guided_target: Orbit | None = None
        self.reached: list[int] = []  # MISSION_ITEM_REACHED seqs not yet sent
        self.current_changed = False
        self.events: list[str] = []  # STATUSTEXT lines not yet sent
        self.sim_time = 0.0
        self._nav = _NavState()
        self._pos = (0.0, 0.0)
        self._alt = home_alt
        self.bank_cmd = 0.0
        self.alt_cmd = home_alt

    # ---- geometry helpers -------------------------------------------------------------------
    def loiter_radius(self, requested: float = 0.0) -> float:
        """A loiter radius the aircraft can hold: the request, else WP_LOITER_RAD, never tighter
        than 1.1 x its turn radius at the current speed command."""
        r = abs(requested) if requested else self.params["WP_LOITER_RAD"]
        return max(r, 1.1 * turn_radius(self.speed_cmd, self.params["ROLL_LIMIT_DEG"]))

    def item_ne(self, item: it.Item) -> tuple[float, float]:
        """Local position of a mission item."""
        return self.frame.to_ne(item.lat, item.lon)

    def item_alt(self, item: it.Item) -> float:
        """MSL altitude of a mission item (relative frames are above home = launch altitude)."""
        if item.frame in it.RELATIVE_FRAMES:
            return self.home_alt + item.z
        return item.z

    # ---- commands from the endpoint ---------------------------------------------------------
    def set_mission(self, items: list[it.Item]) -> None:
        """Adopt a newly accepted mission; in AUTO, fly it from its current item."""
        self.mission = list(items)
        first = next((i.seq for i in items if i.current == 1), 0)
        self.current = first if first < len(items) else 0
        self.complete = False
        self.current_changed = True
        self._nav = _NavState(leg_start=self._pos)

    def set_current(self, seq: int) -> bool:
        """Jump to mission item seq (MISSION_SET_CURRENT / DO_SET_MISSION_CURRENT)."""
        if not 0 <= seq < len(self.mission):
            return False
        self.current = seq
        self.complete = False
        self.current_changed = True
        self._nav = _NavState(leg_start=self._pos, jumps=self._nav.jumps)
        return True

    def set_mode(self, mode: int) -> bool:
        """Change flight mode; False if the mode is not one this autopilot flies."""
        if mode not in SETTABLE_MODES:
            return False
        if mode == MODE_CIRCLE:
            mode = MODE_LOITER
        if mode == MODE_AUTO and not self.mission:
            return False
        if mode == MODE_GUIDED and self.guided_target is None:
            self.guided_target = Orbit(self._pos, self.loiter_radius(), True, self._alt)
        previous, self.mode = self.mode, mode
        if mode == MODE_LOITER:
            self.orbit = Orbit(self._pos, self.loiter_radius(), True, self._alt)
        elif mode == MODE_RTL:
            self.orbit = self._rtl_orbit()
        elif mode == MODE_AUTO and previous != MODE_AUTO:
            if self.complete:
                self.set_current(0)
            self._nav.leg_start = self._pos
        return True

    def start_mission(self, first: int = 0) -> bool:
        """MAV_CMD_MISSION_START: AUTO from item first."""
        if not self.mission or not self.armed:
            return False
        if first and not self.set_current(first):
            return False
        if self.complete:
            self.set_current(0)
        self.mode = MODE_AUTO
        self._nav.leg_start = self._pos
        return True

    def reposition(self, lat: float, lon: float, alt_msl: float | None, radius: float) -> None:
        """MAV_CMD_DO_REPOSITION: GUIDED, fly to the point and circle it."""
        alt = alt_msl if alt_msl is not None and math.isfinite(alt_msl) else self._alt
        self.guided_target = Orbit(
            self.frame.to_ne(lat, lon), self.loiter_radius(radius), True, alt
        )
        self.mode = MODE_GUIDED

    def return_to_launch(self) -> None:
        """RTL mode: fly home and circle it."""
        self.set_mode(MODE_RTL)

    def change_speed(self, speed: float) -> None:
        """DO_CHANGE_SPEED: a new airspeed command within the vehicle's limits."""
        if speed > 0:
            self.speed_cmd = clamp(speed, self.min_speed, self.max_speed)

    def _rtl_orbit(self) -> Orbit:
        rel = self.params["RTL_ALTITUDE"]
        alt = self.home_alt + rel if rel >= 0 else self._alt
        radius = self.loiter_radius(self.params["RTL_RADIUS"])
        return Orbit((0.0, 0.0), radius, True, alt)

    # ---- the control step -------------------------------------------------------------------
    def update(self, s: FdmState, dt: float) -> tuple[float, float, float, float]:
        """One autopilot step: guidance for the mode, then the inner loops; returns controls."""
        self.sim_time += dt
        pos = self.frame.to_ne(s.lat_deg, s.lon_deg)
        self._pos, self._alt = pos, s.alt_m
        vel = (s.v_north, s.v_east)
        self.guidance.max_bank = math.radians(self.params["ROLL_LIMIT_DEG"])
        self.guidance.period = self.params["NAVL1_PERIOD"]
        self.guidance.damping = self.params["NAVL1_DAMPING"]
        if self.orbit is None:
            self.orbit = Orbit(pos, self.loiter_radius(), True, s.alt_m)
        if self.mode == MODE_AUTO and self.armed:
            bank, alt = self._auto(pos, vel)
        elif self.mode == MODE_GUIDED and self.guided_target is not None:
            bank, alt = self._hold(self.guided_target, pos, vel)
        else:
            bank, alt = self._hold(self.orbit, pos, vel)
        self.bank_cmd, self.alt_cmd = bank, alt
        return self.ctl.update(s, dt, bank, alt, self.speed_cmd)

    def _hold(self, orbit: Orbit, pos, vel) -> tuple[float, float]:
        return self.guidance.circle(
            orbit.centre, orbit.radius, orbit.clockwise, pos, vel
        ), orbit.alt

    def _advance(self, reached: bool = True) -> None:
        if reached:
            self.reached.append(self.current)
        nav = self._nav
        if self.current + 1 >= len(self.mission):
            self.complete = True
            last = self._last_nav_item()
            if last is not None and last.command != it.NAV_RETURN_TO_LAUNCH:
                self.orbit = Orbit(
                    self.item_ne(last),
                    self.loiter_radius(last.param3),
                    last.param3 >= 0,
                    self.item_alt(last),
                )
            elif last is not None:
                self.orbit = nav.orbit or self._rtl_orbit()
            else:
                self.orbit = Orbit(self._pos, self.loiter_radius(), True, self._alt)
            self.events.append("Mission complete, loitering")
            self.current_changed = True
            return
        self.current += 1
        self.current_changed = True
        self._nav = _NavState(leg_start=nav.leg_start, jumps=nav.jumps)

    def _last_nav_item(self) -> it.Item | None:
        for item in reversed(self.mission[: self.current + 1]):
            if item.command in it.NAV_COMMANDS or item.command == it.NAV_RETURN_TO_LAUNCH:
                return item
        return None

    def _auto(self, pos, vel) -> tuple[float, float]:
        for _ in range(
            len(self.mission) + 1
        ):  # run DO items at once; bounded against DO_JUMP loops
            if self.complete:
                return self._hold(self.orbit, pos, vel)
            item = self.mission[self.current]
            if item.command == it.DO_CHANGE_SPEED:
                self.change_speed(item.param2)
                self._advance()
            elif item.command == it.DO_JUMP:
                done = self._nav.jumps.get(self.current, 0)
                target = int(item.param1)
                if (item.param2 < 0 or done < item.param2) and 0 <= target < len(self.mission):
                    self._nav.jumps[self.current] = done + 1
                    self.reached.append(self.current)
                    jumps = self._nav.jumps
                    self.current, self.current_changed = target, True
                    self._nav = _NavState(leg_start=self._nav.leg_start, jumps=jumps)
                else:
                    self._advance()
            elif item.command not in it.NAV_COMMANDS and item.command != it.NAV_RETURN_TO_LAUNCH:
                self._advance()
            else:
                break
        else:
            return self._hold(self.orbit, pos, vel)
        if item.command == it.NAV_RETURN_TO_LAUNCH:
            return self._rtl_item(pos, vel)
        if item.command == it.NAV_WAYPOINT:
            return self._waypoint(item, pos, vel)
        return self._loiter_item(item, pos, vel)

    def _waypoint(self, item: it.Item, pos, vel) -> tuple[float, float]:
        target = self.item_ne(item)
        start = self._nav.leg_start or pos
        radius = item.param2 if item.param2 > 0 else self.params["WP_RADIUS"]
        dist = math.hypot(target[0] - pos[0], target[1] - pos[1])
        leg = math.hypot(target[0] - start[0], target[1] - start[1])
        bank = self.guidance.line(start, target, pos, vel)
        passed = leg > 1.0 and self.guidance.along >= leg
        if dist <= radius or passed:
            self._nav.leg_start = target
            self._advance()
        return bank, self.item_alt(item)

    def _loiter_item(self, item: it.Item, pos, vel) -> tuple[float, float]:
        nav = self._nav
        centre = self.item_ne(item)
        radius = self.loiter_radius(item.param3)
        clockwise = item.param3 >= 0
        alt = self.item_alt(item)
        rn, re = pos[0] - centre[0], pos[1] - centre[1]
        d = math.hypot(rn, re)
        if not nav.arrived and abs(d - radius) < max(0.2 * radius, 30.0):
            nav.arrived, nav.arrive_time = True, self.sim_time
            nav.last_bearing = math.atan2(re, rn)
            if item.command == it.NAV_LOITER_UNLIM:
                self.reached.append(self.current)
        elif nav.arrived:
            bearing = math.atan2(re, rn)
            step = (bearing - nav.last_bearing + math.pi) % (2 * math.pi) - math.pi
            nav.turned += step if clockwise else -step
            nav.last_bearing = bearing
            done = (
                item.command == it.NAV_LOITER_TURNS
                and nav.turned >= 2 * math.pi * max(item.param1, 0.0)
            ) or (
                item.command == it.NAV_LOITER_TIME
                and self.sim_time - nav.arrive_time >= max(item.param1, 0.0)
            )
            if done:
                nav.leg_start = pos
                self._advance()
        return self.guidance.circle(centre, radius, clockwise, pos, vel), alt

    def _rtl_item(self, pos, vel) -> tuple[float, float]:
        nav = self._nav
        if nav.orbit is None:
            nav.orbit = self._rtl_orbit()  # altitude fixed when the item starts
        orbit = nav.orbit
        if math.hypot(pos[0], pos[1]) < orbit.radius * 1.2:
            self._advance()
        return self._hold(orbit, pos, vel)
