"""Geometry, L1 guidance and fence geometry, as pure functions."""

from __future__ import annotations

import math

import pytest

from sim import items as it
from sim.fence import Fence, Zone, check_list
from sim.geo import LocalFrame, turn_radius
from sim.guidance import L1Guidance


def test_local_frame_round_trips_and_scales():
    f = LocalFrame(25.0, -80.0)
    lat, lon = f.to_latlon(1000.0, -2000.0)
    n, e = f.to_ne(lat, lon)
    assert n == pytest.approx(1000.0, abs=1e-6) and e == pytest.approx(-2000.0, abs=1e-6)
    assert f.to_ne(25.0 + 1 / 60, -80.0)[0] == pytest.approx(1846.0, rel=2e-3)  # 1 nmi-ish


def test_turn_radius_matches_the_formula():
    assert turn_radius(22.0, 20.0) == pytest.approx(22**2 / (9.80665 * math.tan(math.radians(20))))


def test_l1_on_the_line_flies_straight_and_turns_back_towards_it():
    g = L1Guidance(math.radians(20))
    a, b = (0.0, 0.0), (1000.0, 0.0)
    assert g.line(a, b, (100.0, 0.0), (22.0, 0.0)) == pytest.approx(0.0, abs=1e-9)
    right = g.line(a, b, (100.0, 30.0), (22.0, 0.0))  # east (right) of a northbound track
    assert right < 0 and g.crosstrack == pytest.approx(30.0)
    left = g.line(a, b, (100.0, -30.0), (22.0, 0.0))
    assert left == pytest.approx(-right)


def test_l1_bank_is_limited_to_max_bank():
    g = L1Guidance(math.radians(20))
    bank = g.line((0.0, 0.0), (1000.0, 0.0), (100.0, 5000.0), (-22.0, 0.0))
    assert abs(bank) == pytest.approx(math.radians(20))


def test_l1_on_the_orbit_commands_the_centripetal_bank():
    g = L1Guidance(math.radians(30))
    r, v = 200.0, 22.0
    bank = g.circle((0.0, 0.0), r, True, (r, 0.0), (0.0, v))  # north of centre heading east
    assert bank == pytest.approx(math.atan(v * v / r / 9.80665), rel=0.02)
    ccw = g.circle((0.0, 0.0), r, False, (r, 0.0), (0.0, -v))
    assert ccw == pytest.approx(-bank, rel=1e-6)


def _vertex(cmd, n_vertices, lat, lon):
    return it.Item(
        0,
        6,
        cmd,
        0,
        1,
        float(n_vertices),
        0,
        0,
        0,
        round(lat * 1e7),
        round(lon * 1e7),
        0.0,
        it.FENCE,
    )


def test_fence_polygon_and_circle_breaches():
    f = LocalFrame(25.0, -80.0)
    fence = Fence(f)
    box = [f.to_latlon(n, e) for n, e in [(-100, -100), (-100, 100), (100, 100), (100, -100)]]
    items = [_vertex(it.FENCE_POLYGON_EXCLUSION, 4, *p) for p in box]
    assert check_list(items) is None
    fence.load(items)
    assert fence.is_breach((0.0, 0.0)) and not fence.is_breach((500.0, 0.0))
    assert fence.update((0.0, 0.0), 1000) and not fence.update((1.0, 0.0), 1100)
    assert fence.breach_count == 1 and fence.breach_time_ms == 1000
    keep_in = it.Item(
        0,
        6,
        it.FENCE_CIRCLE_INCLUSION,
        0,
        1,
        1000.0,
        0,
        0,
        0,
        250_000_000,
        -800_000_000,
        0.0,
        it.FENCE,
    )
    fence.load([keep_in])
    assert not fence.is_breach((900.0, 0.0)) and fence.is_breach((1100.0, 0.0))


def test_fence_list_checks():
    p = (25.0, -80.0)
    assert check_list([_vertex(it.FENCE_POLYGON_INCLUSION, 4, *p)] * 3) is not None
    assert check_list([_vertex(it.FENCE_POLYGON_INCLUSION, 2, *p)] * 2) is not None
    bad_circle = it.Item(0, 6, it.FENCE_CIRCLE_EXCLUSION, 0, 1, 0.0, 0, 0, 0, 0, 0, 0.0, 1)
    assert check_list([bad_circle]) == "MAV_MISSION_INVALID_PARAM1"


def test_zone_polygon_is_ray_cast():
    z = Zone(True, polygon=((0, 0), (0, 10), (10, 10), (10, 0)))
    assert z.contains((5, 5)) and not z.contains((15, 5)) and not z.contains((5, -1))
