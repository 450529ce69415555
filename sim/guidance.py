"""Lateral guidance: L1 nonlinear path following (Park, Deyst & How 2004) for straight legs and
circles. A reference point at distance L1 ahead on the path gives the lateral acceleration
a = 2 V^2 sin(eta) / L1, turned into a bank angle limited to the vehicle's max bank, so the
aircraft turns at its own radius v^2 / (g tan phi_max) and holds straight legs tightly."""

from __future__ import annotations

import math

from sim.geo import GRAVITY

Vec = tuple[float, float]


class L1Guidance:
    """Bank-angle commands that track a line or a circle in local north/east metres."""

    def __init__(self, max_bank_rad: float, period_s: float = 17.0, damping: float = 0.75) -> None:
        self.max_bank = max_bank_rad
        self.period = period_s
        self.damping = damping
        self.crosstrack = 0.0  # last straight-leg cross-track error, m (right of track positive)
        self.along = 0.0  # last distance flown along the leg from its start, m

    def l1_distance(self, ground_speed: float) -> float:
        """L1 = damping * period * V / pi (the reference point's distance ahead)."""
        return max(self.damping * self.period * ground_speed / math.pi, 20.0)

    def _pursue(self, tn: float, te: float, vn: float, ve: float, v: float, l1: float) -> float:
        eta = math.atan2(vn * te - ve * tn, vn * tn + ve * te)  # positive: target to the right
        eta = max(-math.pi / 2, min(math.pi / 2, eta))
        accel = 2.0 * v * v * math.sin(eta) / l1
        return max(-self.max_bank, min(self.max_bank, math.atan(accel / GRAVITY)))

    def line(self, a: Vec, b: Vec, pos: Vec, vel: Vec) -> float:
        """Bank command (rad) to follow the line from a through b."""
        vn, ve = vel
        v = math.hypot(vn, ve)
        if v < 1.0:
            return 0.0
        dn, de = b[0] - a[0], b[1] - a[1]
        length = math.hypot(dn, de)
        if length < 1.0:
            return self.point(b, pos, vel)
        un, ue = dn / length, de / length
        rn, re = pos[0] - a[0], pos[1] - a[1]
        xt = un * re - ue * rn
        along = un * rn + ue * re
        self.crosstrack, self.along = xt, along
        l1 = self.l1_distance(v)
        if abs(xt) < l1:
            ahead = along + math.sqrt(l1 * l1 - xt * xt)
            tn, te = a[0] + un * ahead - pos[0], a[1] + ue * ahead - pos[1]
        else:
            # Far off the line: head for it at 45 degrees to the track; L1 captures it after.
            s = 1.0 if xt > 0 else -1.0
            tn, te = un + s * ue, ue - s * un
        return self._pursue(tn, te, vn, ve, v, l1)

    def point(self, target: Vec, pos: Vec, vel: Vec) -> float:
        """Bank command (rad) to fly straight at a point."""
        vn, ve = vel
        v = math.hypot(vn, ve)
        if v < 1.0:
            return 0.0
        tn, te = target[0] - pos[0], target[1] - pos[1]
        return self._pursue(tn, te, vn, ve, v, self.l1_distance(v))

    def circle(self, centre: Vec, radius: float, clockwise: bool, pos: Vec, vel: Vec) -> float:
        """Bank command (rad) to orbit centre at radius, clockwise seen from above if clockwise."""
        vn, ve = vel
        v = math.hypot(vn, ve)
        if v < 1.0:
            return 0.0
        l1 = self.l1_distance(v)
        sign = 1.0 if clockwise else -1.0
        rn, re = pos[0] - centre[0], pos[1] - centre[1]
        d = math.hypot(rn, re)
        if d < 1.0:
            rn, re, d = 1.0, 0.0, 1.0
        un, ue = rn / d, re / d  # outward unit vector
        tn, te = -sign * ue, sign * un  # direction of travel round the orbit
        if abs(d - radius) <= l1 <= d + radius:
            # The L1 point is where the circle of radius L1 round the aircraft meets the orbit,
            # on the side ahead; on the orbit it yields exactly the centripetal V^2 / R.
            k = (d * d + radius * radius - l1 * l1) / (2.0 * d)
            h = math.sqrt(max(radius * radius - k * k, 0.0))
            pn, pe = centre[0] + k * un + h * tn, centre[1] + k * ue + h * te
            return self._pursue(pn - pos[0], pe - pos[1], vn, ve, v, l1)
        if d > radius:
            # Far outside: fly at the tangent point on the side that joins the orbit direction.
            ang = -sign * math.asin(min(radius / d, 1.0))
            cn, ce = -un, -ue
            ca, sa = math.cos(ang), math.sin(ang)
            return self._pursue(cn * ca - ce * sa, cn * sa + ce * ca, vn, ve, v, l1)
        # Deep inside a large orbit: fly outwards, turning into the orbit direction.
        return self._pursue(tn + un, te + ue, vn, ve, v, l1)
