"""MoveOut (§1.2 extended): task points nudged out of keep-out zones."""

import math

import pytest
from shapely.geometry import Point

from services.geometry.move_out import keep_out_polygons, move_out, move_out_ne, r25
from services.messages import cmasi
from tests.unit.tasks_support import FRAME, loc, ne


def square_zone(zid=1, north=0.0, east=0.0, half=500.0):
    corners = [
        (north - half, east - half),
        (north - half, east + half),
        (north + half, east + half),
        (north + half, east - half),
    ]
    return cmasi.KeepOutZone(
        ZoneID=zid, Boundary=cmasi.Polygon(BoundaryPoints=[loc(n, e) for n, e in corners])
    )


def test_r25_rounds_the_25_degree_turn_radius_up_to_100_m():
    assert r25(22.0) == 200.0
    assert r25(10.0) == 100.0
    assert r25(0.0) == 0.0


def test_a_point_inside_goes_offset_beyond_the_nearest_boundary():
    polys = keep_out_polygons([square_zone()], FRAME)
    n, e = move_out_ne(0.0, 400.0, polys, 200.0, 300.0)
    assert (n, e) == pytest.approx((0.0, 800.0), abs=1e-6)
    assert not polys[0][1].contains(Point(e, n))


def test_a_point_whose_ring_touches_goes_offset_out_from_the_boundary():
    polys = keep_out_polygons([square_zone()], FRAME)
    n, e = move_out_ne(0.0, 600.0, polys, 200.0, 300.0)
    assert (n, e) == pytest.approx((0.0, 800.0), abs=1e-6)


def test_a_clear_point_is_unchanged_and_keeps_its_exact_location():
    target = loc(0.0, 2000.0, 123.0)
    moved = move_out(target, keep_out_polygons([square_zone()], FRAME), 200.0, 300.0, FRAME)
    assert moved == target


def test_the_first_zone_by_id_wins_and_altitude_is_kept():
    zones = [square_zone(zid=9, east=3000.0), square_zone(zid=2)]
    moved = move_out(loc(0.0, 100.0, 77.0), keep_out_polygons(zones, FRAME), 10.0, 50.0, FRAME)
    n, e = ne(moved)
    assert moved.Altitude == 77.0
    assert math.hypot(n, e - 550.0) < 1e-3
