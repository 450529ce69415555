"""Turn-radius smoothing of a planned polyline, never at the price of entering a zone.

Each corner is replaced by a circular arc of the vehicle's minimum turn radius, discretised into
waypoints. A corner of a visibility path wraps a zone corner, so an arc cut inside the turn would
usually clip the zone; the corner is then pushed outward so the arc passes just outside it. Every
candidate is checked with ``is_safe`` on the exact waypoint polyline; when neither fits, a smaller
radius is tried, and as a last resort the sharp corner is kept.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

XY = tuple[float, float]
ATTEMPTS = 4  # radius, radius/2, radius/4, radius/8
MIN_RADIUS = 1.0  # m: below this the vehicle turns on the spot, nothing to smooth


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.hypot(*v))
    return v / n if n > 0 else v


def fillet(
    prev: XY, corner: XY, nxt: XY, radius: float, spacing: float, room_out: float
) -> list[XY] | None:
    """Arc of ``radius`` tangent to prev→corner and corner→nxt, as points every ``spacing`` m of
    arc (tangent points included); None if the turn is too sharp for the room available.

    The tangent points may use the whole incoming segment but only ``room_out`` of the outgoing
    one (the next corner needs the rest)."""
    p, c, n = np.asarray(prev, float), np.asarray(corner, float), np.asarray(nxt, float)
    din, dout = _unit(c - p), _unit(n - c)
    turn = math.atan2(din[0] * dout[1] - din[1] * dout[0], float(din @ dout))
    delta = abs(turn)
    if delta < 1e-3 or delta > math.pi - 1e-3:
        return None
    t = radius * math.tan(delta / 2.0)
    if t > float(np.hypot(*(c - p))) or t > room_out:
        return None
    t1 = c - t * din
    left = np.array([-din[1], din[0]]) * (1.0 if turn > 0 else -1.0)
    centre = t1 + radius * left
    a0 = math.atan2(*(t1 - centre)[::-1])
    pieces = max(2, math.ceil(radius * delta / max(spacing, 1.0)))
    pts = []
    for k in range(pieces + 1):
        a = a0 + math.copysign(delta, turn) * k / pieces
        pts.append(
            (float(centre[0] + radius * math.cos(a)), float(centre[1] + radius * math.sin(a)))
        )
    return pts


def pushed_corner(prev: XY, corner: XY, nxt: XY, radius: float, margin: float) -> XY:
    """The corner moved outward along its bisector so that an arc of ``radius`` at the new corner
    passes ``margin`` outside the old one."""
    p, c, n = np.asarray(prev, float), np.asarray(corner, float), np.asarray(nxt, float)
    din, dout = _unit(c - p), _unit(n - c)
    cos_d = float(np.clip(din @ dout, -1.0, 1.0))
    delta = math.acos(cos_d)
    outward = _unit(din - dout)
    shift = radius * (1.0 / math.cos(delta / 2.0) - 1.0) + margin
    q = c + shift * outward
    return float(q[0]), float(q[1])


def smooth(
    points: Sequence[XY],
    radius: float,
    is_safe: Callable[[list[XY]], bool],
    spacing: float = 50.0,
    margin: float = 0.5,
) -> list[XY]:
    """The polyline with its corners rounded to ``radius`` wherever that stays safe."""
    pts = [tuple(map(float, p)) for p in points]
    if radius < MIN_RADIUS or len(pts) < 3:
        return pts
    out = [pts[0]]
    for i in range(1, len(pts) - 1):
        prev, corner, nxt = out[-1], pts[i], pts[i + 1]
        last = i == len(pts) - 2
        room = math.dist(corner, nxt) * (1.0 if last else 0.5)
        best = None
        r = radius
        for _ in range(ATTEMPTS):
            if r < MIN_RADIUS:
                break
            for where in ("inside", "outside"):
                c = corner if where == "inside" else pushed_corner(prev, corner, nxt, r, margin)
                room_c = math.dist(c, nxt) * (1.0 if last else 0.5) if where == "outside" else room
                arc = fillet(prev, c, nxt, r, spacing, room_c)
                if arc is not None and is_safe([prev, *arc, nxt]):
                    best = arc
                    break
            if best is not None:
                break
            r /= 2.0
        out.extend(best if best is not None else [corner])
    out.append(pts[-1])
    return out
