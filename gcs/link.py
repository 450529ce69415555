"""The gcs's MAVLink links: one in-process mavsdk ground station (sysid 245, compid 190, which
sends the 1 Hz HEARTBEAT) over one or more connection URLs, the vehicles it discovers told apart
by sysid, the map sysid ↔ scenario entity ID, and the watch that reports a vehicle silent for
more than ``lost_after_s`` as lost and picks it up again when it returns.

Everything runs on the caller's asyncio loop: mavsdk's callback thread only queues into it (the
mavsdk.asyncio wrappers do that), so ``on_state`` and ``on_event`` are called on the loop.

Public API:
    Fleet(urls=("udpin://127.0.0.1:14550",), *, entity_ids=(), on_state=None, on_event=None,
          lost_after_s=3.0, signing_key=None, message_timeout_s=None, verify_uploads=False)
                                                 ValueError on a malformed URL / sysid clash
                                                 signing_key (32 bytes): MAVLink 2 signing on
                                                 every link (gcs.signing_bridge; UDP only)
                                                 message_timeout_s: mavsdk's wait before it
                                                 resends a mission item or command (its own
                                                 default 0.5 s; shorter on loopback)
                                                 verify_uploads: download every mission back
                                                 and compare (UploadReport.differences)
        await start() / close(), or ``async with``   LinkError if a URL cannot be opened
        await wait_for(entity_ids=None, timeout_s=10) -> list[VehicleLink]
                                                 LinkError naming the vehicles that never answered
        await fly(MissionCommand, fence: list[MissionItem] | None, timeout_s=10) -> UploadReport
                                                 upload (fence, then mission), arm + start, or
                                                 switch a vehicle in flight to the new list
        vehicle(entity_id) -> VehicleLink, vehicles {entity ID: VehicleLink}, sysid_of(id),
        events [LinkEvent], found_after {entity ID: wall s}
    VehicleLink: .entity_id .sysid .lost .last_state .mission (MissionMap) .progress
        (MissionProgress: current, total, reached seqs, waypoints_reached Numbers, finished)
        .uploads [UploadReport]; await fly(MissionMap, fence), start(), command_long(cmd, *params)
        .assembler.autopilot / .mode_name / .autopilot_name (gcs.autopilot_dialect);
        for_autopilot(MissionMap) -> MissionMap (ArduPilot: home at item 0, plan from 1);
        await download() -> [MissionItem], verify(MissionMap=last) -> [difference lines]
    UploadReport(entity_id, sysid, command_id, items, fence_items, seconds, replaced, dropped)
    LinkEvent(kind "found"|"lost"|"recovered", entity_id, sysid, silent_s)
    link_status(LinkEvent) -> cmasi.ServiceStatus (Warning when lost, else Information)
    check_url(url) -> url, LinkError
Telemetry: gcs.telemetry (one AirVehicleState per GLOBAL_POSITION_INT, Time = its time_boot_ms).
"""

from __future__ import annotations

import asyncio
import ctypes
import re
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

from mavsdk.asyncio import ComponentType, Configuration, Mavsdk

import vehicles
from gcs.mission_items import MissionItem, mission_items
from gcs.signing_bridge import SigningBridge, signing_url_error
from gcs.vehicle_link import LinkError, LinkInterrupted, UploadReport, VehicleLink
from services.messages import cmasi

__all__ = [
    "Fleet",
    "LinkError",
    "LinkEvent",
    "LinkInterrupted",
    "UploadReport",
    "VehicleLink",
    "check_url",
    "link_status",
]

DEFAULT_URL = "udpin://127.0.0.1:14550"
URL_RE = re.compile(r"^(udpin|udpout|tcpin|tcpout)://([A-Za-z0-9.\-]*):(\d{1,5})$")
SERIAL_RE = re.compile(r"^serial://[^:]+(:\d+)?$")
WATCH_PERIOD_S = 0.05
SCAN_PERIOD_S = 0.5


def check_url(url: str) -> str:
    """Return ``url`` if mavsdk can take it (udpin/udpout/tcpin/tcpout://HOST:PORT or
    serial://DEVICE[:BAUD]); raise ValueError naming the URL and the expected forms."""
    m = URL_RE.match(url)
    if m and 1 <= int(m.group(3)) <= 65535:
        if m.group(1) in ("udpout", "tcpout") and not m.group(2):
            raise ValueError(f"MAVLink URL {url!r}: {m.group(1)} needs a host")
        return url
    if SERIAL_RE.match(url):
        return url
    raise ValueError(
        f"bad MAVLink URL {url!r}: expected udpin://HOST:PORT, udpout://HOST:PORT, "
        "tcpin://HOST:PORT, tcpout://HOST:PORT or serial://DEVICE:BAUD"
    )


@dataclass(frozen=True)
class LinkEvent:
    """A vehicle appeared ("found"), fell silent ("lost") or came back ("recovered")."""

    kind: str
    entity_id: int
    sysid: int
    silent_s: float  # wall seconds since its last message (0 for "found")


def link_status(event: LinkEvent) -> cmasi.ServiceStatus:
    """The ServiceStatus the station puts on the bus for a link event: Warning when lost."""
    kind = (
        cmasi.ServiceStatusType.Warning
        if event.kind == "lost"
        else cmasi.ServiceStatusType.Information
    )
    text = {
        "found": "link up",
        "lost": f"link lost: silent for {event.silent_s:.1f} s",
        "recovered": f"link recovered after {event.silent_s:.1f} s",
    }[event.kind]
    return cmasi.ServiceStatus(
        StatusType=kind,
        Info=[
            cmasi.KeyValuePair(Key=f"vehicle {event.entity_id}", Value=text),
            cmasi.KeyValuePair(Key="sysid", Value=str(event.sysid)),
        ],
    )


def _set_message_timeout(mavsdk: Mavsdk, seconds: float) -> None:
    """mavsdk's per-message timeout (Mavsdk::set_timeout_s): the C library has the call, the
    Python binding does not expose it."""
    sync = mavsdk._mavsdk
    fn = sync._lib.mavsdk_set_timeout_s
    fn.argtypes = [ctypes.c_void_p, ctypes.c_double]
    fn.restype = None
    fn(sync._handle, seconds)


class Fleet:
    """Links to several vehicles at once through one mavsdk ground station.

    ``entity_ids`` are the scenario's vehicle IDs; each is expected at its sysid of
    ``vehicles.sysid_map(entity_ids)`` (the ID where it fits in 1..250). A vehicle with any
    other sysid is taken as entity ID = sysid. ``on_state(AirVehicleState)`` runs for every
    position sample of every vehicle; ``on_event(LinkEvent)`` for found / lost / recovered."""

    def __init__(
        self,
        urls: Sequence[str] = (DEFAULT_URL,),
        *,
        entity_ids: Iterable[int] = (),
        on_state: Callable[[cmasi.AirVehicleState], None] | None = None,
        on_event: Callable[[LinkEvent], None] | None = None,
        lost_after_s: float = 3.0,
        signing_key: bytes | None = None,
        message_timeout_s: float | None = None,
        verify_uploads: bool = False,
    ) -> None:
        if not urls:
            raise ValueError("Fleet needs at least one MAVLink URL")
        self.urls = [check_url(u) for u in urls]
        if signing_key is not None:
            for url in self.urls:
                if (error := signing_url_error(url)) is not None:
                    raise ValueError(error)
        if message_timeout_s is not None and not 0.01 <= message_timeout_s <= 60:
            raise ValueError(f"message timeout {message_timeout_s} s is not in 0.01..60 s")
        self.message_timeout_s = message_timeout_s
        self.signing_key = signing_key
        self.bridges: list[SigningBridge] = []
        self.entity_of_sysid = {s: e for e, s in vehicles.sysid_map(entity_ids).items()}
        self.on_state = on_state
        self.on_event = on_event
        self.lost_after_s = lost_after_s
        self.verify_uploads = verify_uploads  # each vehicle downloads its missions back
        self.vehicles: dict[int, VehicleLink] = {}  # by entity ID
        self.events: list[LinkEvent] = []
        self.started_at = 0.0
        self.found_after: dict[int, float] = {}  # entity ID -> wall s from start to discovery
        self._mavsdk: Mavsdk | None = None
        self._tasks: list[asyncio.Task] = []
        self._changed = asyncio.Event()

    async def __aenter__(self) -> Fleet:
        await self.start()
        return self

    async def __aexit__(self, *exc: object) -> None:
        await self.close()

    async def start(self, timeout_s: float = 5.0) -> None:
        """Open the ground station and its connections; discovery and the watch run from now."""
        if self._mavsdk is not None:
            return
        self.started_at = time.monotonic()
        self._changed = asyncio.Event()
        cfg = Configuration.create_with_component_type(ComponentType.GROUND_STATION)
        self._mavsdk = Mavsdk(cfg)
        if self.message_timeout_s is not None:
            _set_message_timeout(self._mavsdk, self.message_timeout_s)
        loop = asyncio.get_running_loop()
        self._tasks.append(loop.create_task(self._discover(), name="gcs-discover"))
        self.bridges = []  # a restart opens new ones; the closed ones keep their counts till then
        try:
            for index, url in enumerate(self.urls):
                await asyncio.wait_for(
                    self._mavsdk.add_any_connection(self._through_bridge(url, index)), timeout_s
                )
                if self.signing_key is not None:
                    self.bridges[-1].start()  # mavsdk holds its port now
        except TimeoutError:
            await self.close()
            raise LinkError(
                f"MAVLink URL {url}: connection not up within {timeout_s:g} s"
            ) from None
        except Exception as e:
            await self.close()
            raise LinkError(f"MAVLink URL {url}: {e}") from e
        self._tasks.append(loop.create_task(self._watch(), name="gcs-watch"))

    def _through_bridge(self, url: str, index: int) -> str:
        if self.signing_key is None:
            return url
        bridge = SigningBridge(url, self.signing_key, link_id=index)
        self.bridges.append(bridge)
        return bridge.open()

    async def close(self) -> None:
        """Stop discovery, the watch and every pump, then the ground station itself."""
        for task in self._tasks:
            task.cancel()
        await asyncio.gather(*self._tasks, return_exceptions=True)
        self._tasks.clear()
        for v in self.vehicles.values():
            await v.close()
        if self._mavsdk is not None:
            self._mavsdk.destroy()
            self._mavsdk = None
        for bridge in self.bridges:
            bridge.close()  # kept, closed, so their counts can still be read

    def sysid_of(self, entity_id: int) -> int:
        """The MAVLink sysid a scenario vehicle is expected at."""
        for sysid, eid in self.entity_of_sysid.items():
            if eid == entity_id:
                return sysid
        return vehicles.sysid_for(entity_id)

    def vehicle(self, entity_id: int) -> VehicleLink:
        """The link of a discovered vehicle; LinkError if it has not been heard."""
        if entity_id not in self.vehicles:
            raise LinkError(
                f"vehicle {entity_id} (sysid {self.sysid_of(entity_id)}) has not been discovered"
            )
        return self.vehicles[entity_id]

    async def wait_for(
        self, entity_ids: Iterable[int] | None = None, timeout_s: float = 10.0
    ) -> list[VehicleLink]:
        """Wait until every given vehicle (default: every scenario vehicle) is discovered and has
        sent a HEARTBEAT; LinkError naming the missing ones after ``timeout_s``."""
        want = list(self.entity_of_sysid.values()) if entity_ids is None else list(entity_ids)
        if not want:
            raise ValueError("wait_for needs the vehicle IDs to wait for")
        deadline = time.monotonic() + timeout_s

        def missing() -> list[int]:
            return [
                e
                for e in want
                if e not in self.vehicles or not self.vehicles[e].assembler.heartbeat_seen
            ]

        while missing():
            left = deadline - time.monotonic()
            if left <= 0:
                names = ", ".join(self._describe_missing(e) for e in missing())
                raise LinkError(
                    f"no answer within {timeout_s:g} s from vehicle {names} "
                    f"on {', '.join(self.urls)}"
                )
            self._changed.clear()
            try:
                await asyncio.wait_for(self._changed.wait(), min(left, 0.05))
            except TimeoutError:
                pass
        return [self.vehicles[e] for e in want]

    def _describe_missing(self, entity_id: int) -> str:
        sysid = self.sysid_of(entity_id)
        dropped = "; ".join(r for b in self.bridges if (r := b.rejections(sysid)))
        if dropped:
            return f"{entity_id} (sysid {sysid}; dropped by MAVLink signing: {dropped})"
        return f"{entity_id} (sysid {sysid})"

    async def fly(
        self,
        command: cmasi.MissionCommand,
        fence: Sequence[MissionItem] | None = None,
        timeout_s: float = 10.0,
    ) -> UploadReport:
        """Translate a MissionCommand (gcs.mission_items), upload it and the fence items to its
        vehicle and make it fly them; a vehicle in flight switches missions without a gap."""
        mission = mission_items(command)
        return await self.vehicle(command.VehicleID).fly(mission, fence, timeout_s)

    # -- discovery and the watch ------------------------------------------------------------

    async def _discover(self) -> None:
        assert self._mavsdk is not None
        async for _ in self._mavsdk.on_new_system():
            await self._scan()

    async def _scan(self) -> None:
        if self._mavsdk is None:
            return
        for system in await self._mavsdk.get_systems():
            sysid = await system.get_system_id()
            eid = self.entity_of_sysid.get(sysid, sysid)
            if eid in self.vehicles or not await system.has_autopilot():
                continue
            link = VehicleLink(system, sysid, eid)
            link.verify_uploads = self.verify_uploads
            self.vehicles[eid] = link
            self.found_after[eid] = time.monotonic() - self.started_at
            link.start_pump(self.on_state, self._recovered)
            self._emit(LinkEvent("found", eid, sysid, 0.0))

    async def _watch(self) -> None:
        last_scan = 0.0
        while True:
            now = time.monotonic()
            if now - last_scan > SCAN_PERIOD_S:
                last_scan = now
                await self._scan()  # a safety net should a new-system callback be missed
            for v in self.vehicles.values():
                silent = now - v.last_heard
                if not v.lost and silent > self.lost_after_s:
                    v.lost = True
                    v.outages += 1
                    self._emit(LinkEvent("lost", v.entity_id, v.sysid, silent))
            await asyncio.sleep(WATCH_PERIOD_S)

    def _recovered(self, v: VehicleLink, silent: float) -> None:
        v.lost = False
        self._emit(LinkEvent("recovered", v.entity_id, v.sysid, silent))

    def _emit(self, event: LinkEvent) -> None:
        self.events.append(event)
        self._changed.set()
        if self.on_event is not None:
            self.on_event(event)
