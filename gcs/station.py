"""The station: the services' bus joined to the MAVLink fleet, on scenario time.

MissionCommands the services produce are uploaded to their vehicles (the WaypointPlanManager's
segments where the cfg has one for the vehicle, else the AutomationResponse's commands and those
a task service broadcasts in flight), the operating region's zones go up as the fence, and each
telemetry sample comes back onto the bus as an AirVehicleState, which is what makes the tasks go
Active and Completed. Vehicles no request names fly as targets (gcs.targets); the services'
VehicleActionCommands become MAVLink commands (gcs.vehicle_commands).
"""

from __future__ import annotations

import asyncio
import itertools
import sys
import time
from collections.abc import Callable

from gcs.flight_end import FlightEnd
from gcs.flight_health import FleetHealth
from gcs.flight_record import EventLog, VehicleRecord, note_mode
from gcs.flight_record import min_clearance_m as min_clearance_m  # where the tests find it
from gcs.link import Fleet, LinkEvent, link_status
from gcs.mission_uploads import MissionUploads
from gcs.plan_outputs import World
from gcs.plan_record import PlanRecord
from gcs.scenario_vehicles import flyable_ids
from gcs.stream_pacing import pace_streams
from gcs.targets import cruise_commands
from gcs.task_progress import Progress
from gcs.vehicle_commands import VehicleCommands
from gcs.vehicle_pace import VehiclePace
from services.bus import BROADCAST, Bus, Envelope
from services.clock import WallClock
from services.messages import cmasi, uxtask
from services.runner import build
from services.scenario import Scenario

WPM = "WaypointPlanManagerService"
PLAN_BUILDER = "PlanBuilderService"
GCS = "gcs"
GCS_COMMAND_IDS = 1_000_000_001  # the CommandIDs of the missions the gcs makes itself


def _quiet_mavsdk(level: int, message: str, file: str, line: int) -> bool:
    """mavsdk's own log: True swallows a line; its debug, info and warnings are not ours to
    show (the station reports what matters as events)."""
    return level < 3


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
        standing_s: float = 120.0,
        vehicle_ids: list[int] | None = None,
        end: str = "loiter",
        ground_ids: list[int] | None = None,
    ):
        """``standing_s``: scenario seconds a task that never completes by design (Watch,
        Escort…) must stay Active to count as done; ``vehicle_ids``: the vehicles to expect on
        the links (default: the scenario's air, ground and surface vehicles)."""
        self.scenario = scenario
        self.world = World.of(scenario)
        self.clock = WallClock(speedup)
        self.pace = VehiclePace(speedup)  # scenario time never far ahead of the vehicles'
        self.bus = Bus(self.clock, log=log)
        self.record = PlanRecord(self.bus)
        self.run = build(scenario, self.bus)
        self.viz = viz
        self.say = say or (lambda text: print(text, file=sys.stderr))
        ids = flyable_ids(scenario) if vehicle_ids is None else vehicle_ids
        self.vehicles: dict[int, VehicleRecord] = {vid: VehicleRecord(vid) for vid in sorted(ids)}
        self.progress = Progress()
        self.standing_ms = int(standing_s * 1000)
        self._event = EventLog(self.clock.now_ms, self.say, viz)
        self.events = self._event.events  # ▶ flight JSON "Events"
        self.link_events: list[LinkEvent] = []
        self.errors: list[str] = []
        self.warnings: list[str] = []  # what went wrong without stopping the flight
        self.fleet: Fleet | None = None
        self._wpm = {s.vehicle_id for s in self.run.services if getattr(s, "TYPE_NAME", "") == WPM}
        self._samples = 0
        self.uploads = MissionUploads(self)  # MissionCommands to vehicles (gcs.mission_uploads)
        self._pending, self._uploading = self.uploads.pending, self.uploads.uploading
        self.resumed = self.uploads.restarts.resumed  # (vehicle, CommandID, from waypoint)
        self._next_command = itertools.count(GCS_COMMAND_IDS).__next__
        self.commands = VehicleCommands(
            scenario.context.frame, self._link_of, self._queue, self._event, self._next_command
        )
        self.ends = FlightEnd.for_station(self, end, ground_ids)  # take-offs, --end
        publish = lambda m: self.bus.publish(m, sender=GCS)  # noqa: E731
        self.health = FleetHealth(scenario, self._event, publish, self.ends.holds)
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
        elif isinstance(msg, cmasi.MissionCommand):
            self._mission(env)
        elif isinstance(msg, cmasi.VehicleActionCommand):
            if env.sender != GCS and msg.VehicleID in self.vehicles:
                self.commands.handle(msg)
        elif isinstance(msg, cmasi.Task):
            self.progress.tasks[msg.TaskID] = msg
        elif isinstance(msg, uxtask.TaskAssignmentSummary):
            self._assigned(msg)
        elif isinstance(msg, uxtask.UniqueAutomationRequest):
            self._event(f"request {msg.RequestID} validated and sent for planning")
        elif isinstance(msg, uxtask.TaskActive):
            self.progress.active.setdefault(msg.TaskID, now)
            self._event(f"task {msg.TaskID} active on vehicle {msg.EntityID}", vehicle=msg.EntityID)
        elif isinstance(msg, uxtask.TaskComplete):
            self.progress.completed.setdefault(msg.TaskID, now)
            involved = msg.EntitiesInvolved
            self._event(
                f"task {msg.TaskID} complete ({self.progress.done_text()})",
                vehicle=involved[0] if len(involved) == 1 else None,
            )
        elif (
            isinstance(msg, cmasi.ServiceStatus) and msg.StatusType == cmasi.ServiceStatusType.Error
        ):
            for kv in msg.Info:
                self.errors.append(f"{kv.Key}: {kv.Value}".strip())

    def _assigned(self, summary: uxtask.TaskAssignmentSummary) -> None:
        plan = {a.TaskID: a.AssignedVehicle for a in summary.TaskList}
        standing = self.progress.take_plan(plan)
        if standing:
            self._event(
                f"standing tasks {standing} never complete by design: each counts as done once "
                f"Active for {self.standing_ms / 1000:g} s"
            )

    def _mission(self, env: Envelope) -> None:
        """The WPMs' segments go up; so does a MissionCommand a task service broadcasts in
        flight, for a vehicle without a WPM (a WPM re-serves it). The gcs's own commands and
        the plan's (in the AutomationResponse) take their own paths."""
        cmd, sender = env.msg, env.sender
        if sender.startswith(WPM):
            self._queue(cmd)
            return
        vid = cmd.VehicleID
        elsewhere = sender == GCS or sender.startswith(PLAN_BUILDER) or env.to != BROADCAST
        if elsewhere or vid not in self.vehicles or vid in self._wpm:
            return
        if not cmd.WaypointList:
            self._event(f"mission {cmd.CommandID} from {sender}: no waypoints", "WARNING", vid)
            return
        self._event(f"mission {cmd.CommandID} from {sender} for vehicle {vid}", vehicle=vid)
        self._queue(cmd)

    def _plan_ready(self, response: cmasi.AutomationResponse) -> None:
        request = self._request_of(response)
        region = request.OperatingRegion if request is not None else 0
        cmds = [m for m in response.MissionCommandList if m is not None]
        if response.Info:
            self._event(
                "plan failed: " + "; ".join(kv.Value.strip() for kv in response.Info), "WARNING"
            )
        self._event(f"plan ready: missions for vehicles {[m.VehicleID for m in cmds]}")
        if self.viz is not None:
            self.viz.plan(cmds)
        for m in cmds:
            self.uploads.region_of[m.VehicleID] = region
            if m.VehicleID not in self._wpm:
                self._queue(m)

    def _request_of(self, response) -> cmasi.AutomationRequest | None:
        arv = self.run.service("AutomationRequestValidatorService")
        for rec in getattr(arv, "records", []):
            if rec.response is response:
                return rec.request
        return None

    def _queue(self, cmd: cmasi.MissionCommand) -> None:
        self.uploads.queue(cmd)

    # -- the MAVLink side -------------------------------------------------------------------
    def _state(self, state: cmasi.AirVehicleState) -> None:
        self.uploads.restarts.vehicle_time(state)
        self.pace.see(state.Time)
        self.uploads.resume_if_lost(state)
        if state.Time > self.clock.now_ms():
            # scenario time is the vehicles' time: never behind the newest sample
            self.clock.set_now(state.Time)
            self.clock.resync()
        now = self.clock.now_ms()
        rec = self.vehicles.setdefault(state.ID, VehicleRecord(state.ID))
        note_mode(rec, self._link_of(state.ID), self._event)
        loc = state.Location
        rec.track.append((now, loc.Latitude, loc.Longitude, loc.Altitude))
        rec.latency_ms.append(now - state.Time)
        self.progress.see_state(state, now)
        self.bus.publish(state, sender="gcs")
        self.ends.see_state(state)
        self.health.see(state, self._link_of(state.ID), self.progress, now)
        self._samples += 1
        if self.viz is not None:
            self.viz.vehicle_state(now, state)

    def _link(self, event: LinkEvent) -> None:
        self.link_events.append(event)
        if event.kind in ("lost", "recovered"):
            self.bus.publish(link_status(event), sender="gcs")
        level = "WARNING" if event.kind == "lost" else "INFO"
        self._event(
            f"link {event.kind}: vehicle {event.entity_id} (sysid {event.sysid})",
            level,
            event.entity_id,
        )

    def _link_of(self, vid: int):
        return self.fleet.vehicles.get(vid) if self.fleet is not None else None

    def _fly_targets(self) -> None:
        """Start every target on its cruise; the bus hears it, so the services know what the
        target flies (Escort follows the supported entity's mission)."""
        objects = self.scenario.objects()
        frame = self.scenario.context.frame
        for cmd in cruise_commands(objects, self.vehicles, frame, self._next_command):
            vid = cmd.VehicleID
            self._event(f"vehicle {vid} is a target (no request names it): cruising", vehicle=vid)
            self.bus.publish(cmd, sender=GCS)
            if vid not in self._wpm:
                self._queue(cmd)

    # -- running ----------------------------------------------------------------------------
    def finished(self) -> bool:
        """Every request answered, every assigned task complete, and every assigned standing
        task Active for ``standing_s``."""
        answered = self.record.answered(self.run)
        if len(answered) < len(self.world.requests) or self._unanswered():
            return False
        if not self.progress.assigned:
            return bool(answered) and all(not r.MissionCommandList for _, r in answered)
        for task in self.progress.hold(self.clock.now_ms(), self.standing_ms):
            vid = self.progress.assigned.get(task)
            self._event(
                f"standing task {task} Active for {self.standing_ms / 1000:g} s: counted done "
                f"({self.progress.done_text()})",
                vehicle=vid,
            )
        ended = self.ends.finished(self.vehicles, self.progress)
        return ended or self.health.cannot_complete(self.progress)  # crashed: not waited for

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
                self._event(
                    f"telemetry rate for {link.name} not set: {exc}", "WARNING", link.entity_id
                )

    async def fly(
        self,
        urls: list[str],
        timeout_s: float,
        connect_timeout_s: float = 20.0,
        signing_key: bytes | None = None,
        message_timeout_s: float | None = None,
        verify_uploads: bool = False,
        started: float | None = None,
    ) -> bool:
        """Connect (MAVLink 2 signed with ``signing_key`` if given; ``message_timeout_s`` is
        mavsdk's resend timeout, see gcs.link.Fleet; ``verify_uploads``: download each mission
        back and warn of differences), wait for every scenario vehicle, then run
        until done; at most ``timeout_s`` wall seconds in all from ``started`` (a
        time.monotonic(), default now), connecting included: `--timeout` bounds the whole
        flight. True if every assigned task completed."""
        from mavsdk import log_subscribe

        deadline = (time.monotonic() if started is None else started) + timeout_s
        log_subscribe(_quiet_mavsdk)
        self.fleet = Fleet(
            urls,
            entity_ids=list(self.vehicles),
            on_state=self._state,
            on_event=self._link,
            signing_key=signing_key,
            message_timeout_s=message_timeout_s,
            verify_uploads=verify_uploads,
        )
        await self.fleet.start()
        try:
            left = max(0.1, deadline - time.monotonic())
            await self.fleet.wait_for(list(self.vehicles), min(connect_timeout_s, left))
            await self._pace_telemetry()
            self.clock.resync()  # scenario time starts now, as the sims' clocks just did
            self._fly_targets()
            return await self._until_done(deadline, timeout_s)
        finally:
            self.commands.report()
            await self.commands.close()
            await self.ends.close()
            await self.uploads.close()
            await self.fleet.close()

    async def _until_done(self, deadline: float, timeout_s: float) -> bool:
        """Advance the bus until every assigned task is done (True) or the deadline (False)."""
        while not self.finished():
            if time.monotonic() > deadline:
                done = self.progress.done_text()
                self._event(f"timeout after {timeout_s:g} s wall ({done})", "WARNING")
                for bridge in self.fleet.bridges:
                    self._event(f"signing bridge {bridge.url}: {bridge.stats}", "WARNING")
                return False
            self.bus.run_until(self.pace.limit(self.clock.wall_ms()))
            await asyncio.sleep(0.005)
        self.bus.run_until(self.clock.wall_ms())
        if self.health.lost:
            self._event(self.health.end_text(), "ERROR")
            return False
        self._event(f"all assigned tasks complete ({self.progress.done_text()})")
        return True
