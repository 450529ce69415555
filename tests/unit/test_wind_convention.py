"""The wind's "from" convention end to end: the vector put into JSBSim, the aircraft carried by
it, the WIND message the sim sends and the AirVehicleState the gcs fills from it."""

from __future__ import annotations

import math

import pytest

from gcs.telemetry import TelemetryAssembler
from sim.fdm import FlightModel
from sim.wind import TURBULENCE, Wind, from_velocity

FT = 0.3048


@pytest.mark.parametrize(
    ("from_deg", "north", "east"),
    [(0.0, -10.0, 0.0), (90.0, 0.0, -10.0), (180.0, 10.0, 0.0), (270.0, 0.0, 10.0)],
)
def test_wind_from_blows_the_other_way(from_deg, north, east):
    n, e = Wind(from_deg, 10.0).air_velocity()
    assert n == pytest.approx(north, abs=1e-9) and e == pytest.approx(east, abs=1e-9)
    back, speed = from_velocity(n, e)
    assert speed == pytest.approx(10.0)
    assert math.isclose(back, from_deg, abs_tol=1e-9) or math.isclose(back + 360, from_deg)


def test_calm_is_calm():
    assert Wind().calm and not Wind(0, 1).calm and not Wind(0, 0, "light").calm
    assert from_velocity(0.0, 0.0) == (0.0, 0.0)


def test_jsbsim_carries_the_aircraft_downwind():
    """From 270 at 10 m/s: the air moves east, and so (relative to its airspeed) does the
    aircraft: ground velocity - air velocity relative to the air = the wind."""
    m = FlightModel("J3Cub", 45.3, -121.0, 800.0, 0.0, 22.0)
    m.set_wind(Wind(270.0, 10.0))
    assert m.fdm["atmosphere/wind-east-fps"] * FT == pytest.approx(10.0)
    assert m.fdm["atmosphere/wind-north-fps"] * FT == pytest.approx(0.0, abs=1e-9)
    m.step(120)
    s = m.state
    assert (s.wind_north, s.wind_east) == (pytest.approx(0.0, abs=1e-6), pytest.approx(10.0))
    # the air-relative velocity's magnitude is the true airspeed (level flight, small AoA)
    air = math.hypot(s.v_north - s.wind_north, s.v_east - s.wind_east)
    assert air == pytest.approx(s.true_airspeed, rel=0.1)
    assert abs(m.ground_speed - s.true_airspeed) > 1.0


def test_turbulence_levels_reach_jsbsim():
    m = FlightModel("J3Cub", 45.3, -121.0, 800.0, 0.0, 22.0)
    m.set_wind(Wind(270.0, 5.0, "moderate"))
    assert m.fdm["atmosphere/turb-type"] == 3
    severity, w20 = TURBULENCE["moderate"]
    assert m.fdm["atmosphere/turbulence/milspec/severity"] == severity
    assert m.fdm["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] * FT == (
        pytest.approx(w20)
    )
    gusts = []
    for _ in range(20):
        m.step(30)
        gusts.append(math.hypot(m.state.wind_north, m.state.wind_east - 5.0))
    assert max(gusts) > 0.05  # the total wind moves about the steady one
    m.set_wind(Wind())
    assert m.fdm["atmosphere/turb-type"] == 0


def test_gcs_fills_wind_from_the_wind_message():
    a = TelemetryAssembler(1)
    gpi = dict(time_boot_ms=1000, lat=0, lon=0, alt=1000, vx=2200, vy=1000, vz=0, hdg=0)
    state = a.feed("GLOBAL_POSITION_INT", gpi)
    assert (state.WindSpeed, state.WindDirection) == (0.0, 0.0)  # none sent: calm
    a.feed("WIND", dict(direction=-90.0, speed=10.0, speed_z=0.0))
    a.feed("VFR_HUD", dict(airspeed=22.0, groundspeed=24.2, climb=0.0))
    state = a.feed("GLOBAL_POSITION_INT", gpi)
    assert state.WindSpeed == 10.0 and state.WindDirection == 270.0
    assert state.Airspeed == 22.0 and state.Groundspeed == pytest.approx(math.hypot(22, 10))
    assert state.Heading == 0.0 and state.Course == pytest.approx(math.degrees(math.atan2(10, 22)))
