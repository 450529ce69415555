"""Ground start, take-off roll and landing on JSBSim's landing gear (sim/takeoff_landing.py driving
sim/fdm.py directly, no MAVLink): the controllers as the autopilot uses them through Runway."""

from __future__ import annotations

import math

import pytest
from pymavlink.dialects.v20 import common as mavlink

from sim import takeoff_landing as tl
from sim.control import Controller, Gains
from sim.fdm import FlightModel
from sim.geo import LocalFrame, wrap_pi
from sim.guidance import L1Guidance
from sim.runway import Runway
from sim.wind import Wind

LAT, LON, RUNWAY_MSL, HEADING = 25.18, -80.86, 10.0, 30.0
RATE_HZ, DIVIDER = 60.0, 2  # as sim.vehicle steps it: 30 Hz control


class Rig:
    """One aircraft, its runway state and the autopilot's loops, stepped like SimVehicle.step."""

    def __init__(self, model: FlightModel) -> None:
        self.fdm = model
        self.frame = LocalFrame(LAT, LON)
        self.runway = Runway(tl.runway_settings(19.0, 22.0), model.trim_elevator)
        self.ctl = Controller(model.trim_elevator, model.trim_throttle, 3.0, Gains())
        self.guidance = L1Guidance(math.radians(20.0))
        self.dt = model.dt * DIVIDER
        self.t = 0.0

    @property
    def pos(self) -> tuple[float, float]:
        s = self.fdm.state
        return self.frame.to_ne(s.lat_deg, s.lon_deg)

    def step(self, controls) -> None:
        self.fdm.command(*controls)
        self.fdm.step(DIVIDER)
        self.t += self.dt


def ground_rig() -> Rig:
    return Rig(
        FlightModel("J3Cub", LAT, LON, RUNWAY_MSL, HEADING, 22.0, rate_hz=RATE_HZ, on_ground=True)
    )


def test_landed_states_are_mavlinks():
    assert (tl.ON_GROUND, tl.IN_AIR, tl.TAKEOFF, tl.LANDING) == (
        mavlink.MAV_LANDED_STATE_ON_GROUND,
        mavlink.MAV_LANDED_STATE_IN_AIR,
        mavlink.MAV_LANDED_STATE_TAKEOFF,
        mavlink.MAV_LANDED_STATE_LANDING,
    )


def test_air_start_is_unchanged_and_airborne():
    m = FlightModel("J3Cub", LAT, LON, 300.0, HEADING, 22.0, rate_hz=RATE_HZ)
    assert not m.state.weight_on_wheels and m.state.wheel_height > 250.0
    assert m.state.airspeed == pytest.approx(22.0, abs=0.5)
    assert 0.3 < m.trim_throttle < 0.8


def test_ground_start_stays_put_disarmed_for_30_s():
    rig = ground_rig()
    s = rig.fdm.state
    assert s.weight_on_wheels and s.wheel_height == 0.0 and s.airspeed < 0.5
    # Standing on its wheels at the runway: the CG a gear height above it, tail down.
    assert RUNWAY_MSL < s.alt_m < RUNWAY_MSL + 2.0
    assert math.degrees(s.pitch) == pytest.approx(12.0, abs=2.0)
    assert abs(wrap_pi(s.yaw - math.radians(HEADING))) < math.radians(0.5)
    start = rig.pos
    while rig.t < 30.0:
        assert rig.runway.observe(rig.fdm.state, rig.dt) == tl.ON_GROUND
        controls = rig.runway.override(armed=False)
        assert controls == tl.PARKED
        rig.step(controls)
    moved = math.dist(start, rig.pos)
    assert moved < 0.2, f"a parked aircraft moved {moved:.2f} m"
    assert rig.fdm.ground_speed < 0.05 and s.weight_on_wheels


@pytest.mark.parametrize("wind_from", [120.0, 210.0, 300.0])
def test_parked_in_a_wind_stays_upright_and_put(wind_from):
    """A crosswind on a stopped aircraft would flip it through JSBSim's small-sideslip aero
    tables; sim.fdm fades the wind out on the wheels at walking pace (see _ground_wind)."""
    rig = ground_rig()
    rig.fdm.set_wind(Wind(wind_from, 8.0, "light"))
    start = rig.pos
    while rig.t < 30.0:
        rig.runway.observe(rig.fdm.state, rig.dt)
        rig.step(rig.runway.override(armed=False))
    s = rig.fdm.state
    assert rig.runway.landed_state == tl.ON_GROUND and s.weight_on_wheels
    assert abs(s.roll) < math.radians(2.0) and s.pitch > math.radians(10.0)
    assert math.dist(start, rig.pos) < 0.2


def test_take_off_roll_holds_the_runway_and_climbs_to_100_m():
    rig = ground_rig()
    states, max_heading_err = set(), 0.0
    target = RUNWAY_MSL + 100.0
    done = False
    while not done and rig.t < 150.0:
        rig.runway.observe(rig.fdm.state, rig.dt)
        done = rig.runway.takeoff("item", rig.pos, target, 12.0)
        if not done:
            states.add(rig.runway.landed_state)
        t = rig.runway.active
        if t is not None and t.phase == "roll":
            err = abs(wrap_pi(rig.fdm.state.yaw - math.radians(HEADING)))
            max_heading_err = max(max_heading_err, err)
        controls = rig.runway.override(armed=True) or rig.ctl.update(
            rig.fdm.state, rig.dt, 0.0, target, 22.0
        )
        rig.step(controls)
        if t is not None and t.airborne_at is not None:
            liftoff = math.hypot(*t.airborne_at)
    assert done, f"no take-off altitude after {rig.t:.0f} s"
    assert rig.fdm.state.alt_m >= target - 5.0
    assert states == {tl.TAKEOFF}  # until the item completes, then IN_AIR from the wheels
    assert rig.runway.landed_state == tl.IN_AIR
    assert liftoff < 400.0, f"take-off roll {liftoff:.0f} m"
    assert math.degrees(max_heading_err) < 5.0
    # The climb-out stays on the runway's line, wings level.
    along = rig.pos[0] * math.cos(math.radians(HEADING)) + rig.pos[1] * math.sin(
        math.radians(HEADING)
    )
    assert math.hypot(*rig.pos) == pytest.approx(along, abs=30.0)
    assert abs(rig.fdm.state.roll) < math.radians(6.0)


@pytest.mark.parametrize(("distance", "height"), [(1500.0, 100.0), (800.0, 40.0)])
def test_landing_stops_near_the_point_and_disarms(distance, height):
    frame = LocalFrame(LAT, LON)
    hdg = math.radians(HEADING)
    start = (-distance * math.cos(hdg), -distance * math.sin(hdg))
    lat, lon = frame.to_latlon(*start)
    rig = Rig(
        FlightModel(
            "J3Cub",
            lat,
            lon,
            RUNWAY_MSL + height,
            HEADING,
            22.0,
            rate_hz=RATE_HZ,
            ground_alt_m=RUNWAY_MSL,
        )
    )
    states = []
    done = False
    while not done and rig.t < 400.0:
        rig.runway.observe(rig.fdm.state, rig.dt)
        done = rig.runway.land(
            "item", rig.pos, start, (0.0, 0.0), RUNWAY_MSL, rig.guidance, rig.ctl
        )
        if not states or states[-1] != rig.runway.landed_state:
            states.append(rig.runway.landed_state)
        rig.step(rig.runway.override(armed=True))
    la = rig.runway.last_landing
    assert done, f"not stopped after {rig.t:.0f} s (phase {la.phase})"
    assert states == [tl.LANDING, tl.ON_GROUND]
    stop = math.hypot(*rig.pos)
    assert stop < 100.0, f"stopped {stop:.0f} m from the land point"
    assert la.touchdown_sink is not None and la.touchdown_sink < 2.0
    assert not la.bounced
    s = rig.fdm.state
    assert s.weight_on_wheels and rig.fdm.ground_speed < 0.3
    assert abs(s.roll) < math.radians(5.0) and s.pitch > math.radians(5.0)  # upright, tail down
    # Parked from then on.
    assert rig.runway.override(armed=False) == tl.PARKED
