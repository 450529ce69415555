"""What the checks are fed: one Sample per telemetry state, and the Plan the vehicle flies (the
uploaded MissionCommand's waypoints in local metres), both plain values so the checks stay pure."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from services.messages import cmasi

UNLIMITED = -1  # a loiter without an end


@dataclass(frozen=True)
class PlanPoint:
    """One waypoint of the plan: local north/east (m), altitude in its own frame."""

    number: int
    north: float
    east: float
    altitude: float
    above_home: bool  # AltitudeType AGL: uploaded relative to home (MAV_FRAME_GLOBAL_RELATIVE_ALT)
    speed_mps: float  # 0: not commanded
    next_number: int
    loiter_ms: int = 0  # time to circle there (UNLIMITED: for ever); 0: no loiter

    def altitude_msl(self, home_alt_m: float | None) -> float | None:
        """The commanded altitude MSL; None for one above home while home is unknown."""
        if not self.above_home:
            return self.altitude
        return None if home_alt_m is None else home_alt_m + self.altitude


def _loiter_ms(actions) -> int:
    for a in actions:
        if isinstance(a, cmasi.LoiterAction):
            return UNLIMITED if a.Duration <= 0 else int(a.Duration)
    return 0


@dataclass
class Plan:
    """A MissionCommand as the checks see it: waypoints by Number and their order."""

    command_id: int
    points: dict[int, PlanPoint] = field(default_factory=dict)

    @classmethod
    def of(cls, cmd: cmasi.MissionCommand, frame) -> Plan:
        """The plan of ``cmd`` in ``frame`` (a LocalFrame: lat/lon -> north/east metres). A loiter
        in the command's own action list is flown at its first waypoint (gcs.vehicle_commands)."""
        plan = cls(cmd.CommandID)
        whole = _loiter_ms(cmd.VehicleActionList)
        for i, wp in enumerate(cmd.WaypointList):
            n, e = frame.to_ne(wp.Latitude, wp.Longitude)
            loiter = _loiter_ms(wp.VehicleActionList) or (whole if i == 0 else 0)
            plan.points[wp.Number] = PlanPoint(
                wp.Number,
                n,
                e,
                wp.Altitude,
                wp.AltitudeType == cmasi.AltitudeType.AGL,
                wp.Speed if wp.Speed > 0 else 0.0,
                wp.NextWaypoint,
                loiter,
            )
        return plan

    def remaining_m(self, number: int, north: float, east: float) -> float:
        """Route length left from (north, east) through waypoint ``number`` to the plan's end
        (a plan that loops back counts each waypoint once)."""
        total, at, seen = 0.0, (north, east), set()
        while number in self.points and number not in seen:
            seen.add(number)
            p = self.points[number]
            total += math.dist(at, (p.north, p.east))
            at, number = (p.north, p.east), p.next_number
        return total


@dataclass(frozen=True)
class Leg:
    """The leg being flown: from where the vehicle was when the waypoint became current."""

    number: int
    start_ms: int
    start_north: float
    start_east: float
    start_alt_m: float

    def cross_track_m(self, to: PlanPoint, north: float, east: float) -> float:
        """Distance from the line start → waypoint (from the start point on a leg of length 0)."""
        dn, de = to.north - self.start_north, to.east - self.start_east
        length = math.hypot(dn, de)
        rn, re = north - self.start_north, east - self.start_east
        if length < 1.0:
            return math.hypot(rn, re)
        return abs(rn * de - re * dn) / length

    def length_m(self, to: PlanPoint) -> float:
        return math.hypot(to.north - self.start_north, to.east - self.start_east)


@dataclass(frozen=True)
class Sample:
    """One telemetry state of one vehicle, with what the gcs knows beside it."""

    t_ms: int  # scenario time
    north: float
    east: float
    alt_m: float  # MSL
    airspeed_mps: float
    vertical_speed_mps: float  # up positive
    energy_pct: float
    energy_rate_pct_s: float  # measured burn (0: not measured yet)
    waypoint: int  # CurrentWaypoint (0: none)
    mode: str  # the autopilot's own name of its mode
    in_mission: bool  # the mode flies the mission (ArduPlane AUTO, PX4 AUTO.MISSION)
    mission_finished: bool = False  # the autopilot says the mission is complete
    gcs_ending: bool = False  # the gcs itself sent the vehicle home or down (--end)
    landing: bool = False  # a landing the gcs or the autopilot flies (not a crash)
    on_ground: bool = False  # EXTENDED_SYS_STATE says ON_GROUND
    home_alt_m: float | None = None  # HOME_POSITION altitude MSL
    ground_alt_m: float = 0.0  # terrain MSL under the vehicle, as far as the gcs knows
    min_speed_mps: float = 0.0  # the vehicle's configured minimum airspeed
    nominal_speed_mps: float = 0.0
    statustext: tuple[tuple[int, str], ...] = ()  # recent (t_ms, text) from the autopilot
    #: Speed along the route over the last made_good_window_ms (None: not measured yet); the
    #: monitor fills it in from the samples before.
    made_good_mps: float | None = None

    @property
    def height_m(self) -> float:
        """Height above the ground (0 when the vehicle says it is on the ground)."""
        return 0.0 if self.on_ground else self.alt_m - self.ground_alt_m
