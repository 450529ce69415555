"""Wind from the vehicle TOML and from `--wind FROM_DEG/SPEED_MPS`: good values are taken, bad
ones are one-line errors (exit status 2 from the CLI), never a traceback."""

from __future__ import annotations

import pytest

import vehicles
from gcs import cli
from vehicles import VehicleError
from vehicles.spec import parse_wind, to_toml, with_wind

GOOD = "id = 1\n[initial]\nlat_deg = 45.3\nlon_deg = -121.0\nalt_m = 700.0\n"


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("270/10", (270.0, 10.0)),
        ("0/0", (0.0, 0.0)),
        ("360/5", (0.0, 5.0)),
        ("90.5/3.25", (90.5, 3.25)),
    ],
)
def test_parse_wind(text, value):
    assert parse_wind(text) == value


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("abc", "expected FROM_DEG/SPEED_MPS"),
        ("90/", "expected FROM_DEG/SPEED_MPS"),
        ("/5", "expected FROM_DEG/SPEED_MPS"),
        ("90/5/1", "expected FROM_DEG/SPEED_MPS"),
        ("400/5", "direction 400 outside 0..360"),
        ("-10/5", "direction -10 outside 0..360"),
        ("90/-3", "speed -3 outside 0..30"),
        ("90/31", "speed 31 outside 0..30"),
        ("nan/3", "direction nan outside"),
        ("90/inf", "speed inf outside"),
    ],
)
def test_parse_wind_rejects_with_one_line(text, problem):
    with pytest.raises(VehicleError) as err:
        parse_wind(text)
    assert problem in str(err.value) and "\n" not in str(err.value)


def test_toml_wind_loads_round_trips_and_is_overridden(tmp_path):
    path = tmp_path / "v.toml"
    path.write_text('wind_from_deg = 270\nwind_speed_mps = 8\nturbulence = "light"\n' + GOOD)
    spec = vehicles.load(path)
    assert (spec.wind_from_deg, spec.wind_speed_mps, spec.turbulence) == (270.0, 8.0, "light")
    (tmp_path / "back.toml").write_text(to_toml(spec))
    assert vehicles.load(tmp_path / "back.toml") == spec
    windy = with_wind(spec, (90.0, 5.0))
    assert (windy.wind_from_deg, windy.wind_speed_mps, windy.turbulence) == (90.0, 5.0, "light")
    assert with_wind(spec, None) is spec
    assert vehicles.default_spec().wind_speed_mps == 0.0
    assert vehicles.default_spec().turbulence == "none"


@pytest.mark.parametrize(
    ("line", "problem"),
    [
        ("wind_from_deg = 400\n", "wind direction 400 outside 0..360"),
        ("wind_speed_mps = -1\n", "wind speed -1 outside 0..30"),
        ("wind_speed_mps = 45\n", "wind speed 45 outside 0..30"),
        ('turbulence = "extreme"\n', "turbulence 'extreme' is not one of none, light"),
        ("turbulence = 3\n", "turbulence must be a string"),
        ('wind_speed_mps = "fast"\n', "wind_speed_mps must be a number"),
    ],
)
def test_toml_wind_out_of_range_is_a_one_line_error(tmp_path, line, problem):
    path = tmp_path / "v.toml"
    path.write_text(line + GOOD)
    with pytest.raises(VehicleError) as err:
        vehicles.load(path)
    msg = str(err.value)
    assert str(path) in msg and problem in msg and "\n" not in msg


@pytest.mark.parametrize("command", ["fly", "sim"])
@pytest.mark.parametrize("value", ["abc", "90/", "400/5", "90/-3"])
def test_cli_bad_wind_exits_2_with_one_line(capsys, command, value):
    with pytest.raises(SystemExit) as ex:
        cli.main([command, "scenario.xml", "--wind", value])
    assert ex.value.code == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "--wind" in err and repr(value) in err and "Traceback" not in err


def test_cli_wind_only_where_we_run_the_aircraft():
    parser = cli.make_parser()
    assert parser.parse_args(["fly", "s.xml", "--wind", "270/10"]).wind == (270.0, 10.0)
    assert parser.parse_args(["sim", "s.xml", "--wind", "90/5"]).wind == (90.0, 5.0)
    assert parser.parse_args(["fly", "s.xml"]).wind is None
    with pytest.raises(SystemExit):  # a real vehicle's weather is not ours to set
        parser.parse_args(["connect", "udpin://127.0.0.1:1", "s.xml", "--wind", "270/10"])


def test_cli_bad_toml_wind_exits_2_with_one_line(tmp_path, capsys):
    path = tmp_path / "v.toml"
    path.write_text('turbulence = "gale"\n' + GOOD)
    assert cli.main(["sim", "--vehicle", str(path), "--duration", "0"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "turbulence 'gale'" in err
