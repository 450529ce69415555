"""The autopilot: flight modes, mission execution and the commands the guidance and control loops
follow. Positions are local north/east metres about home; altitudes are metres MSL."""

from __future__ import annotations

import math

from sim import items as it
from sim import takeoff_landing as tl
from sim.control import Controller, clamp
from sim.dialects import Dialect, dialect_for
from sim.fdm import FdmState
from sim.geo import LocalFrame, line_path_proportion, turn_radius
from sim.guidance import L1Guidance
from sim.modes import SETTABLE, FlightMode
from sim.nav_state import NavState, Orbit
from sim.params import Params
from sim.runway import Runway

TAKEOFF_DONE_M = 5.0  # a take-off climb is done this close to its altitude


class Autopilot:
    """The flight modes (sim.modes.FlightMode), the mission, and the loops that fly them. The
    dialect says which item AUTO starts at, what set-current and the mission's end do, and
    under which parameter names the settings live."""

    def __init__(
        self,
        frame: LocalFrame,
        home_alt: float,
        controller: Controller,
        params: Params,
        min_speed: float,
        max_speed: float,
        dialect: Dialect | None = None,
    ) -> None:
        self.frame = frame
        self.home_alt = home_alt
        self.ctl = controller
        self.params = params
        self.dialect = dialect or dialect_for("ardupilot")
        self.min_speed, self.max_speed = min_speed, max_speed
        self.guidance = L1Guidance(math.radians(self.setting("roll_limit_deg")))
        self.mode = FlightMode.LOITER
        self.armed = True
        self.mission: list[it.Item] = []
        self.current = 0
        self.complete = False
        self.speed_cmd = self.setting("cruise")
        self.orbit: Orbit | None = None
        self.guided_target: Orbit | None = None
        self.mode_item: it.Item | None = None  # the take-off or landing of TAKEOFF / LAND mode
        self.reached: list[int] = []  # MISSION_ITEM_REACHED seqs not yet sent
        self.current_changed = False
        self.events: list[str] = []  # STATUSTEXT lines not yet sent
        self.sim_time = 0.0
        self._nav = NavState()
        self._pos = (0.0, 0.0)
        self._alt = home_alt
        self.bank_cmd = 0.0
        self.alt_cmd = home_alt
        # On and near the runway (sim.takeoff_landing): MAV_LANDED_STATE, and the take-off roll,
        # landing and parking controls that replace the inner loops there.
        self.landed_state = tl.IN_AIR
        self.runway = Runway(
            tl.runway_settings(min_speed, self.setting("cruise")), controller.trim_elevator
        )

    def setting(self, key: str) -> float:
        """A setting through the dialect's parameter name (e.g. "wp_radius": WP_RADIUS on
        ArduPilot, NAV_ACC_RAD on PX4)."""
        return self.dialect.setting(self.params, key)

    @property
    def in_mission_mode(self) -> bool:
        """AUTO: the mode that flies the mission."""
        return self.mode is FlightMode.AUTO

    # ---- geometry helpers -------------------------------------------------------------------
    def loiter_radius(self, requested: float = 0.0) -> float:
        """A loiter radius the aircraft can hold: the request, else the default loiter radius,
        never tighter than 1.1 x its turn radius at the current speed command."""
        r = abs(requested) if requested else self.setting("loiter_radius")
        return max(r, 1.1 * turn_radius(self.speed_cmd, self.setting("roll_limit_deg")))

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
        """Adopt a newly accepted mission (as stored: on ArduPilot item 0 is home); in AUTO, fly
        it from its current item, never before the dialect's first flown item."""
        self.mission = list(items)
        first = self.dialect.first_item
        flagged = next((i.seq for i in items if i.current == 1 and i.seq >= first), first)
        self.current = flagged if flagged < len(items) else first
        self.complete = False
        self.current_changed = True
        self._nav = NavState(leg_start=self._pos)

    @property
    def has_mission(self) -> bool:
        """Whether there is anything to fly (a mission holding only home is nothing)."""
        return len(self.mission) > self.dialect.first_item

    def set_current(self, seq: int) -> bool:
        """Jump to mission item seq (MISSION_SET_CURRENT / DO_SET_MISSION_CURRENT), as the
        dialect reads seq (ArduPilot: 0 restarts the mission at 1)."""
        target = self.dialect.set_current_seq(seq, len(self.mission))
        if target is None:
            return False
        restart = seq == 0 or self.complete
        self.current = target
        self.complete = False
        self.current_changed = True
        jumps = {} if restart else self._nav.jumps  # a restart resets DO_JUMP counts
        self._nav = NavState(leg_start=self._pos, jumps=jumps)
        return True

    def set_mode(self, mode: FlightMode) -> bool:
        """Change flight mode; False if the mode is not one this autopilot flies now."""
        if mode not in SETTABLE:
            return False
        if mode is FlightMode.AUTO and not self.has_mission:
            return False
        if mode is FlightMode.GUIDED and self.guided_target is None:
            self.guided_target = Orbit(self._pos, self.loiter_radius(), True, self._alt)
        previous, self.mode = self.mode, mode
        if mode is FlightMode.LOITER:
            self.orbit = Orbit(self._pos, self.loiter_radius(), True, self._alt)
        elif mode is FlightMode.RTL:
            self.orbit = self._rtl_orbit()
        elif mode is FlightMode.TAKEOFF:
            self.mode_item = self._synthetic(it.NAV_TAKEOFF, self._pos, self.setting("takeoff_alt"))
            self._nav = NavState(leg_start=self._pos, jumps=self._nav.jumps)
        elif mode is FlightMode.LAND and previous is not FlightMode.LAND:
            self.mode_item = self._synthetic(it.NAV_LAND, (0.0, 0.0), 0.0)  # at home
            self._nav = NavState(leg_start=self._pos, jumps=self._nav.jumps)
        elif mode is FlightMode.AUTO and previous is not FlightMode.AUTO:
            if self.complete:
                self.set_current(0)  # a finished mission starts again from its first item
            self._nav.leg_start = self._pos
        return True

    def _synthetic(self, command: int, ne: tuple[float, float], rel_alt: float) -> it.Item:
        lat, lon = self.frame.to_latlon(*ne)
        return it.Item(
            0, it.FRAME_GLOBAL_RELATIVE_ALT_INT, command, 0, 1, 0.0, 0.0, 0.0, 0.0,
            int(round(lat * 1e7)), int(round(lon * 1e7)), rel_alt, it.MISSION,
        )  # fmt: skip

    def reposition(self, lat: float, lon: float, alt_msl: float | None, radius: float) -> None:
        """MAV_CMD_DO_REPOSITION: GUIDED, fly to the point and circle it."""
        alt = alt_msl if alt_msl is not None and math.isfinite(alt_msl) else self._alt
        self.guided_target = Orbit(
            self.frame.to_ne(lat, lon), self.loiter_radius(radius), True, alt
        )
        self.mode = FlightMode.GUIDED

    def return_to_launch(self) -> None:
        """RTL mode: fly home and circle it."""
        self.set_mode(FlightMode.RTL)

    def change_speed(self, speed: float) -> None:
        """DO_CHANGE_SPEED: a new airspeed command within the vehicle's limits."""
        if speed > 0:
            self.speed_cmd = clamp(speed, self.min_speed, self.max_speed)

    def _rtl_orbit(self) -> Orbit:
        alt = self.dialect.rtl_altitude(self.params, self.home_alt, self._alt)
        radius = self.loiter_radius(self.setting("rtl_radius"))
        return Orbit((0.0, 0.0), radius, True, alt)

    # ---- the control step -------------------------------------------------------------------
    def update(self, s: FdmState, dt: float) -> tuple[float, ...]:
        """One autopilot step: guidance for the mode, then the inner loops; returns controls
        (aileron, elevator, rudder, throttle), plus the brake on the runway."""
        self.sim_time += dt
        pos = self.frame.to_ne(s.lat_deg, s.lon_deg)
        self._pos, self._alt = pos, s.alt_m
        vel = (s.v_north, s.v_east)
        self.runway.observe(s, dt)
        self.guidance.max_bank = math.radians(self.setting("roll_limit_deg"))
        self.guidance.period = self.setting("l1_period")
        self.guidance.damping = self.setting("l1_damping")
        if self.orbit is None:
            self.orbit = Orbit(pos, self.loiter_radius(), True, s.alt_m)
        if self.mode is FlightMode.AUTO and self.armed:
            bank, alt = self._auto(pos, vel)
        elif self.mode is FlightMode.GUIDED and self.guided_target is not None:
            bank, alt = self._hold(self.guided_target, pos, vel)
        elif self.mode is FlightMode.TAKEOFF and self.mode_item is not None and self.armed:
            bank, alt = self._takeoff_item(self.mode_item, pos, vel)
        elif self.mode is FlightMode.LAND and self.mode_item is not None:
            bank, alt = self._land_item(self.mode_item, pos, vel)
        else:
            bank, alt = self._hold(self.orbit, pos, vel)
        self.bank_cmd, self.alt_cmd = bank, alt
        self.landed_state = self.runway.landed_state
        ground = self.runway.override(self.armed)
        if ground is not None:  # (aileron, elevator, rudder, throttle, brake) on the runway
            return ground
        return self.ctl.update(s, dt, bank, alt, self.speed_cmd)

    def _hold(self, orbit: Orbit, pos, vel) -> tuple[float, float]:
        bank = self.guidance.circle(orbit.centre, orbit.radius, orbit.clockwise, pos, vel)
        return bank, orbit.alt

    def _advance(self, reached: bool = True) -> None:
        if self.mode is not FlightMode.AUTO:
            self._mode_item_done()
            return
        if reached:
            self.reached.append(self.current)
        nav = self._nav
        if self.current + 1 >= len(self.mission):
            self.complete = True
            end = self.dialect.mission_end()
            if end is not None:  # ArduPlane: "Mission complete, changing mode to RTL"
                self.set_mode(end)
                self.events.append(
                    f"Mission complete, changing mode to {self.dialect.mode_name(end)}"
                )
                self.current_changed = True
                return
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
        self._nav = NavState(leg_start=nav.leg_start, jumps=nav.jumps)

    def _mode_item_done(self) -> None:
        """The climb of TAKEOFF mode is done: circle there (ArduPlane's TAKEOFF mode and PX4's
        AUTO.TAKEOFF both loiter at the take-off altitude). A landing ends where it is."""
        if self.mode is FlightMode.TAKEOFF:
            self.set_mode(FlightMode.LOITER)

    def _last_nav_item(self) -> it.Item | None:
        for item in reversed(self.mission[: self.current + 1]):
            if item.command in it.NAV_COMMANDS or item.command == it.NAV_RETURN_TO_LAUNCH:
                return item
        return None

    def _auto(self, pos, vel) -> tuple[float, float]:
        # run DO items at once; bounded against DO_JUMP loops
        for _ in range(len(self.mission) + 1):
            if self.complete:
                return self._hold(self.orbit, pos, vel)
            item = self.mission[self.current]
            if item.command == it.DO_CHANGE_SPEED:
                self.change_speed(item.param2)
                self._advance()
            elif item.command == it.DO_JUMP:
                # param1 the item to jump to, param2 the repeat count (-1 = for ever)
                done = self._nav.jumps.get(self.current, 0)
                target = max(int(item.param1), self.dialect.first_item)  # never to home
                if (item.param2 < 0 or done < item.param2) and target < len(self.mission):
                    self._nav.jumps[self.current] = done + 1
                    self.reached.append(self.current)
                    jumps = self._nav.jumps
                    self.current, self.current_changed = target, True
                    self._nav = NavState(leg_start=self._nav.leg_start, jumps=jumps)
                else:
                    self._advance()
            elif item.command not in it.FLOWN_COMMANDS:
                self._advance()
            else:
                break
        else:
            return self._hold(self.orbit, pos, vel)
        if item.command == it.NAV_RETURN_TO_LAUNCH:
            return self._rtl_item(pos, vel)
        if item.command == it.NAV_WAYPOINT:
            return self._waypoint(item, pos, vel)
        if item.command == it.NAV_TAKEOFF:
            return self._takeoff_item(item, pos, vel)
        if item.command == it.NAV_LAND:
            return self._land_item(item, pos, vel)
        return self._loiter_item(item, pos, vel)

    def _waypoint(self, item: it.Item, pos, vel) -> tuple[float, float]:
        """NAV_WAYPOINT: reached inside its acceptance radius, or passed once the aircraft
        crosses the line through it square to the leg (ArduPlane's verify_nav_wp)."""
        nav = self._nav
        target = self.item_ne(item)
        if not nav.leg_checked:
            # ArduPlane's set_next_WP: a leg the aircraft is already past the end of (a
            # waypoint repeated, or behind it) starts where the aircraft is, so it turns back
            # along a line whose finish it must cross, never circling a point inside its turn.
            nav.leg_checked = True
            if nav.leg_start is None or line_path_proportion(nav.leg_start, target, pos) >= 1.0:
                nav.leg_start = pos
        start = nav.leg_start
        radius = item.param2 if item.param2 > 0 else self.setting("wp_radius")
        dist = math.hypot(target[0] - pos[0], target[1] - pos[1])
        bank = self.guidance.line(start, target, pos, vel)
        passed = line_path_proportion(start, target, pos) >= 1.0
        if dist <= radius or passed:
            self._nav.leg_start = target
            self._advance()
        return bank, self.item_alt(item)

    def _loiter_item(self, item: it.Item, pos, vel) -> tuple[float, float]:
        """NAV_LOITER_UNLIM / TURNS (param1 turns) / TIME (param1 seconds, counted from arrival
        on the circle): param3 the radius, its sign the direction (> 0 clockwise), as ArduPlane
        and PX4 both read them."""
        nav = self._nav
        centre = self.item_ne(item)
        radius = self.loiter_radius(item.param3)
        clockwise = item.param3 >= 0
        alt = self.item_alt(item)
        if nav.circle_progress(centre, radius, clockwise, pos, self.sim_time):
            if item.command == it.NAV_LOITER_UNLIM:
                self.reached.append(self.current)
        elif nav.arrived:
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

    def _takeoff_item(self, item: it.Item, pos, vel) -> tuple[float, float]:
        """NAV_TAKEOFF (param1 minimum pitch in degrees, z the altitude): from the ground a
        take-off roll along the heading it stands on, rotation and a wings-level climb-out;
        already flying, the climb-out only (sim.takeoff_landing.Takeoff). The item is done
        within TAKEOFF_DONE_M of its altitude (ArduPlane and PX4 both complete a take-off at
        its altitude)."""
        target = self.item_alt(item)
        if self.runway.takeoff(self._nav, pos, target, item.param1, TAKEOFF_DONE_M):
            self._nav.leg_start = pos
            self._advance()
        return 0.0, target

    def _land_item(self, item: it.Item, pos, vel) -> tuple[float, float]:
        """NAV_LAND at the item's lat/lon (z the ground there): approach along the line from
        the previous waypoint (or the take-off runway's heading when landing back on it), glide
        slope, flare, roll-out to a stop, then the automatic disarm (ArduPlane
        LAND_DISARMDELAY, PX4 COM_DISARM_LAND). Nothing is flown after a landing: in AUTO the
        item is reported reached and the mission complete."""
        if not self.armed:
            return 0.0, self.item_alt(item)  # landed and disarmed: parked
        nav = self._nav
        start = nav.leg_start or pos
        target = self.item_ne(item)
        if self.runway.land(nav, pos, start, target, self.item_alt(item), self.guidance, self.ctl):
            self.armed = False
            self.events.append("Landed, disarmed")
            if self.in_mission_mode:
                self.reached.append(self.current)
                self.complete = True
                self.current_changed = True
        return 0.0, self.item_alt(item)
