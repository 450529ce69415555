"""From a scenario's AirVehicleConfiguration + AirVehicleState to simulated aircraft specs, and
which of them start on the ground.

On the ground: the scenarios carry no terrain (ground at 0 m MSL, as the sims take it), so a state
is on the ground when its height above the ground is at most GROUND_HEIGHT_M (AGL: Altitude
itself; MSL: Altitude minus the 0 m ground) and it is slower than the airframe's minimum flying
speed (Airspeed and Groundspeed both). Speed alone says nothing: OpenUxAS's own example states
(05_AssignTasks, 00_Template) carry Airspeed 0 at 100 or 500 m MSL and are aircraft in the air.
A vehicle TOML's `on_ground = true` (the base spec) starts it on the ground whatever its state.
"""

from __future__ import annotations

from dataclasses import replace

import vehicles
from services.messages import cmasi
from services.messages import vehicles as messages_vehicles
from services.scenario import Scenario
from vehicles.spec import InitialState, with_wind

GROUND_HEIGHT_M = 2.0  # a state this close to the ground (and too slow to fly) is on it
GROUND_MSL_M = 0.0  # the scenarios' ground: they carry no terrain


class ScenarioVehicleError(ValueError):
    """A scenario vehicle that cannot be simulated (no state, nothing to fly)."""


def _camera_hfov(cfg: cmasi.EntityConfiguration) -> float | None:
    for p in cfg.PayloadConfigurationList:
        if isinstance(p, cmasi.CameraConfiguration):
            return p.MaxHorizontalFieldOfView or None
    return None


def flyable_ids(scenario: Scenario) -> list[int]:
    """The scenario's vehicles that a MAVLink link can fly: air, ground and surface vehicles
    (not radio towers, stationary sensors or plain EntityConfigurations)."""
    kinds = (
        cmasi.AirVehicleConfiguration,
        messages_vehicles.GroundVehicleConfiguration,
        messages_vehicles.SurfaceVehicleConfiguration,
    )
    return sorted(
        {c.ID for c in scenario.objects(cmasi.EntityConfiguration) if isinstance(c, kinds)}
    )


def state_on_ground(state: cmasi.EntityState, min_speed_mps: float) -> bool:
    """The scenario's ground rule (module docstring): near the ground and too slow to fly."""
    loc = state.Location
    if loc is None:
        return False
    ground = 0.0 if loc.AltitudeType == cmasi.AltitudeType.AGL else GROUND_MSL_M
    speed = max(getattr(state, "Airspeed", 0.0) or 0.0, getattr(state, "Groundspeed", 0.0) or 0.0)
    return loc.Altitude - ground <= GROUND_HEIGHT_M and speed < min_speed_mps


def ground_start_ids(scenario: Scenario) -> list[int]:
    """The scenario's air vehicles whose state is on the ground (for vehicles the gcs does not
    simulate: `gcs connect`), judged against each one's MinimumSpeed (else the default
    airframe's)."""
    floor = vehicles.default_spec().min_speed_mps
    states = {s.ID: s for s in scenario.objects(cmasi.EntityState)}
    return sorted(
        cfg.ID
        for cfg in scenario.objects(cmasi.AirVehicleConfiguration)
        if cfg.ID in states and state_on_ground(states[cfg.ID], cfg.MinimumSpeed or floor)
    )


def launch_points(scenario: Scenario) -> dict[int, tuple[float, float, float, float]]:
    """Each scenario vehicle's start (lat, lon, alt MSL on the 0 m ground, heading): where it
    takes off from and lands (gcs.flight_end), unless the gcs sees it elsewhere on the ground."""
    return {
        s.ID: (s.Location.Latitude, s.Location.Longitude, GROUND_MSL_M, s.Heading)
        for s in scenario.objects(cmasi.EntityState)
        if s.Location is not None
    }


def _on_ground(spec: vehicles.VehicleSpec, state: cmasi.EntityState) -> vehicles.VehicleSpec:
    """The spec started on the ground if its state (or its TOML) says so: stopped on the ground
    under the state's position, facing its heading (alt_m = ground_alt_m = the 0 m ground)."""
    if not (spec.on_ground or state_on_ground(state, spec.min_speed_mps)):
        return spec
    i = spec.initial
    start = InitialState(
        lat_deg=i.lat_deg,
        lon_deg=i.lon_deg,
        alt_m=GROUND_MSL_M,
        heading_deg=i.heading_deg,
        airspeed_mps=None,
        ground_alt_m=GROUND_MSL_M,
    )
    return replace(spec, on_ground=True, initial=start)


def sim_specs(
    scenario: Scenario, wind: tuple[float, float] | None = None
) -> list[vehicles.VehicleSpec]:
    """One spec per air vehicle of the scenario, in configuration order, started from its state;
    ``wind`` (from_deg, speed_mps), the `--wind` option, blows on every one of them.

    Altitudes are taken as MSL over ground at 0 m (the scenarios carry no terrain); a vehicle on
    the ground (module docstring) gets ``on_ground=True``."""
    states = {s.ID: s for s in scenario.objects(cmasi.EntityState)}
    specs = []
    for cfg in scenario.objects(cmasi.AirVehicleConfiguration):
        state = states.get(cfg.ID)
        if state is None:
            raise ScenarioVehicleError(
                f"{scenario.path}: vehicle {cfg.ID} has a configuration but no AirVehicleState"
            )
        loc = state.Location
        airspeed = getattr(state, "Airspeed", 0.0) or None
        spec = vehicles.from_scenario_values(
            cfg.ID,
            loc.Latitude,
            loc.Longitude,
            loc.Altitude,
            label=cfg.Label,
            heading_deg=state.Heading,
            airspeed_mps=airspeed,
            nominal_speed_mps=cfg.NominalSpeed or None,
            min_speed_mps=cfg.MinimumSpeed or None,
            max_speed_mps=cfg.MaximumSpeed or None,
            max_bank_deg=cfg.NominalFlightProfile.MaxBankAngle or None,
            camera_hfov_deg=_camera_hfov(cfg),
        )
        specs.append(_on_ground(spec, state))
    if not specs:
        raise ScenarioVehicleError(f"{scenario.path}: the scenario has no AirVehicleConfiguration")
    try:
        sysids = vehicles.sysid_map(s.id for s in specs)
    except ValueError as exc:
        raise ScenarioVehicleError(f"{scenario.path}: {exc}") from None
    return [with_wind(replace(s, sysid=sysids[s.id]), wind) for s in specs]
