"""Take-off roll, climb-out, approach, flare and roll-out on JSBSim's landing gear: controllers that
turn the aircraft state and a runway into the five controls (aileron, elevator, rudder, throttle,
brake; the steerable wheel follows the rudder, see sim.fdm.FlightModel.command).

The phases follow the autopilots' documented behaviour:
- ArduPlane automatic take-off (ardupilot.org/plane/docs/automatic-takeoff.html): full throttle,
  a taildragger holds its tail down with up elevator (TKOFF_TDRAG_ELEV) until TKOFF_TDRAG_SPD1,
  then runs tail up holding the runway heading with rudder and tailwheel, rotates at
  TKOFF_ROTATE_SPD and climbs wings level at no less than the NAV_TAKEOFF item's param1 pitch until
  the item's altitude, where the item completes. PX4's runway take-off (docs.px4.io, Takeoff mode:
  "clamped to the runway ... until the minimum airspeed for takeoff", then climb-out to the
  altitude) has the same shape.
- ArduPlane automatic landing (ardupilot.org/plane/docs/automatic-landing.html): a glide slope from
  the previous waypoint to the NAV_LAND point, a flare at LAND_FLARE_ALT metres or LAND_FLARE_SEC
  seconds before touchdown with throttle cut and heading locked, a sink rate held in the flare, and
  an automatic disarm LAND_DISARMDELAY seconds after landing (PX4: COM_DISARM_LAND).
`landed_state` values are MAVLink's MAV_LANDED_STATE (EXTENDED_SYS_STATE.landed_state).
sim.runway.Runway flies these controllers for the autopilot."""

from __future__ import annotations

import math
from dataclasses import dataclass

from sim.control import clamp
from sim.fdm import FdmState
from sim.geo import GRAVITY, wrap_pi

# MAV_LANDED_STATE (mavlink.io/en/messages/common.html#MAV_LANDED_STATE)
LANDED_UNDEFINED, ON_GROUND, IN_AIR, TAKEOFF, LANDING = 0, 1, 2, 3, 4

Controls = tuple[float, float, float, float, float]  # aileron, elevator, rudder, throttle, brake
Vec = tuple[float, float]

#: Height up to which the wheels' distance to the terrain is trusted (a landing rangefinder), m.
MAX_RANGE_M = 400.0
#: A wheel this close to the terrain counts as on the ground, m.
GROUND_CONTACT_M = 0.3
#: A disarmed aircraft on the ground: engine at idle, controls neutral, brakes on.
PARKED: Controls = (0.0, 0.0, 0.0, 0.0, 1.0)


@dataclass
class RunwaySettings:
    """The airframe's take-off and landing figures (ArduPlane/PX4 parameter in brackets)."""

    rotate_speed: float  # TKOFF_ROTATE_SPD / PX4 FW_AIRSPD_MIN x RWTO_AIRSPD_SCL, m/s
    climb_speed: float  # airspeed held in the climb-out, m/s
    approach_speed: float  # TECS_LAND_ARSPD / FW_LND_AIRSPD, m/s
    tail_lift_fraction: float = 0.5  # TKOFF_TDRAG_SPD1 as a fraction of the rotate speed
    tail_down_elevator: float = -0.6  # TKOFF_TDRAG_ELEV: up elevator while the tail is held down
    tail_up_pitch: float = math.radians(3.0)  # attitude of the tail-up run
    default_climb_pitch: float = math.radians(10.0)  # when NAV_TAKEOFF param1 is 0
    max_pitch: float = math.radians(15.0)
    max_bank_climb: float = math.radians(5.0)  # wings (nearly) level in the climb-out
    max_glide_slope: float = math.radians(3.0)  # what the airframe can descend at idle
    min_glide_slope: float = math.radians(2.0)
    flare_alt: float = 3.0  # LAND_FLARE_ALT, m above the runway (wheels)
    flare_sec: float = 2.0  # LAND_FLARE_SEC, s before touchdown
    flare_sink: float = 0.5  # TECS_LAND_SINK: sink rate held in the flare, m/s
    rollout_aim: float = 200.0  # glide path aimed this far short of the land point, m
    rollout_pitch: float = math.radians(-1.0)  # attitude held on the mains after touchdown
    fast_brake: float = 0.3  # brake while the tail is up (harder would nose it over)
    slow_brake: float = 0.7  # brake once the tail is down
    three_point_pitch: float = math.radians(12.0)  # attitude standing on all wheels
    stopped_speed: float = 0.3  # m/s
    disarm_delay: float = 3.0  # LAND_DISARMDELAY / COM_DISARM_LAND, s


def runway_settings(min_speed: float, cruise_speed: float) -> RunwaySettings:
    """Figures for an airframe whose slowest holdable airspeed is min_speed (AIRSPEED_MIN)."""
    return RunwaySettings(
        rotate_speed=min_speed,
        climb_speed=max(min_speed + 1.0, 0.5 * (min_speed + cruise_speed)),
        approach_speed=min_speed,
    )


class _Attitude:
    """Pitch and bank attitude loops shared by both controllers (the gains of sim.control)."""

    def __init__(self, trim_elevator: float) -> None:
        self.trim_elevator = trim_elevator
        self._pitch_i = 0.0
        self._roll_i = 0.0

    def elevator(self, s: FdmState, pitch_cmd: float, dt: float) -> float:
        e = pitch_cmd - s.pitch
        self._pitch_i = clamp(self._pitch_i + 1.5 * e * dt, -0.4, 0.4)
        return clamp(self.trim_elevator - (3.0 * e - 0.6 * s.q + self._pitch_i), -1.0, 1.0)

    def aileron(self, s: FdmState, bank_cmd: float, dt: float) -> float:
        e = bank_cmd - s.roll
        self._roll_i = clamp(self._roll_i + e * dt, -0.2, 0.2)
        return clamp(5.0 * e - 1.0 * s.p + self._roll_i, -1.0, 1.0)


def on_ground(s: FdmState) -> bool:
    """Standing or rolling on the ground: a wheel within GROUND_CONTACT_M of it (steadier than
    JSBSim's weight-on-wheels, which a gust on a parked aircraft can flicker)."""
    return s.weight_on_wheels or s.wheel_height < GROUND_CONTACT_M


def _track(heading: float, origin: Vec, pos: Vec) -> tuple[float, float]:
    """(along, cross) metres of pos on the line through origin along heading (cross: right +)."""
    un, ue = math.cos(heading), math.sin(heading)
    rn, re = pos[0] - origin[0], pos[1] - origin[1]
    return un * rn + ue * re, un * re - ue * rn


def _steer(s: FdmState, heading: float, cross: float) -> float:
    """Rudder (and tailwheel) holding the runway centreline on the ground: heading toward a point
    30 m ahead on the line, yaw rate damped, gain falling as the rudder gains authority."""
    desired = heading + math.atan2(-cross, 30.0)
    err = wrap_pi(desired - s.yaw)
    speed = math.hypot(s.v_north, s.v_east)
    gain = 2.5 / (1.0 + (speed / 8.0) ** 2)
    yaw_right = gain * err - 0.8 * s.r
    return clamp(-yaw_right, -1.0, 1.0)  # JSBSim: positive rudder yaws the nose left


def _coordinate(s: FdmState) -> float:
    """Rudder in the air: against sideslip and toward the coordinated-turn yaw rate."""
    v = max(s.true_airspeed, 5.0)
    r_cmd = GRAVITY * math.tan(s.roll) / v * math.cos(s.roll)
    return clamp(-4.0 * s.beta - 1.0 * (r_cmd - s.r), -1.0, 1.0)


class Takeoff:
    """One NAV_TAKEOFF from standing on the runway at origin facing heading (rad) to target_alt
    (MSL); `done` once within accept_m of it."""

    def __init__(
        self,
        settings: RunwaySettings,
        trim_elevator: float,
        origin: Vec,
        heading: float,
        target_alt: float,
        min_pitch: float = 0.0,
        accept_m: float = 5.0,
    ) -> None:
        self.cfg = settings
        self.att = _Attitude(trim_elevator)
        self.origin, self.heading, self.target_alt = origin, heading, target_alt
        self.climb_pitch = clamp(
            min_pitch if min_pitch > 0 else settings.default_climb_pitch, 0.0, settings.max_pitch
        )
        self.accept_m = accept_m
        self.phase = "roll"  # roll -> climb -> done
        self.airborne_at: Vec | None = None  # where the wheels left the runway
        self._throttle = 0.0
        self._airborne_s = 0.0
        self._left_at: Vec | None = None

    @property
    def done(self) -> bool:
        """The take-off altitude is reached: the mission moves on."""
        return self.phase == "done"

    def update(self, s: FdmState, pos: Vec, dt: float) -> Controls:
        """One control step of the roll or the climb-out."""
        cfg = self.cfg
        self._throttle = min(1.0, self._throttle + dt / 2.0)  # ramp to full over 2 s
        along, cross = _track(self.heading, self.origin, pos)
        if s.alt_m >= self.target_alt - self.accept_m:
            self.phase = "done"
        if self.phase == "roll":
            if s.weight_on_wheels:
                self._airborne_s, self._left_at = 0.0, None
            else:
                self._airborne_s += dt
                self._left_at = self._left_at or pos
            if self._airborne_s > 1.0 and s.wheel_height > 2.0:
                self.phase, self.airborne_at = "climb", self._left_at
            tail_lift = cfg.tail_lift_fraction * cfg.rotate_speed
            if s.airspeed < tail_lift and s.weight_on_wheels:
                elevator = cfg.tail_down_elevator
            else:
                pitch = self.climb_pitch if s.airspeed >= cfg.rotate_speed else cfg.tail_up_pitch
                elevator = self.att.elevator(s, pitch, dt)
            aileron = self.att.aileron(s, 0.0, dt)
            rudder = _steer(s, self.heading, cross) if s.weight_on_wheels else _coordinate(s)
            return aileron, elevator, rudder, self._throttle, 0.0
        # Climb-out: full throttle, wings within a few degrees of level holding the runway line,
        # at least the item's pitch while the airspeed allows, less when short of speed.
        bearing_err = wrap_pi(self.heading + math.atan2(-cross, 150.0) - s.yaw)
        bank = clamp(1.5 * bearing_err, -cfg.max_bank_climb, cfg.max_bank_climb)
        short = cfg.climb_speed - s.airspeed
        pitch = clamp(self.climb_pitch - 0.04 * short, 0.0, cfg.max_pitch)
        if s.airspeed < cfg.rotate_speed:
            pitch = min(pitch, math.radians(4.0))
        aileron, elevator = self.att.aileron(s, bank, dt), self.att.elevator(s, pitch, dt)
        return aileron, elevator, _coordinate(s), 1.0, 0.0


class Landing:
    """One NAV_LAND at point (runway altitude ground_alt MSL) along heading (rad), from start
    (the previous waypoint, or where the item began) at start_alt; tailwind in m/s.

    The glide slope runs from the aim point (rollout_aim short of the land point, so the float
    and roll-out end near it) back toward start, no steeper than the airframe descends at idle
    (max_glide_slope). An aircraft too high for it first circles down on the approach line, as
    a NAV_LOITER_TO_ALT before the NAV_LAND would make it do (ArduPlane's recommended landing
    sequence, ardupilot.org/plane/docs/automatic-landing.html)."""

    def __init__(
        self,
        settings: RunwaySettings,
        trim_elevator: float,
        start: Vec,
        start_alt: float,
        point: Vec,
        ground_alt: float,
        heading: float,
        orbit_radius: float = 150.0,
        tailwind: float = 0.0,
    ) -> None:
        self.cfg = settings
        self.att = _Attitude(trim_elevator)
        self.point, self.ground_alt, self.heading = point, ground_alt, heading
        # Float and roll-out grow with the square of the ground speed: a headwind shortens
        # them, a tailwind stretches them.
        va = settings.approach_speed
        scale = clamp((va + tailwind) / va, 0.3, 2.0) ** 2
        aim_along = -settings.rollout_aim * scale
        self.aim = self._on_line(aim_along)
        self.far = self._on_line(5000.0)
        dist = max(-_track(heading, self.aim, start)[0], 1.0)
        lo, hi = settings.min_glide_slope, settings.max_glide_slope
        self.slope = clamp(math.atan2(start_alt - ground_alt, dist), lo, hi)
        # Circle down when the glide path abeam the start is well below the aircraft, or the
        # start is too close to line up: on the approach line, far enough out to roll out of
        # the last turn onto it.
        self.orbit_radius = orbit_radius
        self.orbit_centre: Vec | None = None
        entry = max(dist - orbit_radius, 4.0 * orbit_radius)
        high = start_alt - self.ground_alt - entry * math.tan(self.slope) > 10.0
        close = _track(heading, self.aim, start)[0] > -4.0 * orbit_radius  # or past the runway
        if high or close:
            side = self._on_line(aim_along - entry)
            self.orbit_centre = (
                side[0] - orbit_radius * math.sin(heading),
                side[1] + orbit_radius * math.cos(heading),
            )  # right of the line: a clockwise orbit rolls out along the approach heading
        self.phase = "descend" if self.orbit_centre else "approach"
        # descend -> approach -> flare -> rollout -> stopped
        self.touchdown_sink: float | None = None  # sink rate when the wheels first touched, m/s
        self.touchdown_at: Vec | None = None
        self.bounced = False
        self.stopped_s = 0.0
        self._flare_pitch = 0.0

    def _on_line(self, along: float) -> Vec:
        return (
            self.point[0] + along * math.cos(self.heading),
            self.point[1] + along * math.sin(self.heading),
        )

    @property
    def disarm_due(self) -> bool:
        """Stopped on the runway for the disarm delay: time to disarm."""
        return self.phase == "stopped" and self.stopped_s >= self.cfg.disarm_delay

    def glide_alt(self, pos: Vec) -> float:
        """MSL altitude of the glide path abeam pos (the aim point at wheel height zero)."""
        # Past the aim point the path goes on down, so a runway lower than ground_alt (a plan
        # that misstates it) still ends in a flare, taken from the wheels' real height.
        to_go = -_track(self.heading, self.aim, pos)[0]
        return self.ground_alt + to_go * math.tan(self.slope)

    def update(self, s: FdmState, pos: Vec, dt: float, guidance, ctl) -> Controls:
        """One control step; guidance (sim.guidance.L1Guidance) and ctl (sim.control.Controller)
        fly the descent and the glide path, this class the flare and the roll-out."""
        cfg = self.cfg
        vel = (s.v_north, s.v_east)
        if self.phase == "descend":
            along, cross = _track(self.heading, self.aim, pos)
            lined_up = abs(wrap_pi(s.yaw - self.heading)) < math.radians(25.0) and abs(cross) < 60
            if s.alt_m <= self.glide_alt(pos) + 3.0 and lined_up and along < 0:
                self.phase = "approach"
            else:
                bank = guidance.circle(self.orbit_centre, self.orbit_radius, True, pos, vel)
                alt = self.glide_alt(pos) if lined_up else self.glide_alt(self.orbit_centre)
                a, e, r, t = ctl.update(s, dt, bank, alt, cfg.approach_speed)
                return a, e, r, t, 0.0
        sink = s.v_down
        h = s.wheel_height  # JSBSim's gear-to-terrain distance: a landing rangefinder
        if self.phase == "approach":
            soon = sink > 0.1 and h / sink <= cfg.flare_sec
            if s.weight_on_wheels or h <= cfg.flare_alt or soon:
                self.phase = "flare"
                self._flare_pitch = s.pitch
            else:
                bank = guidance.line(self.aim, self.far, pos, vel)
                a, e, r, t = ctl.update(s, dt, bank, self.glide_alt(pos), cfg.approach_speed)
                return a, e, r, t, 0.0
        if self.phase == "flare" and s.weight_on_wheels:
            self.phase = "rollout"
            self.touchdown_sink = sink
            self.touchdown_at = pos
        if self.phase == "flare":
            return self._flare(s, dt)
        return self._rollout(s, pos, dt)

    def _flare(self, s: FdmState, dt: float) -> Controls:
        """Throttle cut, heading locked, sink rate brought down to flare_sink by pitch."""
        cfg, sink = self.cfg, s.v_down
        top = cfg.three_point_pitch
        self._flare_pitch = clamp(self._flare_pitch + 0.15 * (sink - cfg.flare_sink) * dt, 0.0, top)
        pitch = clamp(self._flare_pitch + 0.05 * (sink - cfg.flare_sink), 0.0, top)
        bank = clamp(1.0 * wrap_pi(self.heading - s.yaw), -0.1, 0.1)
        aileron, elevator = self.att.aileron(s, bank, dt), self.att.elevator(s, pitch, dt)
        return aileron, elevator, _coordinate(s), 0.0, 0.0

    def _rollout(self, s: FdmState, pos: Vec, dt: float) -> Controls:
        """Idle, wings level, centreline. A wheel landing: while the wings could still lift, hold
        a nose-low attitude (no angle of attack, so it stays on its mains and a bounce settles
        back) with light braking; once slow, stick back to pin the tail down and brake."""
        cfg = self.cfg
        if not s.weight_on_wheels and s.wheel_height > 0.5:
            self.bounced = True
        speed = math.hypot(s.v_north, s.v_east)
        if s.airspeed < cfg.tail_lift_fraction * cfg.rotate_speed:
            # Brakes only with the tail wheel down: braking tail-up noses a taildragger over.
            tail_down = s.pitch > cfg.three_point_pitch - math.radians(3.0)
            elevator, brake = -1.0, cfg.slow_brake if tail_down else 0.0
        else:
            elevator, brake = self.att.elevator(s, cfg.rollout_pitch, dt), cfg.fast_brake
        if speed < cfg.stopped_speed:
            self.phase = "stopped"
        if self.phase == "stopped":
            self.stopped_s += dt
            brake = 1.0
        _, cross = _track(self.heading, self.point, pos)
        rudder = _steer(s, self.heading, cross) if s.weight_on_wheels else _coordinate(s)
        return self.att.aileron(s, 0.0, dt), elevator, rudder, 0.0, brake
