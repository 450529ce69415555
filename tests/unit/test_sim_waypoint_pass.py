"""A waypoint missed is still passed (issue #17): ArduPlane's finish line square to the leg
(Location::line_path_proportion), and its set_next_WP rule that a leg the aircraft is already
past the end of starts where the aircraft is. Without the rule a repeated waypoint (a zero-length
leg), passed outside its acceptance radius, was chased as a point inside the turn circle for ever;
that orbit showed only in full flights (tests/sitl/test_fleet_ten.py keeps it away), here the
repeats of a waypoint passed wide are checked to be flown in order. Also: home is on the ground under an aircraft started in the air, so relative altitudes are
heights above that ground."""

from __future__ import annotations

import pytest

import vehicles
from sim import items as it
from sim.geo import line_path_proportion
from sim.modes import FlightMode
from sim.vehicle import SimVehicle


def test_line_path_proportion_is_arduplanes():
    a, b = (0.0, 0.0), (100.0, 0.0)
    assert line_path_proportion(a, b, a) == 0.0
    assert line_path_proportion(a, b, (100.0, 70.0)) == pytest.approx(1.0)  # on the finish line
    assert line_path_proportion(a, b, (-50.0, 10.0)) == pytest.approx(-0.5)
    assert line_path_proportion(b, b, (3.0, 4.0)) == 1.0  # a zero-length leg is done


@pytest.fixture
def vehicle():
    v = SimVehicle(vehicles.default_spec(3), gcs_port=9)  # no GCS: telemetry goes nowhere
    yield v
    v.close()


def _waypoint(v: SimVehicle, seq: int, n: float, e: float, radius: float) -> it.Item:
    lat, lon = v.frame.to_latlon(n, e)
    height = v.spec.initial.alt_m - v.home_alt  # level flight, relative to home
    return it.Item(
        seq, it.FRAME_GLOBAL_RELATIVE_ALT_INT, it.NAV_WAYPOINT, 0, 1, 0.0, radius, 0.0, 0.0,
        int(round(lat * 1e7)), int(round(lon * 1e7)), height, it.MISSION,
    )  # fmt: skip


def test_home_is_the_ground_under_an_aircraft_started_in_the_air(vehicle):
    assert vehicle.spec.initial.alt_m >= 100.0  # in the air
    assert vehicle.home_alt == vehicle.spec.initial.ground_alt_m


def test_a_repeated_waypoint_passed_wide_is_still_reached(vehicle):
    v = vehicle
    ap = v.autopilot
    heading = v.spec.initial.heading_deg
    assert heading == 0.0  # the default spec flies north: the point lies ahead and aside
    # 400 m ahead and 250 m aside, 5 m acceptance: flown past, never into its radius
    side = [_waypoint(v, s, 400.0, 250.0, 5.0) for s in (1, 2, 3)]
    beyond = _waypoint(v, 4, 400.0, 2000.0, 0.0)
    ap.set_mission([v.home_item(), *side, beyond])
    assert ap.set_mode(FlightMode.AUTO)
    reached: list[int] = []
    for _ in range(int(300.0 / v.dt)):  # the whole mission takes about two minutes
        v.step()
        reached += ap.reached
        ap.reached.clear()
        if ap.complete:
            break
    assert reached[:4] == [1, 2, 3, 4], reached
    assert ap.complete
