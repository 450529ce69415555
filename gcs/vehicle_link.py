"""One vehicle seen through mavsdk: its message pump (telemetry → AirVehicleState), and its mission
upload, arm and start in its autopilot's conventions (gcs.autopilot_dialect: ArduPilot gets its
home as item 0), and the download check. The Fleet (gcs.link) discovers vehicles and owns one
VehicleLink each."""

from __future__ import annotations

import asyncio
import json
import logging
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from mavsdk.asyncio.plugins.action import ActionAsync
from mavsdk.asyncio.plugins.mavlink_direct import MavlinkDirectAsync, MavlinkMessage
from mavsdk.asyncio.plugins.mission_raw import MissionRawAsync

from gcs.autopilot_dialect import home_at_zero
from gcs.mavsdk_calls import ATTEMPTS, LinkError, LinkInterrupted, MavsdkCalls
from gcs.mavsdk_items import from_mavsdk, mavsdk_items
from gcs.mission_items import (  # noqa: F401  (route_only: callers find it here)
    MissionItem,
    MissionMap,
    home_item,
    mission_differences,
    route_only,
)
from gcs.telemetry import MissionProgress, TelemetryAssembler
from services.messages import cmasi

log = logging.getLogger(__name__)

MAV_CMD_MISSION_START = 300
MAV_MODE_FLAG_SAFETY_ARMED = 128
MAV_RESULT_ACCEPTED = 0
MODE_WAIT_S = 2.0


@dataclass(frozen=True)
class UploadReport:
    """What one mission upload did, for the operator and the flight JSON."""

    entity_id: int
    sysid: int
    command_id: int
    items: int
    fence_items: int
    seconds: float  # wall time from the first MISSION_COUNT to the vehicle flying it
    replaced: bool  # True: the vehicle was already flying a mission and switched without a stop
    dropped: list[int] = field(default_factory=list)  # MAV_CMDs left out: the vehicle refused them
    differences: list[str] = field(default_factory=list)  # verify_uploads: downloaded back vs sent
    held: str = ""  # the autopilot's own RTL/landing mode the mission was not started over


class VehicleLink(MavsdkCalls):
    """A discovered vehicle: telemetry in, missions and commands out. Built by gcs.link.Fleet."""

    def __init__(self, system, sysid: int, entity_id: int) -> None:
        self.system = system
        self.sysid = sysid
        self.entity_id = entity_id
        self.assembler = TelemetryAssembler(entity_id)
        self.last_heard = time.monotonic()
        self.lost = False
        self.outages = 0  # times gcs.link.Fleet found it silent: a call across one is void
        self.messages = 0
        self.states = 0
        self.last_state: cmasi.AirVehicleState | None = None
        self.uploads: list[UploadReport] = []
        self.retries = 0  # transfers and commands tried again after a transient failure
        self.verify_uploads = False  # download each mission back after its upload (verify())
        self._mission_raw = MissionRawAsync(system)
        self._action = ActionAsync(system)
        self._direct = MavlinkDirectAsync(system)
        self._pump_task: asyncio.Task | None = None
        self._in_flight: dict[asyncio.Future, Callable | None] = {}  # mavsdk call -> its cancel

    @property
    def name(self) -> str:
        return f"vehicle {self.entity_id} (sysid {self.sysid})"

    @property
    def mission(self) -> MissionMap | None:
        return self.assembler.mission

    @property
    def progress(self) -> MissionProgress:
        return self.assembler.progress

    def start_pump(
        self,
        on_state: Callable[[cmasi.AirVehicleState], None] | None,
        on_heard: Callable[[VehicleLink, float], None],
    ) -> None:
        """Start reading this vehicle's messages on the running loop."""
        self._pump_task = asyncio.get_running_loop().create_task(
            self._pump(on_state, on_heard), name=f"gcs-pump-{self.sysid}"
        )

    async def _pump(self, on_state, on_heard) -> None:
        async for msg in self._direct.subscribe_message(""):
            now = time.monotonic()
            gap, self.last_heard = now - self.last_heard, now
            self.messages += 1
            if self.lost:
                on_heard(self, gap)
            try:
                fields = json.loads(msg.fields_json)
            except ValueError:
                continue
            state = self.assembler.feed(msg.message_name, fields, msg.component_id)
            if state is None:
                continue
            self.states += 1
            self.last_state = state
            if on_state is not None:
                try:
                    on_state(state)
                except Exception:  # a faulty consumer must not stop the telemetry
                    log.exception("on_state failed for %s", self.name)

    async def close(self) -> None:
        """Stop the pump, let every mavsdk call still running end, and release the plugins
        (before the Mavsdk instance goes)."""
        if self._pump_task is not None:
            self._pump_task.cancel()
            await asyncio.gather(self._pump_task, return_exceptions=True)
        for call, cancel in list(self._in_flight.items()):
            await self._wind_down(call, cancel)
        if self._in_flight:  # leaking the plugins beats a thread that never returns
            log.warning("%s: %d mavsdk calls still running", self.name, len(self._in_flight))
            return
        for plugin in (self._direct, self._mission_raw, self._action):
            plugin.destroy()

    async def fly(
        self,
        mission: MissionMap,
        fence: Sequence[MissionItem] | None = None,
        timeout_s: float = 10.0,
        respect_autopilot: bool = True,
    ) -> UploadReport:
        """Upload the fence (if given) and the mission, then make the vehicle fly it: arm and
        start when it is not flying a mission yet; a vehicle already in mission mode switches to
        the new list at its first item with no stop in between. A vehicle its autopilot is
        taking home or down (TelemetryAssembler.held_by_autopilot) gets the mission but is not
        started; with ``respect_autopilot`` False (the gcs's own landing mission) it is started
        in every case."""
        if not mission.items:
            raise LinkError(f"{self.name}: MissionCommand {mission.command_id} has no items")
        outages = self.outages
        try:
            return await self._fly(mission, fence, timeout_s, respect_autopilot)
        except LinkError as e:
            if self.outages == outages:
                raise
            raise LinkInterrupted(
                f"{self.name} fell silent during mission {mission.command_id}'s upload: {e}"
            ) from e

    async def _fly(
        self,
        mission: MissionMap,
        fence: Sequence[MissionItem] | None,
        timeout_s: float,
        respect_autopilot: bool,
    ) -> UploadReport:
        held = self.assembler.held_by_autopilot if respect_autopilot else ""
        t0 = time.monotonic()
        if fence:
            items = mavsdk_items(fence)
            await self._retry(
                "fence upload",
                lambda: self._mission_raw.upload_geofence(items),
                timeout_s,
                cancel=self._mission_raw.cancel_mission_upload,
            )
        if home_at_zero(self.assembler.autopilot):  # its home item needs a position
            await self._until(lambda: self.assembler.home_or_position() is not None, timeout_s)
        mission = self.for_autopilot(mission)
        dropped: list[int] = []
        self.assembler.uploading = True
        try:
            try:
                await self._upload(mission, timeout_s)
            except LinkError as e:
                if "UNSUPPORTED" not in str(e):
                    raise
                mission, dropped = route_only(mission)
                if not dropped:
                    raise
                log.warning(
                    "%s refused payload items %s; uploading the route only", self.name, dropped
                )
                await self._upload(mission, timeout_s)
            self.assembler.set_mission(mission)
        finally:
            self.assembler.uploading = False
        replaced = self.assembler.in_mission_mode
        if held:
            pass  # uploaded, so the plan is there once the operator takes over; not started
        elif replaced and respect_autopilot:
            # the first flown item: 1 after ArduPilot's home (its set-current 0 would restart
            # the mission at 1 anyway, AP_Mission::set_current_cmd), 0 on PX4
            first = mission.first_seq
            await self._retry(
                f"set current item {first}",
                lambda: self._mission_raw.set_current_mission_item(first),
                timeout_s,
            )
            if not await self._mission_mode_after(self.assembler.heartbeats, MODE_WAIT_S):
                # its last mission ended (ArduPlane: in RTL) as this one went up: start it
                await self.start(timeout_s)
        else:
            # the gcs's own mission (a landing) is started whatever mode the last HEARTBEAT
            # showed: ArduPlane may have just ended the last one in RTL
            await self.start(timeout_s)
        report = UploadReport(
            entity_id=self.entity_id,
            sysid=self.sysid,
            command_id=mission.command_id,
            items=len(mission.items),
            fence_items=len(fence or ()),
            seconds=time.monotonic() - t0,
            replaced=replaced,
            dropped=dropped,
            held=held,
            differences=await self.verify(mission, timeout_s) if self.verify_uploads else [],
        )
        self.uploads.append(report)
        return report

    def for_autopilot(self, mission: MissionMap) -> MissionMap:
        """The mission as this vehicle's autopilot numbers it: on ArduPilot (HEARTBEAT autopilot)
        home at item 0 (HOME_POSITION if heard, else the vehicle's position), so no plan item
        is overwritten; unchanged elsewhere."""
        if mission.home or not home_at_zero(self.assembler.autopilot):
            return mission
        home = self.assembler.home_or_position()
        if home is None:
            raise LinkError(f"{self.name}: no HOME_POSITION or position heard for its home item")
        return mission.with_home(home_item(*home))

    async def verify(self, mission: MissionMap | None = None, timeout_s: float = 10.0) -> list[str]:
        """Download the vehicle's mission and compare it item by item with ``mission`` (default:
        the last one uploaded); the differences, [] when it holds what was uploaded. ArduPilot's
        item 0 (home) is not compared. A real ArduPilot stores items in its own compact form, so
        params it does not keep may read back otherwise: the caller decides what matters."""
        mission = mission if mission is not None else self.assembler.mission
        if mission is None:
            raise LinkError(f"{self.name}: no mission uploaded to verify")
        return mission_differences(mission, await self.download(timeout_s))

    async def download(self, timeout_s: float = 10.0) -> list[MissionItem]:
        """The mission list the vehicle holds, as it sends it back (MissionRaw download)."""
        items = await self._retry(
            "mission download",
            self._mission_raw.download_mission,
            timeout_s,
            cancel=self._mission_raw.cancel_mission_download,
        )
        return [from_mavsdk(i) for i in items]

    async def _upload(self, mission: MissionMap, timeout_s: float) -> None:
        items = mavsdk_items(mission.items)
        await self._retry(
            f"upload of {len(items)} mission items",
            lambda: self._mission_raw.upload_mission(items),
            timeout_s,
            cancel=self._mission_raw.cancel_mission_upload,
        )

    async def start(self, timeout_s: float = 10.0) -> None:
        """Arm (unless armed) and start the uploaded mission; confirmed by the HEARTBEAT's mode.
        mavsdk's start_mission sends DO_SET_MODE in the autopilot's own encoding; a vehicle
        that is not in mission mode soon after gets MAV_CMD_MISSION_START as well."""
        if not self.assembler.base_mode & MAV_MODE_FLAG_SAFETY_ARMED:
            await self._retry("arm", self._action.arm, timeout_s)
        beats = self.assembler.heartbeats
        await self._retry(
            "start mission",
            self._mission_raw.start_mission,
            timeout_s,
            done=lambda: self.assembler.heartbeats > beats and self.assembler.in_mission_mode,
        )
        if await self._wait_mission_mode(MODE_WAIT_S):
            return
        # param1 = first item (MAVLink MAV_CMD_MISSION_START): after ArduPilot's home, 1
        first = self.mission.first_seq if self.mission is not None else 0
        await self.command_long(MAV_CMD_MISSION_START, first, timeout_s=timeout_s)
        if not await self._wait_mission_mode(MODE_WAIT_S):
            a = self.assembler
            raise LinkError(
                f"{self.name}: accepted the mission start but its HEARTBEAT still shows "
                f"{a.mode_name} (custom_mode {a.custom_mode}, {a.autopilot_name}), "
                "not a mission mode"
            )

    async def _mission_mode_after(self, heartbeats: int, seconds: float) -> bool:
        """Whether the first HEARTBEAT after the ``heartbeats``-th shows a mission mode (True
        if none comes within ``seconds``: nothing says otherwise)."""
        deadline = time.monotonic() + seconds
        while self.assembler.heartbeats <= heartbeats and time.monotonic() < deadline:
            await asyncio.sleep(0.01)
        return self.assembler.heartbeats <= heartbeats or self.assembler.in_mission_mode

    async def _wait_mission_mode(self, seconds: float) -> bool:
        return await self._until(lambda: self.assembler.in_mission_mode, seconds)

    @staticmethod
    async def _until(condition: Callable[[], bool], seconds: float) -> bool:
        """Whether ``condition()`` held within ``seconds`` (the telemetry pump runs meanwhile)."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            if condition():
                return True
            await asyncio.sleep(0.01)
        return condition()

    async def command_long(
        self, command: int, *params: float, timeout_s: float = 10.0, attempts: int = ATTEMPTS
    ) -> None:
        """Send a COMMAND_LONG (params 1..7, missing ones 0) and require MAV_RESULT_ACCEPTED;
        a transient failure is tried again, up to ``attempts`` times in all."""
        p = [float(x) for x in params] + [0.0] * (7 - len(params))
        fields = {"target_system": self.sysid, "target_component": 1, "command": command}
        fields.update({f"param{i + 1}": (0.0 if math.isnan(v) else v) for i, v in enumerate(p)})
        fields["confirmation"] = 0
        msg = MavlinkMessage(
            message_name="COMMAND_LONG",
            target_system_id=self.sysid,
            target_component_id=1,
            fields_json=json.dumps(fields),
        )
        ack = await self._retry(
            f"command {command}", lambda: self._direct.send_command(msg), timeout_s, attempts
        )
        result = json.loads(ack.fields_json or "{}").get("result")
        if result != MAV_RESULT_ACCEPTED:
            raise LinkError(f"{self.name}: command {command} answered MAV_RESULT {result}")
