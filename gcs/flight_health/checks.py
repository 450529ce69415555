"""The checks, each a pure function of a Sample, the Plan and the current Leg: whether its
condition holds now, and the words that say so. gcs.flight_health.monitor keeps their state."""

from __future__ import annotations

import math
from dataclasses import dataclass

from gcs.flight_health.limits import HealthLimits
from gcs.flight_health.sample import UNLIMITED, Leg, Plan, PlanPoint, Sample

FALLBACK_SPEED_MPS = 20.0  # no speed on the waypoint and none configured: a small UAV's cruise
MIN_MADE_GOOD_MPS = 0.5  # blown back or circling: the route is judged at this crawl


@dataclass(frozen=True)
class Verdict:
    """A check's answer for one sample: ``bad`` holds now; ``text`` says why."""

    bad: bool
    text: str = ""


OK = Verdict(False)


def leg_speed(point: PlanPoint, s: Sample) -> float:
    """The speed the leg is flown at: the waypoint's, else the vehicle's nominal speed."""
    return point.speed_mps or s.nominal_speed_mps or FALLBACK_SPEED_MPS


def flying_plan(s: Sample, plan: Plan | None, leg: Leg | None) -> PlanPoint | None:
    """The waypoint flown to when the vehicle flies its mission, else None (no check applies)."""
    if plan is None or leg is None or not s.in_mission or s.mission_finished or s.gcs_ending:
        return None
    if s.on_ground:
        return None  # a take-off roll, or a vehicle parked after its landing
    return plan.points.get(s.waypoint)


def no_progress(s: Sample, plan: Plan | None, leg: Leg | None, lim: HealthLimits) -> Verdict:
    """No waypoint reached for longer than progress_factor × the leg's expected time + margin;
    the expected time is the longer of the leg's length at its speed and its climb (a take-off)
    at climb_allowance_mps."""
    to = flying_plan(s, plan, leg)
    if to is None or to.loiter_ms == UNLIMITED:
        return OK
    commanded = to.altitude_msl(s.home_alt_m)
    climb_m = 0.0 if commanded is None else abs(commanded - leg.start_alt_m)
    fly_s = max(leg.length_m(to) / leg_speed(to, s), climb_m / lim.climb_allowance_mps)
    expected_ms = fly_s * 1000.0 + to.loiter_ms
    allowed_ms = lim.progress_factor * expected_ms + lim.progress_margin_ms
    took_ms = s.t_ms - leg.start_ms
    if took_ms <= allowed_ms:
        return OK
    return Verdict(
        True,
        f"no progress: waypoint {to.number} not reached after {took_ms / 1000:.0f} s "
        f"(expected {expected_ms / 1000:.0f} s for its {leg.length_m(to):.0f} m leg)",
    )


def off_altitude(s: Sample, plan: Plan | None, leg: Leg | None, lim: HealthLimits) -> Verdict:
    """Altitude off the waypoint's by more than altitude_m, once the climb to it had time, and
    off the straight slope from the leg's start too (ArduPlane glides along it, others climb at
    once: either is on plan)."""
    to = flying_plan(s, plan, leg)
    commanded = None if to is None else to.altitude_msl(s.home_alt_m)
    if commanded is None:
        return OK
    climb_ms = abs(leg.start_alt_m - commanded) / lim.climb_allowance_mps * 1000.0
    if s.t_ms - leg.start_ms < climb_ms:
        return OK
    length = leg.length_m(to)
    done = 1.0 if length < 1.0 else min(1.0, max(0.0, 1.0 - _to_go(to, s) / length))
    slope = leg.start_alt_m + (commanded - leg.start_alt_m) * done
    error = s.alt_m - commanded
    if abs(error) <= lim.altitude_m or abs(s.alt_m - slope) <= lim.altitude_m:
        return OK
    frame = "above home" if to.above_home else "MSL"
    return Verdict(
        True,
        f"off plan: altitude {s.alt_m:.0f} m MSL, {abs(error):.0f} m "
        f"{'above' if error > 0 else 'below'} the {to.altitude:g} m ({frame}) of waypoint "
        f"{to.number}",
    )


def _to_go(to: PlanPoint, s: Sample) -> float:
    return math.hypot(to.north - s.north, to.east - s.east)


def off_track(s: Sample, plan: Plan | None, leg: Leg | None, lim: HealthLimits) -> Verdict:
    """Cross-track error from the leg past cross_track_m, after the turn onto the leg; a loiter
    waypoint is circled, not flown to on a line."""
    to = flying_plan(s, plan, leg)
    if to is None or to.loiter_ms != 0 or s.t_ms - leg.start_ms < lim.turn_grace_ms:
        return OK
    xt = leg.cross_track_m(to, s.north, s.east)
    if xt <= lim.cross_track_m:
        return OK
    return Verdict(True, f"off plan: {xt:.0f} m off the leg to waypoint {to.number}")


def reason(s: Sample, lim: HealthLimits) -> str:
    """The autopilot's last STATUSTEXT within reason_window_ms, as the reason of a change."""
    recent = [text for t, text in s.statustext if s.t_ms - t <= lim.reason_window_ms]
    return f' (autopilot: "{recent[-1]}")' if recent else ""


def unasked_mode(s: Sample, started: bool) -> bool:
    """Out of the mission's mode with the mission neither finished nor ended by the gcs, after
    the gcs started it (``started``): a failsafe, a pilot or another GCS took the vehicle."""
    return started and not s.in_mission and not s.mission_finished and not s.gcs_ending


def energy_short(s: Sample, plan: Plan | None, leg: Leg | None, lim: HealthLimits) -> Verdict:
    """The route left, flown at the measured burn and at the leg's speed (or slower, at the
    speed the vehicle really makes along its route: a headwind), needs more energy than is left
    (less the reserve)."""
    to = flying_plan(s, plan, leg)
    if to is None or s.energy_rate_pct_s <= 0.0:
        return OK
    route_m = plan.remaining_m(to.number, s.north, s.east)
    speed = leg_speed(to, s)
    if s.made_good_mps is not None:
        speed = max(MIN_MADE_GOOD_MPS, min(speed, s.made_good_mps))
    needed = route_m / speed * s.energy_rate_pct_s
    if needed <= s.energy_pct - lim.energy_reserve_pct:
        return OK
    return Verdict(
        True,
        f"energy short: {s.energy_pct:.0f} % left, the {route_m / 1000:.1f} km of route left "
        f"need {needed:.0f} % at the present burn ({s.energy_rate_pct_s * 60:.2f} %/min) and "
        f"{speed:.1f} m/s along the route",
    )


def impact(s: Sample, lim: HealthLimits) -> Verdict:
    """Near the ground, sinking or slower than a controlled flight can be, and not landing: the
    vehicle hit (or is about to hit) the ground. Only asked of a vehicle seen airborne."""
    if s.landing or s.height_m > lim.near_ground_m:
        return OK
    stall = lim.stall_fraction * s.min_speed_mps
    sink = -s.vertical_speed_mps
    if sink > lim.impact_sink_mps:
        why = f"sinking {sink:.1f} m/s"
    elif s.on_ground:
        why = "down on the ground with no landing flown"
    elif s.airspeed_mps < stall:
        why = f"airspeed {s.airspeed_mps:.1f} m/s (stall {stall:.1f})"
    else:
        return OK
    return Verdict(
        True,
        f"crashed: ground impact, {why} at {s.height_m:.0f} m above the ground "
        f"({s.alt_m:.0f} m MSL), mode {s.mode}",
    )


def airborne(s: Sample, lim: HealthLimits) -> bool:
    """High and fast enough to be flying (a vehicle on the ground before take-off is not)."""
    return s.height_m > lim.airborne_m and s.airspeed_mps > lim.stall_fraction * s.min_speed_mps
