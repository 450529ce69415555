"""Vehicle definitions (TOML) and their loader. Stdlib only.

Public API:
    VehicleSpec, InitialState      frozen dataclasses (see vehicles.spec for every field)
    load(path) -> VehicleSpec      read one TOML file; raises VehicleError (a ValueError) with
                                   a one-line message naming the file and the problem
    default_spec(id=1)             the bundled default aircraft (vehicles/default.toml)
    from_scenario_values(id, lat_deg, lon_deg, alt_m, *, label, heading_deg, airspeed_mps,
        nominal_speed_mps, min_speed_mps, max_speed_mps, max_bank_deg, camera_hfov_deg,
        energy_rate, port, base) -> VehicleSpec
                                   a scenario's AirVehicleConfiguration + AirVehicleState, given
                                   as plain numbers (alt_m MSL), mapped onto the default airframe
    to_toml(spec) -> str           write a spec as TOML (what load() reads back), for subprocesses
    sysid_for(vehicle_id) -> int   ID in 1..250 -> itself, else 1 + (ID - 1) mod 250
    sysid_map(vehicle_ids) -> dict one scenario's sysids, all distinct (collisions moved on)

A TOML file holds the VehicleSpec fields at top level and an optional [initial] table with the
InitialState fields (lat_deg, lon_deg, alt_m MSL, heading_deg, airspeed_mps, ground_alt_m).
"""

from vehicles.spec import (
    MODELS_DIR,
    PACKAGE_DIR,
    InitialState,
    VehicleError,
    VehicleSpec,
    default_spec,
    from_mapping,
    from_scenario_values,
    load,
    sysid_for,
    sysid_map,
    to_toml,
)

__all__ = [
    "MODELS_DIR",
    "PACKAGE_DIR",
    "InitialState",
    "VehicleError",
    "VehicleSpec",
    "default_spec",
    "from_mapping",
    "from_scenario_values",
    "load",
    "sysid_for",
    "sysid_map",
    "to_toml",
]
