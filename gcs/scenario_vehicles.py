"""From a scenario's AirVehicleConfiguration + AirVehicleState to simulated aircraft specs."""

from __future__ import annotations

from dataclasses import replace

import vehicles
from services.messages import cmasi
from services.messages import vehicles as messages_vehicles
from services.scenario import Scenario
from vehicles.spec import with_wind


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


def sim_specs(
    scenario: Scenario, wind: tuple[float, float] | None = None
) -> list[vehicles.VehicleSpec]:
    """One spec per air vehicle of the scenario, in configuration order, started from its state;
    ``wind`` (from_deg, speed_mps), the `--wind` option, blows on every one of them.

    Altitudes are taken as MSL over ground at 0 m (the scenarios carry no terrain)."""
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
        specs.append(
            vehicles.from_scenario_values(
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
        )
    if not specs:
        raise ScenarioVehicleError(f"{scenario.path}: the scenario has no AirVehicleConfiguration")
    try:
        sysids = vehicles.sysid_map(s.id for s in specs)
    except ValueError as exc:
        raise ScenarioVehicleError(f"{scenario.path}: {exc}") from None
    return [with_wind(replace(s, sysid=sysids[s.id]), wind) for s in specs]
