"""The station: the services' bus joined to the MAVLink fleet, on scenario time.

MissionCommands the services produce are uploaded to their vehicles (the WaypointPlanManager's
segments where the cfg has one for the vehicle, else the AutomationResponse's commands), the
operating region's zones go up as the fence, and each telemetry sample comes back onto the bus as
an AirVehicleState, which is what makes the tasks go Active and Completed.
"""

from __future__ import annotations

import asyncio
import copy
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from gcs.link import Fleet, LinkError, LinkEvent, UploadReport, link_status
from gcs.mission_items import fence_items
from gcs.plan_outputs import World
from gcs.plan_record import PlanRecord
from gcs.stream_pacing import pace_streams
from services.bus import BROADCAST, Bus, Envelope
from services.clock import WallClock
from services.messages import cmasi, uxtask
from services.runner import build
from services.scenario import Scenario

WPM = "WaypointPlanManagerService"


class _Done:
    """Stands in for a finished upload task."""

    @staticmethod
    def done() -> bool:
        return True


_DONE = _Done()


def _quiet_mavsdk(level: int, message: str, file: str, line: int) -> bool:
    """mavsdk's own log: True swallows a line; its debug, info and warnings are not ours to
    show (the station reports what matters as events)."""
    return level < 3


@dataclass
class VehicleRecord:
    """What the station saw of one vehicle."""

    entity_id: int
    track: list[tuple[int, float, float, float]] = field(default_factory=list)
    uploads: list[UploadReport] = field(default_factory=list)
    latency_ms: list[int] = field(default_factory=list)

    @property
    def items_uploaded(self) -> int:
        return sum(u.items for u in self.uploads)


@dataclass
class Progress:
    """Task progress as the bus reports it."""

    assigned: dict[int, int] = field(default_factory=dict)  # task → vehicle (latest plan)
    plans: list[dict[int, int]] = field(default_factory=list)  # each summary's task → vehicle
    active: dict[int, int] = field(default_factory=dict)  # task → sim ms first active
    completed: dict[int, int] = field(default_factory=dict)  # task → sim ms completed


class Station:
    """Runs a scenario's services against a fleet until every assigned task is complete."""

    def __init__(
        self,
        scenario: Scenario,
        *,
        speedup: float = 1.0,
        log=None,
        viz=None,
        say: Callable[[str], None] | None = None,
    ):
        self.scenario = scenario
        self.world = World.of(scenario)
        self.clock = WallClock(speedup)
        self.bus = Bus(self.clock, log=log)
        self.record = PlanRecord(self.bus)
        self.run = build(scenario, self.bus)
        self.viz = viz
        self.say = say or (lambda text: print(text, file=sys.stderr))
        self.vehicles: dict[int, VehicleRecord] = {
            vid: VehicleRecord(vid) for vid in sorted(self.world.configs)
        }
        self.progress = Progress()
        self.link_events: list[LinkEvent] = []
        self.errors: list[str] = []
        self.warnings: list[str] = []  # what went wrong without stopping the flight
        self.fleet: Fleet | None = None
        self._wpm = {s.vehicle_id for s in self.run.services if getattr(s, "TYPE_NAME", "") == WPM}
        self._region_of: dict[int, int] = {}
        self._fenced: dict[int, int] = {}
        self._pending: dict[int, cmasi.MissionCommand] = {}
        self._uploading: dict[int, asyncio.Task] = {}
        self._samples = 0
        self._flying: dict[int, cmasi.MissionCommand] = {}  # the command each vehicle flies
        self._last_wp: dict[int, int] = {}  # the last CurrentWaypoint each vehicle reported
        self._time_offset: dict[int, int] = {}  # ms added to a restarted vehicle's clock
        self._last_time: dict[int, int] = {}
        self.resumed: list[tuple[int, int, int]] = []  # (vehicle, CommandID, from waypoint)
        self.bus.observers.append(self._see)
        if viz is not None:
            frame = scenario.context.frame
            viz.zones(self.world.keep_in.values(), self.world.keep_out.values(), frame)
            viz.tasks(self.world.tasks.values(), frame)

    # -- the bus side -----------------------------------------------------------------------
    def _see(self, env: Envelope) -> None:
        msg, now = env.msg, self.clock.now_ms()
        if isinstance(msg, cmasi.AutomationResponse) and env.to == BROADCAST:
            self._plan_ready(msg)
        elif isinstance(msg, cmasi.MissionCommand) and env.sender.startswith(WPM):
            self._queue(msg)
        elif isinstance(msg, uxtask.TaskAssignmentSummary):
            self._assigned(msg)
        elif isinstance(msg, uxtask.UniqueAutomationRequest):
            self._event(f"request {msg.RequestID} validated and sent for planning")
        elif isinstance(msg, uxtask.TaskActive):
            self.progress.active.setdefault(msg.TaskID, now)
            self._event(f"task {msg.TaskID} active on vehicle {msg.EntityID}")
        elif isinstance(msg, uxtask.TaskComplete):
            self.progress.completed.setdefault(msg.TaskID, now)
            self._event(f"task {msg.TaskID} complete ({self._done_text()})")
        elif (
            isinstance(msg, cmasi.ServiceStatus) and msg.StatusType == cmasi.ServiceStatusType.Error
        ):
            for kv in msg.Info:
                self.errors.append(f"{kv.Key}: {kv.Value}".strip())

    def _assigned(self, summary: uxtask.TaskAssignmentSummary) -> None:
        """A new plan supersedes the earlier plans of the vehicles it gives tasks to: their
        unfinished tasks there are no longer expected to complete."""
        plan = {a.TaskID: a.AssignedVehicle for a in summary.TaskList}
        self.progress.plans.append(plan)
        vehicles = set(plan.values())
        for task, vid in list(self.progress.assigned.items()):
            if vid in vehicles and task not in self.progress.completed:
                del self.progress.assigned[task]
        self.progress.assigned.update(plan)

    def _plan_ready(self, response: cmasi.AutomationResponse) -> None:
        request = self._request_of(response)
        region = request.OperatingRegion if request is not None else 0
        cmds = [m for m in response.MissionCommandList if m is not None]
        if response.Info:
            self._event(
                "plan failed: " + "; ".join(kv.Value.strip() for kv in response.Info), "WARN"
            )
        self._event(f"plan ready: missions for vehicles {[m.VehicleID for m in cmds]}")
        if self.viz is not None:
            self.viz.plan(cmds)
        for m in cmds:
            self._region_of[m.VehicleID] = region
            if m.VehicleID not in self._wpm:
                self._queue(m)

    def _request_of(self, response) -> cmasi.AutomationRequest | None:
        arv = self.run.service("AutomationRequestValidatorService")
        for rec in getattr(arv, "records", []):
            if rec.response is response:
                return rec.request
        return None

    def _queue(self, cmd: cmasi.MissionCommand) -> None:
        self._pending[cmd.VehicleID] = cmd  # the latest command for a vehicle wins
        task = self._uploading.get(cmd.VehicleID)
        if task is None or task.done():
            self._uploading[cmd.VehicleID] = asyncio.get_running_loop().create_task(
                self._upload(cmd.VehicleID)
            )

    async def _upload(self, vid: int) -> None:
        while vid in self._pending:
            cmd = self._pending.pop(vid)
            region = self._region_of.get(vid, 0)
            fence = None
            if self._fenced.get(vid) != region:
                keep_in, keep_out = self.world.zones_for(region, vid)
                fence = fence_items(keep_in, keep_out, self.scenario.context.frame)
            try:
                report = await self.fleet.fly(cmd, fence or None)
            except (LinkError, ValueError) as exc:
                self.errors.append(str(exc))
                self._event(f"upload to vehicle {vid} failed: {exc}", "ERROR")
                continue
            self._fenced[vid] = region
            self._flying[vid] = cmd
            self.vehicles.setdefault(vid, VehicleRecord(vid)).uploads.append(report)
            what = "replaced" if report.replaced else "uploaded"
            self._event(
                f"mission {cmd.CommandID} {what} on vehicle {vid}: {report.items} items"
                + (f" + {report.fence_items} fence items" if report.fence_items else "")
                + f" in {report.seconds * 1000:.0f} ms"
            )

    # -- the MAVLink side -------------------------------------------------------------------
    def _vehicle_time(self, state: cmasi.AirVehicleState) -> None:
        """A restarted vehicle's clock starts again at 0: keep its states' Time going on from
        where they were (the tasks compare the times of a vehicle's states)."""
        vid = state.ID
        last = self._last_time.get(vid)
        raw = state.Time
        if last is not None and raw + self._time_offset.get(vid, 0) < last - 1000:
            self._time_offset[vid] = last - raw
        state.Time = raw + self._time_offset.get(vid, 0)
        self._last_time[vid] = state.Time

    def _resume_if_lost(self, state: cmasi.AirVehicleState) -> None:
        """A vehicle that reports no mission (or another one) after flying ours lost it, e.g. it
        restarted: upload its MissionCommand again from the last waypoint it was flying to,
        with the fence, and start it."""
        vid = state.ID
        if state.CurrentWaypoint:
            self._last_wp[vid] = state.CurrentWaypoint
        link = self.fleet.vehicles.get(vid) if self.fleet is not None else None
        cmd = self._flying.get(vid)
        if link is None or cmd is None or not link.assembler.mission_lost:
            return
        if vid in self._pending or not self._uploading.get(vid, _DONE).done():
            return
        link.assembler.mission_lost = False
        numbers = {w.Number for w in cmd.WaypointList}
        first = self._last_wp.get(vid, cmd.FirstWaypoint)
        first = first if first in numbers else cmd.FirstWaypoint
        rest = copy.copy(cmd)
        rest.FirstWaypoint = first
        self._fenced.pop(vid, None)  # the fence went with the mission
        self.resumed.append((vid, cmd.CommandID, first))
        self._event(
            f"vehicle {vid} reports no mission (restarted?): resuming mission "
            f"{cmd.CommandID} from waypoint {first}",
            "WARN",
        )
        self._queue(rest)

    def _state(self, state: cmasi.AirVehicleState) -> None:
        self._vehicle_time(state)
        self._resume_if_lost(state)
        if state.Time > self.clock.now_ms():
            # scenario time is the vehicles' time: never behind the newest sample
            self.clock.set_now(state.Time)
            self.clock.resync()
        now = self.clock.now_ms()
        rec = self.vehicles.setdefault(state.ID, VehicleRecord(state.ID))
        loc = state.Location
        rec.track.append((now, loc.Latitude, loc.Longitude, loc.Altitude))
        rec.latency_ms.append(now - state.Time)
        self.bus.publish(state, sender="gcs")
        self._samples += 1
        if self.viz is not None:
            v = self.viz
            v.set_time(now)
            v.position(state.ID, loc.Latitude, loc.Longitude)
            v.scalar(state.ID, "altitude_m", loc.Altitude)
            v.scalar(state.ID, "airspeed_mps", state.Airspeed)
            v.scalar(state.ID, "roll_deg", state.Roll)
            v.scalar(state.ID, "energy_pct", state.EnergyAvailable)
            v.track_point(state.ID, loc.Latitude, loc.Longitude)

    def _link(self, event: LinkEvent) -> None:
        self.link_events.append(event)
        if event.kind in ("lost", "recovered"):
            self.bus.publish(link_status(event), sender="gcs")
        level = "WARN" if event.kind == "lost" else "INFO"
        self._event(f"link {event.kind}: vehicle {event.entity_id} (sysid {event.sysid})", level)

    def _event(self, text: str, level: str = "INFO") -> None:
        t = self.clock.now_ms()
        if self.viz is not None:
            self.viz.set_time(t)
            self.viz.event(text, level)
        self.say(f"[{t / 1000:8.1f} s] {text}")

    # -- running ----------------------------------------------------------------------------
    def _done_text(self) -> str:
        done = len(set(self.progress.completed) & set(self.progress.assigned))
        total = len(self.progress.assigned)
        filled = round(20 * done / total) if total else 0
        return f"[{'#' * filled}{'.' * (20 - filled)}] tasks done {done}/{total}"

    def finished(self) -> bool:
        """Every request answered and every assigned task complete."""
        answered = self.record.answered(self.run)
        if len(answered) < len(self.world.requests) or self._unanswered():
            return False
        if not self.progress.assigned:
            return bool(answered) and all(not r.MissionCommandList for _, r in answered)
        return set(self.progress.assigned) <= set(self.progress.completed)

    def _unanswered(self) -> bool:
        arv = self.run.service("AutomationRequestValidatorService")
        return any(rec.response is None for rec in getattr(arv, "records", []))

    async def _pace_telemetry(self) -> None:
        """At a high speed-up ask every vehicle for its streams at wall rates (gcs.stream_pacing).
        Only an optimisation: a vehicle that does not answer is a warning and flies on at its
        own rates."""
        links = list(self.fleet.vehicles.values())
        speedup = self.clock.speedup
        errors = await asyncio.gather(*(pace_streams(link, speedup) for link in links))
        for link, exc in zip(links, errors, strict=True):
            if exc is not None:
                self.warnings.append(f"telemetry rate for {link.name}: {exc}")
                self._event(f"telemetry rate for {link.name} not set: {exc}", "WARN")

    async def fly(
        self,
        urls: list[str],
        timeout_s: float,
        connect_timeout_s: float = 20.0,
        signing_key: bytes | None = None,
        message_timeout_s: float | None = None,
    ) -> bool:
        """Connect (MAVLink 2 signed with ``signing_key`` if given; ``message_timeout_s`` is
        mavsdk's resend timeout, see gcs.link.Fleet), wait for every scenario vehicle, then run
        until done; at most ``connect_timeout_s + timeout_s`` wall seconds in all. True if every
        assigned task completed."""
        from mavsdk import log_subscribe

        log_subscribe(_quiet_mavsdk)
        self.fleet = Fleet(
            urls,
            entity_ids=list(self.vehicles),
            on_state=self._state,
            on_event=self._link,
            signing_key=signing_key,
            message_timeout_s=message_timeout_s,
        )
        await self.fleet.start()
        try:
            deadline = time.monotonic() + connect_timeout_s + timeout_s
            await self.fleet.wait_for(list(self.vehicles), connect_timeout_s)
            await self._pace_telemetry()
            self.clock.resync()  # scenario time starts now, as the sims' clocks just did
            while not self.finished():
                if time.monotonic() > deadline:
                    self._event(f"timeout after {timeout_s:g} s wall ({self._done_text()})", "WARN")
                    for bridge in self.fleet.bridges:
                        self._event(f"signing bridge {bridge.url}: {bridge.stats}", "WARN")
                    return False
                self.bus.run_until(self.clock.wall_ms())
                await asyncio.sleep(0.005)
            self.bus.run_until(self.clock.wall_ms())
            self._event(f"all assigned tasks complete ({self._done_text()})")
            return True
        finally:
            for task in self._uploading.values():
                task.cancel()
            await asyncio.gather(*self._uploading.values(), return_exceptions=True)
            await self.fleet.close()


def min_clearance_m(track, keep_out: list[cmasi.KeepOutZone], frame) -> float:
    """Least distance from a flown track to any keep-out zone (negative: inside one)."""
    from shapely.geometry import Point

    from services.geometry.zones import boundary_polygon, to_xy

    best = math.inf
    shapes = []
    for z in keep_out:
        b = z.Boundary
        if isinstance(b, cmasi.Circle):
            shapes.append(Point(to_xy(frame, b.CenterPoint)).buffer(b.Radius, quad_segs=32))
        else:
            shapes.append(boundary_polygon(b, frame))
    for _, lat, lon, _ in track:
        n, e = frame.to_ne(lat, lon)
        p = Point(e, n)
        for s in shapes:
            d = -s.exterior.distance(p) if s.contains(p) else s.distance(p)
            best = min(best, d)
    return best
