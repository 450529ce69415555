"""Stretching a route by a given length (uxas-tasks-extended §12 step 5, RouteExtension).

A vehicle that would reach a rendezvous too early flies a detour inserted into one straight
segment of its route: a "bubble" (left θ, right 2θ, left θ arcs) for short extra lengths, the same
shape opened into a loop for longer ones, and whole circles plus a racetrack beyond one circle.
Arcs are flown at the turn radius R and discretised every 2πR/8; the detour's *polyline* adds
exactly the length asked for, because that polyline is what the vehicle is timed on.

Differences from the original, on purpose: the shape parameters are solved on the discretised
polyline (not on the ideal arcs), so the added length is exact; a detour may be refused by a
``fits`` test (keep-in/keep-out), and then the other side or the next longest segment is tried;
when no segment can hold the manoeuvre, whole circles (which need no straight room) are flown,
as many as come closest to the extra length (at least one), instead of always one.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass

from services.geometry.frame import LocalFrame
from services.messages import cmasi

G = 9.80665
STEPS_PER_CIRCLE = 8
_STEP_RAD = 2.0 * math.pi / STEPS_PER_CIRCLE
_MARGIN = 1.05  # arcs get their chord count from a slightly larger angle than the ideal one
_BISECTIONS = 60

NE = tuple[float, float]
Fits = Callable[[list[NE]], bool]


def turn_radius(speed_mps: float, bank_deg: float) -> float:
    """R = 1.2·V²/(g·tan φ), φ = max(|bank|, 1°): a turn the vehicle flies with some margin."""
    phi = math.radians(max(abs(bank_deg), 1.0))
    return 1.2 * speed_mps * speed_mps / (G * math.tan(phi))


def polyline_length(points: list[NE]) -> float:
    return sum(math.dist(a, b) for a, b in zip(points, points[1:], strict=False))


@dataclass(frozen=True)
class Shape:
    """A detour in local coordinates (x along the segment, y to one side), entered at
    (entry_x, 0) and left at (exit_x, 0); ``room`` is the straight length it needs."""

    kind: str
    points: list[NE]
    entry_x: float
    room: float


@dataclass(frozen=True)
class Extension:
    """Where the detour goes: ``points`` are inserted between path[segment] and path[segment+1]."""

    kind: str
    segment: int
    points: list[NE]
    added_m: float


def _turn(
    centre: NE, radius: float, h0: float, h1: float, left: bool, n: int | None = None
) -> list[NE]:
    """Points of a turn from heading h0 to h1 (radians from +x, left positive), every ≤ 2πR/8
    unless ``n`` fixes the chord count."""
    if n is None:
        n = _chords(abs(h1 - h0))
    sign = 1.0 if left else -1.0
    out = []
    for k in range(1, n + 1):
        h = h0 + (h1 - h0) * k / n
        out.append(
            (centre[0] + sign * radius * math.sin(h), centre[1] - sign * radius * math.cos(h))
        )
    return out


def _chords(angle: float, margin: float = 1.0) -> int:
    return max(1, math.ceil(angle * margin / _STEP_RAD - 1e-9))


def _circles(count: int, x: float, radius: float) -> list[NE]:
    """``count`` left circles touching the track at (x, 0), each ending where it began."""
    one = _turn((x, radius), radius, 0.0, 2.0 * math.pi, True)
    one[-1] = (x, 0.0)
    return one * count


def _bubble(theta: float, radius: float, ideal: float) -> list[NE]:
    """Left θ, right 2θ, left θ from (0, 0), back on the track at (4R sin θ, 0); the chord
    counts are those of the ``ideal`` angle, so that the length grows steadily with θ."""
    r, s, c = radius, math.sin(theta), math.cos(theta)
    one, two = _chords(ideal, _MARGIN), _chords(2 * ideal, _MARGIN)
    pts = _turn((0.0, r), r, 0.0, theta, True, one)
    pts += _turn((2 * r * s, r * (1 - 2 * c)), r, theta, -theta, False, two)
    pts += _turn((4 * r * s, r), r, -theta, 0.0, True, one)
    pts[-1] = (4 * r * s, 0.0)
    return pts


def _extra(entry_x: float, points: list[NE]) -> float:
    """Length a detour adds to the straight segment it replaces part of."""
    exit_x = points[-1][0] if points else entry_x
    return polyline_length([(entry_x, 0.0), *points]) - (exit_x - entry_x)


def _bisect(f: Callable[[float], float], target: float, lo: float, hi: float) -> float:
    """x in [lo, hi] with f(x) = target, f increasing."""
    for _ in range(_BISECTIONS):
        mid = (lo + hi) / 2.0
        lo, hi = (mid, hi) if f(mid) < target else (lo, mid)
    return (lo + hi) / 2.0


def bubble_shape(extra_m: float, radius: float) -> Shape:
    """A bubble (ideal θ ≤ π/2, i.e. L < 2R(π − 2)) or, opened wider, a loop (L < 2πR)."""
    ideal = _bisect(lambda t: 4 * radius * (t - math.sin(t)), extra_m, 0.0, math.pi)
    theta = _bisect(lambda t: _extra(0.0, _bubble(t, radius, ideal)), extra_m, 0.0, math.pi)
    kind = "bubble" if ideal <= math.pi / 2 else "loop"
    return Shape(kind, _bubble(theta, radius, ideal), 0.0, 4 * radius * math.sin(theta))


def circle_length(radius: float) -> float:
    """Polyline length of one discretised circle."""
    return STEPS_PER_CIRCLE * 2.0 * radius * math.sin(_STEP_RAD / 2.0)


def racetrack_shape(extra_m: float, radius: float) -> Shape:
    """N = ⌊L/C⌋ − 1 circles, then a racetrack back along the track whose straights take the
    rest: two half circles and two straights of s, entered at x = s and left at x = 0."""
    circle = circle_length(radius)
    n = max(0, math.floor(extra_m / circle) - 1)
    s = max(0.0, (extra_m - (n + 1) * circle) / 2.0)
    r = radius
    pts = _circles(n, s, r)
    pts += _turn((s, r), r, 0.0, math.pi, True)
    pts[-1] = (s, 2 * r)
    pieces = max(1, math.ceil(s / (_STEP_RAD * r)))
    pts += [(s - s * k / pieces, 2 * r) for k in range(1, pieces + 1)]
    pts += _turn((0.0, r), r, math.pi, 2 * math.pi, True)
    pts[-1] = (0.0, 0.0)
    return Shape("racetrack", pts, s, s)


def circles_shape(count: int, radius: float) -> Shape:
    return Shape("circles", _circles(count, 0.0, radius), 0.0, 0.0)


def shapes(extra_m: float, radius: float) -> Iterator[Shape]:
    """The manoeuvre for this length, then what to fly when no segment can hold it."""
    if extra_m < 2.0 * math.pi * radius:
        yield bubble_shape(extra_m, radius)
    else:
        yield racetrack_shape(extra_m, radius)
    yield circles_shape(max(1, round(extra_m / circle_length(radius))), radius)


def _place(a: NE, b: NE, shape: Shape, side: float) -> list[NE]:
    """The shape's points in the frame of segment a→b, its room centred on the segment."""
    seg = math.dist(a, b)
    u = ((b[0] - a[0]) / seg, (b[1] - a[1]) / seg) if seg > 1e-9 else (1.0, 0.0)
    v = (-u[1] * side, u[0] * side)
    start = (seg - shape.room) / 2.0
    out = [(a[0] + (start + shape.entry_x) * u[0], a[1] + (start + shape.entry_x) * u[1])]
    for x, y in shape.points:
        x += start
        out.append((a[0] + x * u[0] + y * v[0], a[1] + x * u[1] + y * v[1]))
    return out


def plan_extension(
    path: list[NE], extra_m: float, radius: float, fits: Fits | None = None
) -> Extension | None:
    """Where and how to add ``extra_m`` metres to ``path`` (None if nothing can be added).

    Segments are tried longest first (ties: earliest), each side in turn; ``fits`` sees the
    detour's points, from where it leaves the segment to where it rejoins it, and may refuse
    them (airspace)."""
    if extra_m <= 0.0 or radius <= 0.0 or len(path) < 2:
        return None
    order = sorted(range(len(path) - 1), key=lambda i: (-math.dist(path[i], path[i + 1]), i))
    for shape in shapes(extra_m, radius):
        for i in order:
            a, b = path[i], path[i + 1]
            if math.dist(a, b) + 1e-6 < shape.room:
                break
            for side in (1.0, -1.0):
                pts = _place(a, b, shape, side)
                if fits is None or fits(pts):
                    added = polyline_length([a, *pts, b]) - math.dist(a, b)
                    return Extension(shape.kind, i, pts, added)
    return None


def extend_waypoints(
    waypoints: list[cmasi.Waypoint],
    frame: LocalFrame,
    extra_m: float,
    radius: float,
    fits: Fits | None = None,
) -> tuple[list[cmasi.Waypoint], Extension] | None:
    """The waypoints with the detour inserted, all renumbered (in place) consecutively from
    the first one's number; with the Extension, or None if nothing could be added.

    New waypoints copy the segment's first waypoint (altitude, speed, tags) without its vehicle
    actions. The last waypoint keeps its kind of ending: self-looping if it was, else unlinked
    (so that a task base can still append its terminal copy)."""
    path = [frame.to_ne(w.Latitude, w.Longitude) for w in waypoints]
    ext = plan_extension(path, extra_m, radius, fits)
    if ext is None:
        return None
    template = waypoints[ext.segment]
    added = []
    for n, e in ext.points:
        wp = copy.deepcopy(template)
        wp.Latitude, wp.Longitude = frame.to_latlon(n, e)
        wp.VehicleActionList = []
        added.append(wp)
    out = waypoints[: ext.segment + 1] + added + waypoints[ext.segment + 1 :]
    last = waypoints[-1]
    self_loop = last.NextWaypoint == last.Number
    first = waypoints[0].Number
    for k, wp in enumerate(out):
        wp.Number = first + k
    for wp, nxt in zip(out, out[1:], strict=False):
        wp.NextWaypoint = nxt.Number
    out[-1].NextWaypoint = out[-1].Number if self_loop else last.NextWaypoint
    return out, ext
