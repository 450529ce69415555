"""vehicles/: TOML loading, errors that name the file, scenario mapping, sysid mapping."""

from __future__ import annotations

import tomllib

import pytest

import vehicles
from vehicles import VehicleError


def test_default_vehicle_flies_the_openuxas_envelope():
    spec = vehicles.default_spec(2)
    assert spec.id == 2 and spec.label == "UAV2" and spec.mavlink_sysid == 2
    assert spec.min_speed_mps <= 22.0 <= spec.max_speed_mps
    assert spec.cruise_speed_mps == 22.0 and spec.max_bank_deg == 20.0
    assert spec.initial is not None


def test_to_toml_round_trips():
    spec = vehicles.from_scenario_values(12, 25.1, -80.8, 150.0, heading_deg=45, label='a "b"')
    assert vehicles.from_mapping(tomllib.loads(vehicles.to_toml(spec))) == spec


def test_scenario_values_map_onto_the_default_airframe():
    spec = vehicles.from_scenario_values(
        400,
        25.18,
        -80.86,
        100.0,
        heading_deg=90.0,
        airspeed_mps=0.0,
        nominal_speed_mps=22.0,
        min_speed_mps=20.0,
        max_speed_mps=35.0,
        max_bank_deg=25.0,
        camera_hfov_deg=30.0,
        energy_rate=3e-4,
    )
    assert spec.id == 400 and spec.mavlink_sysid == 150  # 1 + (400 - 1) mod 250
    assert (spec.min_speed_mps, spec.cruise_speed_mps, spec.max_speed_mps) == (20.0, 22.0, 35.0)
    assert spec.max_bank_deg == 25.0 and spec.camera_hfov_deg == 30.0
    assert spec.energy_rate_pct_per_s == pytest.approx(0.03)
    assert spec.initial.heading_deg == 90.0 and spec.initial.airspeed_mps is None


@pytest.mark.parametrize(
    ("vid", "sysid"), [(1, 1), (250, 250), (251, 1), (0, 250), (500, 250), (501, 1)]
)
def test_sysid_mapping(vid, sysid):
    assert vehicles.sysid_for(vid) == sysid


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("id = 1\nbogus = 3\n", "unknown key(s) bogus"),
        ("label = 'x'\n", "missing key 'id'"),
        ("id = 'one'\n", "id must be an integer"),
        ("id = 1\nmin_speed_mps = 30.0\n", "speeds must satisfy"),
        ("id = 1\nsysid = 300\n", "sysid 300 outside"),
        ("id = 1\n[initial]\nlat_deg = 95.0\nlon_deg = 0.0\nalt_m = 1.0\n", "not a lat/lon"),
        ("id = 1\n[initial]\nlat_deg = 1.0\n", "bad [initial] table"),
        ("id = = 1\n", "malformed TOML"),
    ],
)
def test_bad_files_raise_one_line_errors_naming_the_file(tmp_path, text, problem):
    path = tmp_path / "v.toml"
    path.write_text(text)
    with pytest.raises(VehicleError) as err:
        vehicles.load(path)
    msg = str(err.value)
    assert str(path) in msg and problem in msg and "\n" not in msg


def test_missing_file(tmp_path):
    with pytest.raises(VehicleError, match="no such file"):
        vehicles.load(tmp_path / "nope.toml")


def test_scenario_speeds_below_the_airframe_minimum_are_raised():
    floor = vehicles.default_spec().min_speed_mps
    spec = vehicles.from_scenario_values(
        1, 25.0, -80.0, 100.0, nominal_speed_mps=12.0, min_speed_mps=10.0, max_speed_mps=30.0
    )
    assert spec.min_speed_mps == floor and spec.cruise_speed_mps == floor
    assert spec.max_speed_mps == 30.0
