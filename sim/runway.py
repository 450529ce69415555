"""The autopilot's side of the runway: MAV_LANDED_STATE from the wheels, the NAV_TAKEOFF or
NAV_LAND being flown (sim.takeoff_landing's Takeoff and Landing controllers) and the five controls
they set, parking on the ground otherwise, and the disarm after a landing (ArduPlane
LAND_DISARMDELAY, PX4 COM_DISARM_LAND). sim.autopilot.Autopilot holds one Runway."""

from __future__ import annotations

import math

from sim.fdm import FdmState
from sim.geo import turn_radius
from sim.takeoff_landing import (
    IN_AIR,
    LANDING,
    MAX_RANGE_M,
    ON_GROUND,
    PARKED,
    TAKEOFF,
    Controls,
    Landing,
    RunwaySettings,
    Takeoff,
    Vec,
    on_ground,
)


class Runway:
    """The autopilot's side of the ground: MAV_LANDED_STATE, the NAV_TAKEOFF or NAV_LAND being
    flown and the five controls they set, parking when on the ground otherwise, and the disarm
    after a landing. sim.autopilot.Autopilot holds one and calls observe() at the start of each
    step, takeoff()/land() from its mission items, and override() for the controls."""

    def __init__(self, settings: RunwaySettings, trim_elevator: float) -> None:
        self.cfg = settings
        self.trim_elevator = trim_elevator
        self.active: Takeoff | Landing | None = None
        self.active_key: object = None  # identifies the mission item being flown
        self.landed_state = IN_AIR
        self.state: FdmState | None = None
        self.dt = 0.0
        self.controls: Controls | None = None  # set by takeoff()/land() for this step
        self.last_takeoff: Takeoff | None = None  # the runway: where and which way
        self.last_landing: Landing | None = None  # kept for the figures after the disarm

    def observe(self, s: FdmState, dt: float) -> int:
        """Start of a step: the landed state from the wheels (an active item refines it)."""
        self.state, self.dt, self.controls = s, dt, None
        self.landed_state = ON_GROUND if on_ground(s) else IN_AIR
        return self.landed_state

    def takeoff(
        self, key: object, pos: Vec, target_alt: float, min_pitch_deg: float, accept_m: float = 5.0
    ) -> bool:
        """Fly the NAV_TAKEOFF identified by key (a fresh key starts a new take-off from here,
        along the current heading); True once within accept_m of target_alt."""
        s = self.state
        if self.active_key is not key or not isinstance(self.active, Takeoff):
            pitch = math.radians(min_pitch_deg)
            self.active = Takeoff(
                self.cfg, self.trim_elevator, pos, s.yaw, target_alt, pitch, accept_m
            )
            self.active_key = key
            if on_ground(s):
                self.last_takeoff = self.active
            else:
                self.active.phase = "climb"  # already flying: only the climb-out is left
        t = self.active
        self.controls = t.update(s, pos, self.dt)
        if t.done:
            self.active, self.active_key, self.controls = None, None, None
            return True
        self.landed_state = TAKEOFF
        return False

    def land(
        self,
        key: object,
        pos: Vec,
        start: Vec,
        point: Vec,
        ground_alt: float,
        guidance,
        ctl,
        heading: float | None = None,
    ) -> bool:
        """Fly the NAV_LAND identified by key; True once stopped for the disarm delay.

        Landing back where it took off, it lands the way it took off (the runway's heading,
        as ArduPlane's AUTOLAND mode does) unless told a heading. The runway altitude is what
        the wheels measure below (alt_m - wheel_height: the CG altitude at touchdown) when
        they can see the ground, else ground_alt: a plan whose home altitude misstates the
        terrain still flares at the real ground."""
        s = self.state
        if self.active_key is not key or not isinstance(self.active, Landing):
            t = self.last_takeoff
            if heading is None and t is not None and math.dist(t.origin, point) < 300.0:
                heading = t.heading
            if heading is None:
                dn, de = point[0] - start[0], point[1] - start[1]
                heading = math.atan2(de, dn) if math.hypot(dn, de) > 1.0 else s.yaw
            if s.wheel_height < MAX_RANGE_M:
                ground_alt = s.alt_m - s.wheel_height
            tailwind = s.wind_north * math.cos(heading) + s.wind_east * math.sin(heading)
            bank = max(math.degrees(guidance.max_bank), 5.0)
            radius = max(150.0, 1.1 * turn_radius(self.cfg.approach_speed, bank))
            self.active = Landing(
                self.cfg,
                self.trim_elevator,
                start,
                s.alt_m,
                point,
                ground_alt,
                heading,
                radius,
                tailwind,
            )
            self.active_key, self.last_landing = key, self.active
        la = self.active
        self.controls = la.update(s, pos, self.dt, guidance, ctl)
        if la.disarm_due:
            self.active, self.active_key = None, None
            self.landed_state = ON_GROUND
            self.controls = PARKED
            return True
        self.landed_state = ON_GROUND if la.phase == "stopped" else LANDING
        return False

    def override(self, armed: bool) -> Controls | None:
        """End of a step: the item's controls; PARKED on the ground with no take-off or landing
        to fly (disarmed, or armed in a mode that does not leave the ground); else None: the
        autopilot's own loops fly."""
        if self.controls is not None:
            return self.controls
        if self.landed_state == ON_GROUND:
            self.active, self.active_key = None, None
            return PARKED
        return None
