"""Ground start and end of flight: the take-off a vehicle on the ground needs before its plan,
and what each vehicle does once its plan is flown (`--end loiter|rtl|land`, gcs fly / connect).

- Take-off: the first mission a vehicle on the ground gets starts with a NAV_TAKEOFF to the
  altitude of the plan's first waypoint, in that waypoint's AltitudeType frame; the MissionMap maps
  it to the first waypoint but with no tasks (TakeoffMission), so no task goes Active early.
  On the ground means: EXTENDED_SYS_STATE.landed_state ON_GROUND (or TAKEOFF: still rolling) once
  the vehicle has sent one; before that, what the scenario says (gcs.scenario_vehicles).
- loiter (default): the plan's own end, e.g. WaypointPlanManager's end-of-mission loiter.
- rtl: MAV_CMD_NAV_RETURN_TO_LAUNCH once the vehicle's plan is finished.
- land: a landing mission to the launch point, uploaded and started; the flight ends once every
  vehicle is on the ground and disarmed.

A vehicle's plan is finished when every task it was assigned is complete (or held, for standing
tasks), or when every assigned task of the flight is: not "its mission is complete", because
a WaypointPlanManager mission ends in an unlimited loiter that never completes, and a vehicle
flies on past its last task to the end of its route. A vehicle whose end has begun gets no more
plan uploads (a WPM would otherwise serve it the next segment over its landing).
"""

from __future__ import annotations

import asyncio
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass

from gcs.mission_items import (
    FRAME_FOR_ALTITUDE,
    MissionItem,
    MissionMap,
    flight_order,
    mission_items,
)
from gcs.scenario_vehicles import ground_start_ids, launch_points
from services.geometry.frame import LocalFrame
from services.messages import cmasi

END_POLICIES = ("loiter", "rtl", "land")
# MAVLink MAV_LANDED_STATE (EXTENDED_SYS_STATE.landed_state); 0 = undefined / never heard.
LANDED_UNDEFINED, ON_GROUND, IN_AIR, TAKEOFF, LANDING = 0, 1, 2, 3, 4
LANDED_WORDS = ("", "on the ground", "airborne", "taking off", "landing")  # by landed_state
MAV_CMD_NAV_WAYPOINT, MAV_CMD_NAV_LAND, MAV_CMD_NAV_TAKEOFF = 16, 21, 22
MAV_CMD_NAV_RETURN_TO_LAUNCH, MAV_CMD_DO_LAND_START = 20, 189
MAV_FRAME_GLOBAL_INT, MAV_AUTOPILOT_PX4, MAV_MODE_FLAG_SAFETY_ARMED = 5, 12, 128
# ArduPlane NAV_TAKEOFF param1 is the minimum climb pitch (ardupilot.org/plane/docs/
# common-mavlink-mission-command-messages-mav_cmd.html#mav-cmd-nav-takeoff); PX4 ignores it for a
# fixed wing (FW_TKO_PITCH_MIN) and takes off toward the item's lat/lon, the climb-out direction
# (docs.px4.io/main/en/flight_modes_fw/mission.html, "Mission Takeoff").
TAKEOFF_PITCH_DEG = 12.0
CLIMB_OUT_M = 1000.0  # the take-off item's point: this far ahead on the launch heading
# The final approach: a waypoint this far behind the launch point on the launch heading, this high
# above it (a 3.8 degree glide, what sim.takeoff_landing is tested on), then NAV_LAND at the
# launch point, so the aircraft lands in its take-off direction. ArduPlane's own AUTOLAND mode does
# the same with AUTOLAND_WP_DIST / AUTOLAND_WP_ALT behind home opposite the take-off direction.
APPROACH_DISTANCE_M = 1500.0
APPROACH_HEIGHT_M = 100.0
STOPPED_MPS = 1.0  # a disarmed aircraft slower than this is standing on the ground


@dataclass(frozen=True)
class Launch:
    """Where a vehicle took off (or would have): its landing point and runway heading."""

    lat: float
    lon: float
    alt_m: float  # MSL, on the ground
    heading_deg: float

    def point(self, ahead_m: float, height_m: float = 0.0) -> tuple[float, float, float]:
        """(lat, lon, alt MSL) ``ahead_m`` along the heading (negative: behind), ``height_m`` up."""
        h = math.radians(self.heading_deg)
        lat, lon = LocalFrame(self.lat, self.lon).to_latlon(
            ahead_m * math.cos(h), ahead_m * math.sin(h)
        )
        return lat, lon, self.alt_m + height_m


def check_policy(policy: str) -> str:
    """The policy itself, or ValueError with a one-line message."""
    if policy not in END_POLICIES:
        raise ValueError(f"--end {policy!r} is not one of {', '.join(END_POLICIES)}")
    return policy


def _e7(deg: float) -> int:
    return int(round(deg * 1e7))


def takeoff_item(first: cmasi.Waypoint, launch: Launch, autopilot: int) -> MissionItem:
    """NAV_TAKEOFF to the first waypoint's altitude in its frame (relative to home for AGL, MSL
    for MSL: FRAME_FOR_ALTITUDE as the waypoints use), toward a point ahead on the runway."""
    lat, lon, _ = launch.point(CLIMB_OUT_M)
    px4 = autopilot == MAV_AUTOPILOT_PX4
    return MissionItem(
        0,
        MAV_CMD_NAV_TAKEOFF,
        FRAME_FOR_ALTITUDE[first.AltitudeType],
        param1=math.nan if px4 else TAKEOFF_PITCH_DEG,
        param4=math.nan,  # yaw: keep the runway heading
        x=_e7(lat),
        y=_e7(lon),
        z=first.Altitude,
    )


@dataclass
class TakeoffMission(MissionMap):
    """A mission that starts with a take-off: the take-off item shows the first waypoint as the
    CurrentWaypoint but no AssociatedTasks, so no task goes Active on the runway even where the
    first waypoint is already a task leg (a point search's route is). Found by its command, so
    it holds wherever the take-off ends up (seq 1 after ArduPilot's home)."""

    def tasks_at(self, seq: int) -> list[int]:
        if 0 <= seq < len(self.items) and self.items[seq].command == MAV_CMD_NAV_TAKEOFF:
            return []
        return super().tasks_at(seq)


def with_takeoff(mission: MissionMap, cmd: cmasi.MissionCommand, item: MissionItem) -> MissionMap:
    """The mission with ``item`` at seq 0 and every other item one later; the take-off maps to
    the first waypoint flown, with no tasks (TakeoffMission)."""
    order = flight_order(cmd)
    first = order[0].Number if order else mission.waypoint_of_seq.get(0, 0)
    out = TakeoffMission(mission.vehicle_id, mission.command_id)
    out.tasks_of_waypoint = dict(mission.tasks_of_waypoint)
    out.untranslated = list(mission.untranslated)
    for seq, it in enumerate([item, *mission.items]):
        it.seq, it.current = seq, int(seq == 0)
        out.items.append(it)
        out.waypoint_of_seq[seq] = first if seq == 0 else mission.waypoint_of_seq[seq - 1]
    return out


def landing_mission(vehicle_id: int, command_id: int, launch: Launch, autopilot: int) -> MissionMap:
    """DO_LAND_START, the approach waypoint behind the launch point, NAV_LAND at it; in MSL
    (MAV_FRAME_GLOBAL_INT), so it does not matter where home is.

    ArduPlane: DO_LAND_START marks the landing sequence (ardupilot.org/plane/docs/
    common-do-land-start.html), NAV_LAND at the touchdown point, param1 0 = default abort
    altitude (ardupilot.org/plane/docs/automatic-landing.html); its home at seq 0 is prepended
    where the upload knows the autopilot (gcs.vehicle_link). PX4: the same sequence; NAV_LAND's
    approach is the leg from the previous waypoint (docs.px4.io/main/en/flight_modes_fw/
    mission.html, "Mission Landing"), param4 yaw NaN = the current heading mode. No task is on
    any of it: every seq maps to waypoint 0."""
    a_lat, a_lon, a_alt = launch.point(-APPROACH_DISTANCE_M, APPROACH_HEIGHT_M)
    yaw = math.nan if autopilot == MAV_AUTOPILOT_PX4 else 0.0
    items = [
        MissionItem(
            0, MAV_CMD_DO_LAND_START, MAV_FRAME_GLOBAL_INT, x=_e7(launch.lat), y=_e7(launch.lon)
        ),
        MissionItem(
            0,
            MAV_CMD_NAV_WAYPOINT,
            MAV_FRAME_GLOBAL_INT,
            param4=math.nan,
            x=_e7(a_lat),
            y=_e7(a_lon),
            z=a_alt,
        ),
        MissionItem(
            0,
            MAV_CMD_NAV_LAND,
            MAV_FRAME_GLOBAL_INT,
            param4=yaw,
            x=_e7(launch.lat),
            y=_e7(launch.lon),
            z=launch.alt_m,
        ),
    ]
    out = MissionMap(vehicle_id, command_id)
    for seq, it in enumerate(items):
        it.seq, it.current = seq, int(seq == 0)
        out.items.append(it)
        out.waypoint_of_seq[seq] = 0
    return out


def needs_takeoff(landed_state: int, scenario_on_ground: bool, uploads: int) -> bool:
    """Whether the next upload must start with a take-off: the vehicle says it is on the ground
    (or still rolling), or it has said nothing yet and the scenario starts it on the ground and
    this is its first mission."""
    if landed_state != LANDED_UNDEFINED:
        return landed_state in (ON_GROUND, TAKEOFF)
    return scenario_on_ground and uploads == 0


def plan_finished(vid: int, assigned: dict[int, int], done: Callable[[int], bool]) -> bool:
    """Every task assigned to ``vid`` done, or (a vehicle with none) every task of the flight."""
    mine = [t for t, v in assigned.items() if v == vid]
    if mine:
        return all(done(t) for t in mine)
    return bool(assigned) and all(done(t) for t in assigned)


def on_ground_disarmed(landed_state: int, base_mode: int, groundspeed: float) -> bool:
    """Landed and disarmed: not armed, and ON_GROUND where the vehicle says (else standing)."""
    if base_mode & MAV_MODE_FLAG_SAFETY_ARMED:
        return False
    if landed_state != LANDED_UNDEFINED:
        return landed_state == ON_GROUND
    return groundspeed < STOPPED_MPS


def _landed_state(link) -> int:
    """The link's last EXTENDED_SYS_STATE.landed_state (LANDED_UNDEFINED if none, or no link)."""
    return int(getattr(getattr(link, "assembler", None), "landed_state", LANDED_UNDEFINED))


class FlightEnd:
    """The station's take-offs and ends of flight. The station calls ``fly`` for each upload,
    ``holds`` before queueing one, ``see_state`` for each telemetry sample and ``finished`` from
    its own ``finished``."""

    def __init__(
        self,
        policy: str,
        *,
        ground_ids: Iterable[int],
        launches: dict[int, Launch],
        link_of: Callable,
        event: Callable,
        next_command: Callable[[], int],
        uploading: dict[int, asyncio.Task],
        pending: dict,
    ) -> None:
        """``launches``: each vehicle's scenario start (the landing point of a vehicle that never
        reported itself on the ground); ``uploading`` / ``pending``: the station's own."""
        self.policy = check_policy(policy)
        self.ground_ids = set(ground_ids)
        self.launch = dict(launches)
        self._link_of, self._event, self._next_command = link_of, event, next_command
        self._uploading, self._pending = uploading, pending
        self._uploads: dict[int, int] = {}
        self._ground_launch: set[int] = set()  # launch taken from the vehicle on the ground
        self._ending: dict[int, asyncio.Task] = {}
        self._ended: set[int] = set()  # the end action was sent (rtl) or the landing started
        self._landed: set[int] = set()
        self._airborne: set[int] = set()
        self._landed_state: dict[int, int] = {}
        self.home_is_launch = False  # True: a HOME_POSITION heard is the launch point

    @classmethod
    def for_station(cls, station, policy: str, ground_ids: Iterable[int] | None) -> FlightEnd:
        """The FlightEnd of a gcs.station.Station: its links, events, command ids and uploads.
        ``ground_ids`` None: external vehicles (`gcs connect`): the scenario's ground rule, and a
        vehicle's HOME_POSITION (where a real autopilot armed) is its launch point."""
        end = cls(
            policy,
            ground_ids=ground_start_ids(station.scenario) if ground_ids is None else ground_ids,
            launches={v: Launch(*p) for v, p in launch_points(station.scenario).items()},
            link_of=station._link_of,
            event=station._event,
            next_command=station._next_command,
            uploading=station._uploading,
            pending=station._pending,
        )
        end.home_is_launch = ground_ids is None
        return end

    # -- uploads ----------------------------------------------------------------------------
    def holds(self, vid: int) -> bool:
        """True once the vehicle's end has begun: its plan uploads stop."""
        return vid in self._ending

    async def fly(self, fleet, cmd: cmasi.MissionCommand, fence):
        """Fleet.fly, with the take-off first for a vehicle on the ground (then the mission is
        translated here and goes to the vehicle's link, as Fleet.fly does it)."""
        vid = cmd.VehicleID
        link = self._link_of(vid)
        order = flight_order(cmd)
        landed = _landed_state(link)
        uploads = self._uploads.get(vid, 0)
        if link is None or not order or not needs_takeoff(landed, vid in self.ground_ids, uploads):
            report = await fleet.fly(cmd, fence)
        else:
            launch = self._launch_here(vid, link)
            item = takeoff_item(order[0], launch, link.assembler.autopilot)
            mission = with_takeoff(mission_items(cmd), cmd, item)
            report = await link.fly(mission, fence)
            self._event(
                f"vehicle {vid}: take-off to {order[0].Altitude:g} m "
                f"({order[0].AltitudeType.name}) before mission {cmd.CommandID}",
                vehicle=vid,
            )
        self._uploads[vid] = uploads + 1
        return report

    def _launch_here(self, vid: int, link) -> Launch:
        """The vehicle's own position and heading while on the ground, else its scenario start."""
        s = link.last_state
        if s is not None and vid not in self._ground_launch:
            loc = s.Location
            self.launch[vid] = Launch(loc.Latitude, loc.Longitude, loc.Altitude, s.Heading)
            self._ground_launch.add(vid)
        return self.launch.get(vid) or Launch(0.0, 0.0, 0.0, 0.0)

    def _landing_point(self, vid: int, link) -> Launch:
        """Where the vehicle took off if the gcs saw it on the ground; else its HOME_POSITION
        (external vehicles); else its scenario start."""
        scenario = self.launch.get(vid) or Launch(0.0, 0.0, 0.0, 0.0)
        home = getattr(link.assembler, "home", None)
        if vid in self._ground_launch or not self.home_is_launch or not home:
            return scenario
        lat, lon = home.get("latitude", 0) / 1e7, home.get("longitude", 0) / 1e7
        return Launch(lat, lon, home.get("altitude", 0) / 1e3, scenario.heading_deg)

    # -- telemetry --------------------------------------------------------------------------
    def see_state(self, state: cmasi.AirVehicleState) -> None:
        """Follow each vehicle's landed state: events on changes, and the landing's end."""
        vid = state.ID
        link = self._link_of(vid)
        if link is None:
            return
        now = _landed_state(link)
        before = self._landed_state.get(vid, LANDED_UNDEFINED)
        self._landed_state[vid] = now
        if now in (IN_AIR, LANDING) or (now == LANDED_UNDEFINED and state.Airspeed > 5.0):
            self._airborne.add(vid)
        if now != before and before != LANDED_UNDEFINED:
            if 0 < now < len(LANDED_WORDS):
                self._event(f"vehicle {vid}: {LANDED_WORDS[now]}", vehicle=vid)
        if (
            vid in self._ended
            and vid not in self._landed
            and self.policy == "land"
            and on_ground_disarmed(now, link.assembler.base_mode, state.Groundspeed)
        ):
            self._landed.add(vid)
            self._event(f"vehicle {vid}: landed and disarmed", vehicle=vid)

    def landed(self, vid: int) -> bool:
        """True once the vehicle landed (its end) and disarmed."""
        return vid in self._landed

    # -- the end ----------------------------------------------------------------------------
    def finished(self, vehicles: Iterable[int], progress) -> bool:
        """Start each vehicle's end once its plan is finished (``progress``: the station's
        gcs.task_progress.Progress); the flight is finished when every task is done (loiter),
        and every end command went out (rtl) or every vehicle is down and disarmed (land)."""
        all_done = progress.all_done()
        if self.policy == "loiter":
            return all_done
        ids = list(vehicles)
        for vid in ids:
            if vid not in self._ending and plan_finished(vid, progress.assigned, progress.done):
                self._ending[vid] = asyncio.get_running_loop().create_task(self._end(vid))
        if not all_done:
            return False
        if not all(vid in self._ending and self._ending[vid].done() for vid in ids):
            return False
        return self.policy == "rtl" or all(
            vid in self._landed or vid not in self._ended for vid in ids
        )

    async def _end(self, vid: int) -> None:
        link = self._link_of(vid)
        if link is None:
            return
        self._pending.pop(vid, None)
        busy = self._uploading.get(vid)
        if busy is not None and not busy.done():
            await asyncio.gather(busy, return_exceptions=True)
        if vid not in self._airborne:
            self._event(f"vehicle {vid}: plan flown, still on the ground", vehicle=vid)
            return
        try:
            if self.policy == "rtl":
                await link.command_long(MAV_CMD_NAV_RETURN_TO_LAUNCH)
                self._ended.add(vid)
                self._event(f"vehicle {vid}: plan flown, returning to launch", vehicle=vid)
            else:
                launch = self._landing_point(vid, link)
                mission = landing_mission(
                    vid, self._next_command(), launch, link.assembler.autopilot
                )
                self._ended.add(vid)
                report = await link.fly(mission, respect_autopilot=False)
                left_out = f", refused {report.dropped}" if report.dropped else ""
                self._event(
                    f"vehicle {vid}: plan flown, landing at the launch point "
                    f"{launch.lat:.6f}, {launch.lon:.6f} (heading {launch.heading_deg:.0f}; "
                    f"{report.items} items{left_out})",
                    vehicle=vid,
                )
        except Exception as exc:  # a refusal is reported, never raised into the station
            self._ended.discard(vid)
            self._event(f"vehicle {vid}: --end {self.policy} failed: {exc}", "ERROR", vid)

    async def close(self) -> None:
        """Cancel the ends still running (the flight timed out)."""
        for task in self._ending.values():
            task.cancel()
        await asyncio.gather(*self._ending.values(), return_exceptions=True)

    def json_of(self, vid: int) -> dict:
        """The additive flight JSON keys of one vehicle."""
        return {"End": self.policy, "Landed": self.landed(vid)}
