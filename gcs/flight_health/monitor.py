"""One vehicle's health: the checks of gcs.flight_health.checks run on each Sample, with the
state they need between samples (the current leg, which conditions are raised, whether the
vehicle was airborne, whether it crashed). Pure: scenario time comes in the samples."""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, replace

from gcs.flight_health import checks
from gcs.flight_health.condition import CLEARED, RAISED, Condition
from gcs.flight_health.limits import HealthLimits
from gcs.flight_health.sample import Leg, Plan, Sample

WARNING, ERROR, INFO = "WARNING", "ERROR", "INFO"
PLAN_CHECKS = {
    "no_progress": checks.no_progress,
    "altitude": checks.off_altitude,
    "cross_track": checks.off_track,
    "energy_short": checks.energy_short,
}


@dataclass(frozen=True)
class Finding:
    """A condition starting (``raised``) or ending, for the operator."""

    vehicle: int
    check: str  # no_progress, altitude, cross_track, mode, low_energy, energy_short, crashed
    level: str  # INFO, WARNING, ERROR
    text: str
    raised: bool

    @property
    def crashed(self) -> bool:
        return self.check == "crashed" and self.raised


class VehicleHealth:
    """Feed ``see`` one Sample per telemetry state and ``set_plan`` each uploaded mission; each
    returns the Findings that sample or plan started or ended."""

    def __init__(self, vehicle: int, limits: HealthLimits | None = None) -> None:
        self.vehicle = vehicle
        self.limits = limits or HealthLimits()
        lim = self.limits
        self.plan: Plan | None = None
        self.leg: Leg | None = None
        self.crashed = False
        self.airborne = False
        self.started = False  # the vehicle flew the gcs's mission since its last upload
        self._holds = {
            "no_progress": 0,
            "altitude": lim.altitude_hold_ms,
            "cross_track": lim.cross_track_hold_ms,
            "energy_short": 0,
        }
        self._conditions = {name: Condition(self._holds[name]) for name in PLAN_CHECKS}
        self._texts: dict[str, str] = {}
        self._low_energy = False
        self._off_mission: str | None = None  # the mode the vehicle was taken into
        self._last: Sample | None = None
        self._route: deque[tuple[int, float]] = deque()  # (t_ms, route left m) in the window

    def set_plan(self, plan: Plan) -> list[Finding]:
        """A new mission went up: its legs are judged from here; the plan checks start over."""
        self.plan = plan
        self.leg = None
        self.started = False
        self._route.clear()
        out = []
        for name, cond in self._conditions.items():
            if cond.active:
                out.append(self._clear(name, "new mission uploaded"))
        self._conditions = {name: Condition(self._holds[name]) for name in PLAN_CHECKS}
        return out

    def see(self, s: Sample) -> list[Finding]:
        if self.crashed:
            return []
        self._follow_leg(s)
        s = self._made_good(s)
        if checks.airborne(s, self.limits):
            self.airborne = True
        out: list[Finding] = []
        if self.airborne:
            hit = checks.impact(s, self.limits)
            if hit.bad:
                self.crashed = True
                return [Finding(self.vehicle, "crashed", ERROR, f"vehicle {self.vehicle} "
                                f"{hit.text}", True)]  # fmt: skip
        # off the mission's mode the plan checks wait (the mode finding says why) and resume
        # when it comes back; a mission flown or ended by the gcs clears them
        suspended = not (s.in_mission or s.mission_finished or s.gcs_ending)
        for name, check in ({} if suspended else PLAN_CHECKS).items():
            verdict = check(s, self.plan, self.leg, self.limits)
            change = self._conditions[name].update(verdict.bad, s.t_ms)
            if change == RAISED:
                self._texts[name] = verdict.text
                out.append(Finding(self.vehicle, name, WARNING,
                                   f"vehicle {self.vehicle} {verdict.text}", True))  # fmt: skip
            elif change == CLEARED:
                out.append(self._clear(name, f"waypoint {s.waypoint}, mode {s.mode}"))
        out += self._mode(s)
        out += self._energy(s)
        self._last = s
        return out

    def _clear(self, name: str, now: str) -> Finding:
        was = self._texts.pop(name, name).split(":")[0]
        return Finding(self.vehicle, name, INFO, f"vehicle {self.vehicle} cleared ({was}): {now}",
                       False)  # fmt: skip

    def _follow_leg(self, s: Sample) -> None:
        """A new leg starts when the current waypoint changes and when the vehicle comes back
        into its mission's mode (time away from the mission is no leg time)."""
        last = self._last
        resumed = last is not None and s.in_mission and not last.in_mission
        if s.in_mission:
            self.started = True
        if self.leg is None or self.leg.number != s.waypoint or resumed:
            self.leg = Leg(s.waypoint, s.t_ms, *self._leg_start(s), s.alt_m)

    def _made_good(self, s: Sample) -> Sample:
        """The sample with its speed along the route over the window (once the window is
        full: the route left then and now). Time off the mission starts the window over."""
        if not s.in_mission or self.plan is None or s.waypoint not in self.plan.points:
            self._route.clear()
            return s
        r, last = self._route, self._last
        if last is not None and last.waypoint != s.waypoint:
            came_from = self.plan.points.get(last.waypoint)
            if came_from is None or came_from.next_number != s.waypoint:
                r.clear()  # a jump in the plan (a new current item): the route left jumps too
        r.append((s.t_ms, self.plan.remaining_m(s.waypoint, s.north, s.east)))
        window = self.limits.made_good_window_ms
        while len(r) > 2 and s.t_ms - r[1][0] >= window:
            r.popleft()
        (t0, left0), (t1, left1) = r[0], r[-1]
        if t1 - t0 < window:
            return s
        return replace(s, made_good_mps=(left0 - left1) / ((t1 - t0) / 1000.0))

    def _leg_start(self, s: Sample) -> tuple[float, float]:
        """The waypoint just reached when it leads to the new one; else (the first leg of a
        mission, a jump) where the vehicle is."""
        came_from = self.plan.points.get(self.leg.number) if self.plan and self.leg else None
        if came_from is not None and came_from.next_number == s.waypoint:
            return came_from.north, came_from.east
        return s.north, s.east

    def _mode(self, s: Sample) -> list[Finding]:
        lim = self.limits
        if checks.unasked_mode(s, self.started):
            if self._off_mission == s.mode:
                return []
            before = self._off_mission or (self._last.mode if self._last is not None else "?")
            self._off_mission = s.mode
            return [Finding(self.vehicle, "mode", WARNING,
                            f"vehicle {self.vehicle}: mode {before} -> {s.mode}, not asked for by "
                            f"the gcs{checks.reason(s, lim)}", True)]  # fmt: skip
        back = s.in_mission or s.gcs_ending or s.mission_finished
        if self._off_mission is not None and back:
            self._off_mission = None
            return [Finding(self.vehicle, "mode", INFO,
                            f"vehicle {self.vehicle} cleared (mode not asked for): {s.mode}",
                            False)]  # fmt: skip
        return []

    def _energy(self, s: Sample) -> list[Finding]:
        lim = self.limits
        if not self._low_energy and s.energy_pct < lim.low_energy_pct:
            self._low_energy = True
            return [Finding(self.vehicle, "low_energy", WARNING,
                            f"vehicle {self.vehicle} low energy: {s.energy_pct:g} % left "
                            f"(below {lim.low_energy_pct:g} %)", True)]  # fmt: skip
        if self._low_energy and s.energy_pct >= lim.low_energy_pct + lim.energy_hysteresis_pct:
            self._low_energy = False
            return [Finding(self.vehicle, "low_energy", INFO,
                            f"vehicle {self.vehicle} cleared (low energy): {s.energy_pct:.0f} % "
                            "left", False)]  # fmt: skip
        return []
