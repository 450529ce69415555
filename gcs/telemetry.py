"""MAVLink telemetry → cmasi.AirVehicleState, one assembler per vehicle.

The assembler is pure: it is fed decoded messages (name + field dict, as mavsdk's MavlinkDirect
plugin hands them over) and keeps the latest of each. Every GLOBAL_POSITION_INT closes one
AirVehicleState, so states come at the vehicle's position rate and carry that sample's
time_boot_ms as Time (the vehicle's own clock, which for the sim is sim time). MISSION_CURRENT
goes through the uploaded mission's seq map to CurrentWaypoint and AssociatedTasks. The
HEARTBEAT's autopilot decides how its modes read (gcs.autopilot_dialect); HOME_POSITION is kept
for the ArduPilot home item.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

from gcs.autopilot_dialect import (  # noqa: F401  (navigation_mode: callers find it here)
    MAV_AUTOPILOT_ARDUPILOTMEGA,
    MAV_TYPE_FIXED_WING,
    autopilot_name,
    is_homeward_mode,
    is_mission_mode,
    mode_name,
    navigation_mode,
)
from gcs.mission_items import MissionMap
from services.messages import cmasi

MAV_COMP_ID_AUTOPILOT1 = 1
MISSION_STATE_NO_MISSION = 1
MISSION_STATE_COMPLETE = 5
UINT16_UNKNOWN = 65535

ENERGY_RATE_WINDOW_MS = 60_000
#: Changes of the whole-percent energy kept for the rate: a slow burn (a fuel tank lasting hours)
#: moves battery_remaining by one percent every few minutes, so the rate spans changes this old.
ENERGY_HISTORY_MS = 30 * 60_000
STATUSTEXT_KEPT = 8  # the autopilot's last lines, for the reason of what it just did


def body_velocity(
    vn: float, ve: float, vd: float, roll: float, pitch: float, yaw: float
) -> tuple[float, float, float]:
    """NED velocity rotated into the body frame (u forward, v right, w down); angles in rad."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    u = cp * cy * vn + cp * sy * ve - sp * vd
    v = (sr * sp * cy - cr * sy) * vn + (sr * sp * sy + cr * cy) * ve + sr * cp * vd
    w = (cr * sp * cy + sr * sy) * vn + (cr * sp * sy - sr * cy) * ve + cr * cp * vd
    return u, v, w


@dataclass
class MissionProgress:
    """Where the vehicle is in its uploaded mission, from MISSION_CURRENT / MISSION_ITEM_REACHED
    (a waypoint counts as reached on its MISSION_ITEM_REACHED, or when MISSION_CURRENT moves on
    from it by one item)."""

    current: int = 0  # MISSION_CURRENT seq; == total once the mission is complete
    total: int = 0  # items of the mission the gcs uploaded
    reached: list[int] = field(default_factory=list)  # seqs, in MISSION_ITEM_REACHED order
    waypoints_reached: list[int] = field(default_factory=list)  # distinct waypoint Numbers
    finished: bool = False


class TelemetryAssembler:
    """Latest telemetry of one vehicle, closed into an AirVehicleState at each position sample."""

    def __init__(self, entity_id: int) -> None:
        self.entity_id = entity_id
        self.mission: MissionMap | None = None
        self.progress = MissionProgress()
        self.autopilot = 0
        self.base_mode = 0
        self.custom_mode = 0
        self.vehicle_type = MAV_TYPE_FIXED_WING
        self.heartbeat_seen = False
        self.heartbeats = 0  # the autopilot's HEARTBEATs so far
        self.home: dict = {}  # the last HOME_POSITION (#242)
        self.landed_state = 0  # EXTENDED_SYS_STATE (#245) MAV_LANDED_STATE; 0: not heard
        self._attitude: dict = {}
        self._hud: dict = {}
        self._wind: dict = {}  # the last WIND (#168, ardupilotmega), if the vehicle sends it
        self._energy: float | None = None
        self._energy_history: deque[tuple[int, float]] = deque()
        self._mission_seq: int | None = None
        self._mission_state = 0
        self._mission_ok = False
        self._mission_confirmed = False  # MISSION_CURRENT has spoken of our mission
        self.mission_lost = False  # ...and since then the vehicle reports no (or another) list
        self.uploading = False  # a new list is going up: MISSION_CURRENT speaks of neither
        self._shown: tuple[int, list[int]] = (0, [])
        self._position: dict = {}
        self.last_time_ms = 0
        # STATUSTEXT (#253) lines as (vehicle ms, severity, text): an autopilot says why it
        # changed mode ("Battery 1 is low", "GCS failsafe...") there (gcs.flight_health)
        self.statustexts: deque[tuple[int, int, str]] = deque(maxlen=STATUSTEXT_KEPT)

    def set_mission(self, mission: MissionMap) -> None:
        """Adopt the seq map of a mission the vehicle has just accepted."""
        self.mission = mission
        self.progress = MissionProgress(total=len(mission.items))
        self._mission_seq = None
        self._mission_ok = False
        self._mission_confirmed = False
        self.mission_lost = False

    @property
    def mode(self) -> cmasi.NavigationMode:
        return navigation_mode(self.autopilot, self.base_mode, self.custom_mode)

    @property
    def mission_confirmed(self) -> bool:
        """Whether MISSION_CURRENT has spoken of the mission set last (the vehicle holds it)."""
        return self._mission_confirmed

    @property
    def in_mission_mode(self) -> bool:
        return self.heartbeat_seen and self.mode == cmasi.NavigationMode.Waypoint

    @property
    def held_by_autopilot(self) -> str:
        """The mode's name when the autopilot itself is taking the vehicle home or down (a
        failsafe, or a pilot): an RTL or landing mode other than the RTL ArduPlane flies once
        its mission is complete. "" otherwise. The gcs then uploads but does not start."""
        if not self.heartbeat_seen:
            return ""
        if not is_homeward_mode(self.autopilot, self.base_mode, self.custom_mode):
            return ""
        if self.mission is not None and self.progress.finished:
            return ""  # the end of the last mission ("Mission complete, changing mode to RTL")
        return self.mode_name

    @property
    def mode_name(self) -> str:
        """The HEARTBEAT's mode in the autopilot's own words ("" before the first HEARTBEAT)."""
        if not self.heartbeat_seen:
            return ""
        return mode_name(self.autopilot, self.custom_mode, self.base_mode, self.vehicle_type)

    @property
    def autopilot_name(self) -> str:
        return autopilot_name(self.autopilot) if self.heartbeat_seen else ""

    def home_or_position(self) -> tuple[int, int, float] | None:
        """(lat degE7, lon degE7, alt m MSL) of HOME_POSITION if heard, else of the last
        GLOBAL_POSITION_INT; None when neither came yet."""
        if self.home:
            h = self.home
            return int(h.get("latitude", 0)), int(h.get("longitude", 0)), h.get("altitude", 0) / 1e3
        if self._position:
            g = self._position
            return int(g.get("lat", 0)), int(g.get("lon", 0)), int(g.get("alt", 0)) / 1000.0
        return None

    def feed(
        self, name: str, fields: dict, component_id: int = MAV_COMP_ID_AUTOPILOT1
    ) -> cmasi.AirVehicleState | None:
        """Take one decoded message; return the AirVehicleState it closes, if it closes one."""
        if name == "GLOBAL_POSITION_INT":
            self._position = fields
            return self._state(fields)
        if name == "ATTITUDE":
            self._attitude = fields
        elif name == "VFR_HUD":
            self._hud = fields
        elif name == "WIND":
            self._wind = fields
        elif name == "HEARTBEAT":
            if component_id == MAV_COMP_ID_AUTOPILOT1:
                self.heartbeats += 1
                self.autopilot = int(fields.get("autopilot", 0))
                self.base_mode = int(fields.get("base_mode", 0))
                self.custom_mode = int(fields.get("custom_mode", 0))
                self.vehicle_type = int(fields.get("type", MAV_TYPE_FIXED_WING))
                self.heartbeat_seen = True
        elif name == "HOME_POSITION":
            self.home = fields
        elif name == "STATUSTEXT":
            text = fields.get("text", "")
            if not isinstance(text, str):  # a char array decoded as a list
                text = "".join(chr(c) if isinstance(c, int) else str(c) for c in text)
            severity = int(fields.get("severity", 6))
            self.statustexts.append((self.last_time_ms, severity, text.rstrip("\x00").strip()))
        elif name == "EXTENDED_SYS_STATE":
            self.landed_state = int(fields.get("landed_state", 0))
        elif name in ("SYS_STATUS", "BATTERY_STATUS"):
            remaining = int(fields.get("battery_remaining", -1))
            if 0 <= remaining <= 100:
                self._energy = float(remaining)
                h = self._energy_history  # (time, percent) where the whole percent changed
                if not h or h[-1][1] != remaining:
                    h.append((self.last_time_ms, float(remaining)))
                while len(h) > 2 and self.last_time_ms - h[0][0] > ENERGY_HISTORY_MS:
                    h.popleft()
        elif name == "MISSION_CURRENT":
            before = self._shown
            self._mission_current(fields)
            if self._position and self._waypoint() != before:
                # a new current waypoint is news at once: the tasks must not wait for the next
                # position sample (which may be seconds of sim time away at a high speed-up)
                return self._state(self._position)
        elif name == "MISSION_ITEM_REACHED":
            self._item_reached(int(fields.get("seq", 0)))
        return None

    def _mission_current(self, fields: dict) -> None:
        if self.uploading:
            # the vehicle may already count in the new list while our map is still the old
            # one: a seq read through the wrong map would take the vehicle off its task
            return
        before = self.progress.current if self._mission_ok else None
        self._mission_seq = int(fields.get("seq", 0))
        self._mission_state = int(fields.get("mission_state", 0))
        self._mission_ok = self._mission_known(fields)
        if self._mission_ok:
            self._mission_confirmed = True
        elif self._mission_confirmed and not self.progress.finished:
            self.mission_lost = True  # e.g. the vehicle restarted mid-mission
        if self.mission is None or not self._mission_ok:
            return
        total = len(self.mission.items)
        self.progress.current = min(self._mission_seq, total)
        if self._mission_seq >= total or self._mission_state == MISSION_STATE_COMPLETE:
            self.progress.current = total
            self.progress.finished = total > 0
        if before is not None and self.progress.current == before + 1:
            # one item on: the one left was reached. Its MISSION_ITEM_REACHED may have been lost
            # on the link, or may still be on its way (MAVSDK hands each message kind to Python
            # on a stream of its own, so MISSION_CURRENT can overtake it)
            self._waypoint_reached(before)

    def _mission_known(self, fields: dict) -> bool:
        """Whether MISSION_CURRENT speaks of the mission we uploaded: a vehicle that reports no
        mission, or a different item count (e.g. it restarted), does not. An autopilot that keeps
        home in the mission leaves it out of ``total`` (MAVLink MISSION_CURRENT.total), so the
        last item's seq equals total there; one that counts it is taken at its word too."""
        if self.mission is None or self._mission_state == MISSION_STATE_NO_MISSION:
            return False
        reported = int(fields.get("total", 0))
        count = len(self.mission.items)
        return reported in (0, UINT16_UNKNOWN, count, count - self.mission.first_seq)

    def _item_reached(self, seq: int) -> None:
        self.progress.reached.append(seq)
        self._waypoint_reached(seq)

    def _waypoint_reached(self, seq: int) -> None:
        if self.mission is not None and seq in self.mission.waypoint_of_seq:
            number = self.mission.waypoint_of_seq[seq]
            if number not in self.progress.waypoints_reached:
                self.progress.waypoints_reached.append(number)

    def _waypoint(self) -> tuple[int, list[int]]:
        """CurrentWaypoint and AssociatedTasks: the waypoint Number of MISSION_CURRENT's seq; once
        the mission is complete, the last waypoint with no tasks (its task legs are flown).
        Until MISSION_CURRENT speaks of a newly uploaded mission, the last answer holds, so a
        replacement in flight shows no gap; a vehicle that reports no mission shows none."""
        m = self.mission
        if m is None or not m.items or self._mission_state == MISSION_STATE_NO_MISSION:
            self._shown = (0, [])
        elif self._mission_seq is not None and self._mission_ok:
            if self._mission_seq >= len(m.items) or self._mission_state == MISSION_STATE_COMPLETE:
                self._shown = (m.waypoint_of_seq[len(m.items) - 1], [])
            else:
                seq = self._mission_seq
                self._shown = (m.waypoint_of_seq.get(seq, 0), list(m.tasks_at(seq)))
        return self._shown

    def _energy_rate(self) -> float:
        """Percent per second lost, from the moments the whole-percent value changed (each is
        when the true energy crossed a whole percent, so the rate has no rounding sawtooth):
        over the changes of the last minute, or between the last two when they are further
        apart (a slow burn). 0 until it has changed."""
        h = self._energy_history
        if len(h) < 2:
            return 0.0
        t1, e1 = h[-1]
        t0, e0 = next(((t, e) for t, e in h if t1 - t <= ENERGY_RATE_WINDOW_MS), h[-2])
        if (t0, e0) == (t1, e1):
            t0, e0 = h[-2]
        return (e0 - e1) / ((t1 - t0) / 1000.0) if t1 > t0 else 0.0

    def _state(self, g: dict) -> cmasi.AirVehicleState:
        self.last_time_ms = int(g.get("time_boot_ms", 0))
        vn, ve, vd = (float(g.get(k, 0)) / 100.0 for k in ("vx", "vy", "vz"))
        a = self._attitude
        roll, pitch, yaw = (float(a.get(k, 0.0)) for k in ("roll", "pitch", "yaw"))
        hdg = int(g.get("hdg", UINT16_UNKNOWN))
        heading = hdg / 100.0 if hdg != UINT16_UNKNOWN else math.degrees(yaw) % 360.0
        if not a:
            yaw = math.radians(heading)
        u, v, w = body_velocity(vn, ve, vd, roll, pitch, yaw)
        groundspeed = math.hypot(vn, ve)
        course = math.degrees(math.atan2(ve, vn)) % 360.0 if groundspeed > 0.1 else heading
        waypoint, tasks = self._waypoint()
        mission = self.mission
        return cmasi.AirVehicleState(
            ID=self.entity_id,
            u=u,
            v=v,
            w=w,
            Heading=heading,
            Pitch=math.degrees(pitch),
            Roll=math.degrees(roll),
            p=math.degrees(float(a.get("rollspeed", 0.0))),
            q=math.degrees(float(a.get("pitchspeed", 0.0))),
            r=math.degrees(float(a.get("yawspeed", 0.0))),
            Course=course,
            Groundspeed=groundspeed,
            Location=cmasi.Location3D(
                Latitude=int(g.get("lat", 0)) / 1e7,
                Longitude=int(g.get("lon", 0)) / 1e7,
                Altitude=int(g.get("alt", 0)) / 1000.0,
                AltitudeType=cmasi.AltitudeType.MSL,
            ),
            EnergyAvailable=self._energy if self._energy is not None else 100.0,
            ActualEnergyRate=self._energy_rate(),
            CurrentWaypoint=waypoint,
            CurrentCommand=mission.command_id if mission is not None else 0,
            Mode=self.mode,
            AssociatedTasks=tasks,
            Time=self.last_time_ms,
            Airspeed=float(self._hud.get("airspeed", groundspeed)),
            VerticalSpeed=-vd,
            # WIND.direction and CMASI WindDirection both name where the wind comes from
            WindSpeed=float(self._wind.get("speed", 0.0)),
            WindDirection=float(self._wind.get("direction", 0.0)) % 360.0,
        )
