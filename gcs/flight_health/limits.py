"""The flight-health thresholds, each with why it is what it is. A user overrides any of them
with ``HealthLimits(...)`` (gcs.flight_health.fleet.FleetHealth takes one)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class HealthLimits:
    """Thresholds of the checks (distances m, speeds m/s, times ms, energy percent)."""

    #: A leg may take this many times its expected time (length / commanded speed) before the
    #: vehicle counts as making no progress: wind, turns onto the leg and a slow climb stretch
    #: a leg, an aircraft that orbits or is blown back never ends it.
    progress_factor: float = 3.0
    #: ...plus this much: a very short leg still gets a turn's worth of time.
    progress_margin_ms: int = 60_000
    #: Altitude off the commanded one by more than this is off plan: ArduPlane's TECS holds a few
    #: metres in cruise; 30 m is the issue's acceptance bound.
    altitude_m: float = 30.0
    #: ...for longer than this (a gust, a turn's sag and the capture of a new altitude pass).
    altitude_hold_ms: int = 20_000
    #: The climb (or descent) rate a new waypoint altitude is granted at before the altitude
    #: check starts: below every fixed-wing's best climb rate, so a plain climb never warns.
    climb_allowance_mps: float = 2.0
    #: Cross-track error from the current leg past this is off plan: several turn radii, more than
    #: wind drift or an L1 capture ever puts an aircraft off its line.
    cross_track_m: float = 300.0
    cross_track_hold_ms: int = 30_000
    #: After each new leg (a waypoint turn) the cross-track check waits this long: the turn onto
    #: the leg itself is flown off the line.
    turn_grace_ms: int = 45_000
    #: Energy left below this is low (ArduPilot's and PX4's low-battery warnings sit at 15-25 %).
    low_energy_pct: float = 20.0
    #: ...and clears only this much above it, so the telemetry's whole-percent steps do not flap.
    energy_hysteresis_pct: float = 2.0
    #: The route left must fit in the energy left minus this reserve (percent).
    energy_reserve_pct: float = 0.0
    #: The speed along the route is measured over this window: wind and detours count, a turn
    #: at a waypoint does not.
    made_good_window_ms: int = 60_000
    #: A STATUSTEXT this recent is taken as the autopilot's reason for a mode change.
    reason_window_ms: int = 5_000
    #: Height above the ground within which a sink or a stall is an impact, not a recoverable
    #: upset.
    near_ground_m: float = 15.0
    #: Sinking faster than this near the ground is no landing: a fixed-wing touches down at
    #: 1-2 m/s; a dead-stick glide into the ground sinks at 3 m/s and more.
    impact_sink_mps: float = 2.5
    #: Airspeed below this share of the vehicle's minimum speed near the ground is a stall (or a
    #: vehicle at rest where it was not landed).
    stall_fraction: float = 0.8
    #: Above this height (and speed) a vehicle counts as airborne: only an airborne vehicle can
    #: hit the ground.
    airborne_m: float = 20.0
