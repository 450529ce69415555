"""Route extension (§12 step 5): the detour adds the length asked for, in every regime, stays a
continuous flyable path, and is spliced into waypoints with consistent numbering."""

import math

import pytest

from services.geometry import route_extension as rx
from services.messages import cmasi
from tests.unit.tasks_support import FRAME, loc, ne

R = rx.turn_radius(20.0, 20.0)
STEP = 2.0 * math.pi * R / 8.0
STRAIGHT = [(0.0, 0.0), (5000.0, 0.0)]


def lateral(p, a=STRAIGHT[0], b=STRAIGHT[1]):
    """Signed distance of p from the line a→b."""
    ux, uy = (b[0] - a[0]) / math.dist(a, b), (b[1] - a[1]) / math.dist(a, b)
    return (p[0] - a[0]) * uy - (p[1] - a[1]) * ux


def heading_changes(points):
    out = []
    for a, b, c in zip(points, points[1:], points[2:], strict=False):
        if math.dist(a, b) < 1e-6 or math.dist(b, c) < 1e-6:
            continue
        h1 = math.atan2(b[1] - a[1], b[0] - a[0])
        h2 = math.atan2(c[1] - b[1], c[0] - b[0])
        out.append(abs((h2 - h1 + math.pi) % (2 * math.pi) - math.pi))
    return out


def test_turn_radius_is_1_2_v2_over_g_tan_bank_with_at_least_one_degree():
    assert rx.turn_radius(20.0, 20.0) == pytest.approx(1.2 * 400 / (9.80665 * math.tan(0.349066)))
    assert R == pytest.approx(134.48, abs=0.01)
    assert rx.turn_radius(20.0, -20.0) == R
    assert rx.turn_radius(20.0, 0.0) == rx.turn_radius(20.0, 1.0)


@pytest.mark.parametrize(
    ("k", "kind"),
    [
        (0.1, "bubble"),
        (1.0, "bubble"),
        (2.2, "bubble"),  # just under 2R(π − 2) = 2.28 R
        (2.5, "loop"),
        (4.0, "loop"),
        (6.2, "loop"),  # just under 2πR
        (6.4, "racetrack"),
        (12.0, "racetrack"),
        (40.0, "racetrack"),
    ],
)
def test_added_length_matches_in_every_regime_and_the_path_stays_continuous(k, kind):
    extra = k * R
    ext = rx.plan_extension(STRAIGHT, extra, R)
    assert ext.kind == kind and ext.segment == 0
    full = [STRAIGHT[0], *ext.points, STRAIGHT[1]]
    assert rx.polyline_length(full) - 5000.0 == pytest.approx(extra, rel=1e-6)
    assert ext.added_m == pytest.approx(extra, rel=1e-6)
    # it leaves and rejoins the segment on the segment itself
    first, last = ext.points[0], ext.points[-1]
    assert abs(lateral(first)) < 1e-6 and abs(lateral(last)) < 1e-6
    assert 0.0 < first[0] < 5000.0 and 0.0 < last[0] < 5000.0
    # no jump longer than one discretisation step, no turn sharper than 45° (+ chord margin)
    inner = [math.dist(a, b) for a, b in zip(ext.points, ext.points[1:], strict=False)]
    assert max(inner) <= STEP + 1e-6
    assert max(heading_changes(full)) <= math.radians(45.0) * 1.06
    # it never strays further than the shapes allow
    assert max(abs(lateral(p)) for p in ext.points) <= 4.0 * R


def test_long_extensions_fly_whole_circles_before_the_racetrack():
    circle = rx.circle_length(R)
    ext = rx.plan_extension(STRAIGHT, 40.0 * R, R)
    entry = ext.points[0]
    returns = sum(1 for p in ext.points[1:] if math.dist(p, entry) < 1e-6)
    assert returns == math.floor(40.0 * R / circle) - 1  # each circle ends where it began
    assert circle == pytest.approx(16.0 * R * math.sin(math.pi / 8.0))


def test_the_manoeuvre_is_centred_on_the_longest_segment():
    path = [(0.0, 0.0), (500.0, 0.0), (500.0, 3000.0), (1300.0, 3000.0)]
    ext = rx.plan_extension(path, 1.0 * R, R)
    assert ext.segment == 1
    a, b = path[1], path[2]
    entry, exit_ = ext.points[0], ext.points[-1]
    assert entry[0] == pytest.approx(500.0) and exit_[0] == pytest.approx(500.0)
    # (segment − room) / 2 on either side
    assert entry[1] - a[1] == pytest.approx(b[1] - exit_[1], abs=1e-6)


def test_without_room_one_full_circle_is_flown_for_a_short_extension():
    short = [(0.0, 0.0), (30.0, 0.0)]
    ext = rx.plan_extension(short, 100.0, R)  # a bubble of 100 m needs ~470 m of straight
    assert ext.kind == "circles"
    assert ext.added_m == pytest.approx(rx.circle_length(R))


def test_without_room_a_long_extension_flies_the_nearest_number_of_circles():
    short = [(0.0, 0.0), (30.0, 0.0)]
    circle = rx.circle_length(R)
    ext = rx.plan_extension(short, 4.4 * circle, R)
    assert ext.kind == "circles" and ext.added_m == pytest.approx(4 * circle)


def test_a_refused_side_flies_on_the_other_and_a_refused_path_is_none():
    left_refused = rx.plan_extension(STRAIGHT, R, R, fits=lambda pts: min(p[1] for p in pts) > -1)
    assert min(p[1] for p in left_refused.points) >= -1e-6
    assert max(p[1] for p in left_refused.points) > R / 2
    right_refused = rx.plan_extension(STRAIGHT, R, R, fits=lambda pts: max(p[1] for p in pts) < 1)
    assert max(p[1] for p in right_refused.points) <= 1e-6
    assert rx.plan_extension(STRAIGHT, R, R, fits=lambda pts: False) is None


def test_nothing_to_add_or_nowhere_to_add_it():
    assert rx.plan_extension(STRAIGHT, 0.0, R) is None
    assert rx.plan_extension(STRAIGHT, 100.0, 0.0) is None
    assert rx.plan_extension([(0.0, 0.0)], 100.0, R) is None


def waypoints(points, first=5, tasks=(7,), self_loop=False):
    out = []
    for k, (n, e) in enumerate(points):
        where = loc(n, e, 300.0)
        out.append(
            cmasi.Waypoint(
                Latitude=where.Latitude,
                Longitude=where.Longitude,
                Altitude=300.0,
                Number=first + k,
                NextWaypoint=first + k + 1,
                Speed=20.0,
                AssociatedTasks=list(tasks),
            )
        )
    out[-1].NextWaypoint = out[-1].Number if self_loop else 0
    out[0].VehicleActionList = [cmasi.GimbalStareAction(PayloadID=1)]
    return out


def test_waypoints_get_the_detour_renumbered_consecutively():
    wps = waypoints([(0.0, 0.0), (3000.0, 0.0), (3000.0, 200.0)])
    out, ext = rx.extend_waypoints(wps, FRAME, 5.0 * R, R)
    assert ext.segment == 0
    numbers = [w.Number for w in out]
    assert numbers == list(range(5, 5 + len(out)))
    assert [w.NextWaypoint for w in out[:-1]] == numbers[1:]
    assert out[-1].NextWaypoint == 0  # still open: the task base appends its terminal copy
    inserted = out[1 : 1 + len(ext.points)]
    assert all(w.AssociatedTasks == [7] and w.Altitude == 300.0 for w in inserted)
    assert all(w.Speed == 20.0 and w.VehicleActionList == [] for w in inserted)
    assert len(out[0].VehicleActionList) == 1  # the original keeps its actions
    pts = [ne(w) for w in out]
    assert rx.polyline_length(pts) - 3200.0 == pytest.approx(5.0 * R, abs=0.01)


def test_a_self_looping_last_waypoint_still_loops_on_itself():
    wps = waypoints([(0.0, 0.0), (3000.0, 0.0)], first=1, self_loop=True)
    out, _ = rx.extend_waypoints(wps, FRAME, 2.0 * R, R)
    assert out[-1].NextWaypoint == out[-1].Number == len(out)
