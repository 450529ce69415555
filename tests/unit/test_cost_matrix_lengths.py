"""The batch leg lengths of a cost-only request equal VisibilityMap.route()'s, leg by leg."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon, box

from services.geometry.visibility import NoRoute, VisibilityMap
from services.geometry.visibility_batch import NO_ROUTE, leg_lengths
from services.geometry.zones import circumscribed_circle, rectangle

CLEARANCE = 20.0
HALF = 4000.0


def _near_edge(draw, poly: Polygon) -> tuple[float, float]:
    """A point within the clearance band of a zone edge (inside or outside the zone)."""
    ring = poly.exterior
    p = ring.interpolate(draw(st.floats(0, 1)), normalized=True)
    c = poly.centroid
    d = np.array([p.x - c.x, p.y - c.y])
    d /= max(np.hypot(*d), 1e-9)
    off = draw(st.floats(-CLEARANCE * 0.9, CLEARANCE * 0.9))
    return float(p.x + off * d[0]), float(p.y + off * d[1])


@st.composite
def worlds(draw):
    """A keep-in polygon (a square with a corner cut and a notch, so it is not convex), 1-5
    keep-outs, and points: free ones, some in a clearance band, some inside a keep-out or
    outside the keep-in."""
    cut = draw(st.floats(200, 2500))
    keep_in = Polygon(
        [(-HALF, -HALF), (HALF, -HALF), (HALF, HALF - cut), (HALF - cut, HALF), (-HALF, HALF)]
    )
    depth = draw(st.floats(100, 3000))
    keep_in = keep_in.difference(box(-600, HALF - depth, 400, HALF + 1))
    keep_outs = []
    for _ in range(draw(st.integers(1, 5))):
        cx, cy = draw(st.floats(-3000, 3000)), draw(st.floats(-3000, 3000))
        if draw(st.booleans()):
            w, h = draw(st.floats(50, 2500)), draw(st.floats(50, 2500))
            keep_outs.append(rectangle(cx, cy, w, h, draw(st.floats(0, 180))))
        else:
            keep_outs.append(circumscribed_circle(cx, cy, draw(st.floats(30, 700))))
    coord = st.floats(-HALF - 100, HALF + 100)
    pts = [(draw(coord), draw(coord)) for _ in range(draw(st.integers(4, 10)))]
    for _ in range(draw(st.integers(0, 3))):
        zone = draw(st.sampled_from([keep_in, *keep_outs]))
        pts.append(_near_edge(draw, zone))
    return keep_in, keep_outs, pts


@settings(
    max_examples=120, derandomize=True, deadline=None, suppress_health_check=list(HealthCheck)
)
@given(worlds())
def test_batch_lengths_equal_single_routes(case):
    keep_in, keep_outs, pts = case
    single = VisibilityMap([keep_in], keep_outs, clearance=CLEARANCE)
    batch = VisibilityMap([keep_in], keep_outs, clearance=CLEARANCE)
    legs = [(a, b) for a in pts for b in pts]
    got = leg_lengths(batch, legs)
    for (a, b), length in zip(legs, got.tolist(), strict=True):
        want = single.route(a, b)
        if isinstance(want, NoRoute):
            assert length == NO_ROUTE, (a, b, want.reason, length)
        else:
            assert abs(length - want.length) <= 1e-6, (a, b, want.length, length)


def test_batch_lengths_without_keep_ins_and_with_none_at_all():
    ko = [box(-100, -100, 100, 100), box(300, -500, 320, 500)]
    pts = [(-500.0, 0.0), (500.0, 0.0), (0.0, 0.0), (0.0, 110.0), (310.0, 0.0), (0.0, -900.0)]
    legs = [(a, b) for a in pts for b in pts]
    for single, batch in (
        (VisibilityMap([], ko, clearance=5.0), VisibilityMap([], ko, clearance=5.0)),
        (VisibilityMap(clearance=5.0), VisibilityMap(clearance=5.0)),
    ):
        got = leg_lengths(batch, legs)
        routed = 0
        for (a, b), length in zip(legs, got.tolist(), strict=True):
            want = single.route(a, b)
            if isinstance(want, NoRoute):
                assert length == NO_ROUTE
            else:
                routed += 1
                assert abs(length - want.length) <= 1e-6
        assert routed >= 16  # most legs have a route; the point inside a keep-out has none
    assert leg_lengths(VisibilityMap(), []).shape == (0,)


@settings(max_examples=40, derandomize=True, deadline=None, suppress_health_check=list(HealthCheck))
@given(worlds())
def test_batches_reuse_and_leave_the_memo_route_would(case):
    """A second batch reads the points the first (and single routes between) left in the
    per-point memo; every memo entry is the one route() makes for that point."""
    keep_in, keep_outs, pts = case
    single = VisibilityMap([keep_in], keep_outs, clearance=CLEARANCE)
    batch = VisibilityMap([keep_in], keep_outs, clearance=CLEARANCE)
    half = pts[: len(pts) // 2]
    leg_lengths(batch, [(a, b) for a in half for b in half])
    batch.route(pts[-1], pts[0])
    legs = [(a, b) for a in pts for b in pts]
    got = leg_lengths(batch, legs)
    for (a, b), length in zip(legs, got.tolist(), strict=True):
        want = single.route(a, b)
        assert length == (
            NO_ROUTE if isinstance(want, NoRoute) else pytest.approx(want.length, abs=1e-6)
        )
    for key, (cand, dist, seen) in single._cache.items():
        mine = batch._cache.get(key)
        if mine is None:
            continue
        np.testing.assert_array_equal(mine[0], cand)
        np.testing.assert_array_equal(mine[1], dist)
        known = (seen >= 0) & (mine[2] >= 0)
        np.testing.assert_array_equal(mine[2][known], seen[known])


@settings(max_examples=60, derandomize=True, deadline=None, suppress_health_check=list(HealthCheck))
@given(worlds(), st.booleans())
def test_entries_of_many_points_equal_one_at_a_time(case, bounded):
    """The batch free-space test gives every point the verdict and band projection _entry
    gives it alone: free points, points in a clearance band, forbidden ones, repeats."""
    keep_in, keep_outs, pts = case
    keep_ins = [keep_in] if bounded else []
    single = VisibilityMap(keep_ins, keep_outs, clearance=CLEARANCE)
    batch = VisibilityMap(keep_ins, keep_outs, clearance=CLEARANCE)
    asked = pts + pts[:2]
    got = batch.entries(asked)
    assert got == [single._entry(x, y) for x, y in asked]


@pytest.mark.parametrize("bounded", [True, False])
def test_entries_free_band_and_forbidden_points(bounded):
    """One of each kind, as the batch must tell them apart: free, in a keep-out's clearance
    band (flown to its projection), inside a keep-out, outside the keep-in."""
    keep_in = box(-1000, -1000, 1000, 1000)
    keep_out = box(-100, -100, 100, 100)
    vmap = VisibilityMap([keep_in] if bounded else [], [keep_out], clearance=CLEARANCE)
    free, band, inside = (500.0, 500.0), (110.0, 0.0), (0.0, 0.0)
    asked = [free, band, inside] + ([(2000.0, 0.0)] if bounded else [])
    got = vmap.entries(asked)
    assert got[0] == (None, free)
    assert got[1][0] is None and got[1][1][0] == pytest.approx(100.0 + CLEARANCE, abs=1.0)
    assert got[2][0] == "inside a keep-out zone"
    if bounded:
        assert got[3][0] == "outside the keep-in zones"
    assert got == [
        VisibilityMap([keep_in] if bounded else [], [keep_out], CLEARANCE)._entry(*p) for p in asked
    ]
