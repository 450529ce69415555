"""LmcpObjectNetworkZeroMqZyreBridge (reference/lmcp-network.md §5.1–5.2): UxAS nodes that find
each other by ZRE beacons on one interface and whisper each other what they asked for.

Each node advertises, in its ZRE HELLO headers, its EntityID, EntityType and the addresses it
wants (SubscribeToMessage: the cfg's SubscribeToExternalMessage values, then ``eid{E}``). We send
a peer a message of our own entity when its address starts with one the peer advertised: one
WHISPER per peer, holding one sentinel frame of the unchanged envelope. What peers whisper us is
put on our bus unless it is of our own entity or addressed to this bridge.

Departures from OpenUxAS, on purpose: a peer whose EntityID header is missing or not a number is
refused with one line (OpenUxAS's event thread dies on ``stoull``); a whisper holding more than
one frame is counted, not left to confuse the next one; gossip discovery (``GossipEndpoint``) is
refused with a BridgeError, because pyre has no gossip. ``BeaconPort`` (ours, default Zyre's
5670) keeps separate clusters, e.g. concurrent tests, on one host apart.
"""

from __future__ import annotations

import asyncio
import contextlib
import uuid
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import TYPE_CHECKING

from gcs.network.bridge import Bridge, BridgeError, BridgeOptions, register_bridge
from gcs.network.envelope import EnvelopeError, WireMessage, wrap
from gcs.network.sentinel import SentinelReader, frame
from gcs.network.zre_node import (
    ZRE_DISCOVERY_PORT,
    InterfaceAddress,
    ZreEvent,
    ZreInterfaceError,
    ZreNode,
    interface_address,
)
from services.messages import LmcpError, uxnative

if TYPE_CHECKING:
    from gcs.network.node import UxasNode

DEFAULT_DEVICE = "wlan0"  # OpenUxAS's default NetworkDevice
POLL_S = 0.005  # how often the loop takes the node's events (the bus ticks as often)


@dataclass
class ZyrePeer:
    """A UxAS node met by ZRE: its entity and the address prefixes it asked us for."""

    entity_id: int
    entity_type: str
    prefixes: list[str]
    endpoint: str
    whispers_out: int = 0
    whispers_in: int = 0


def subscribe_header(external: list[str], entity_id: int) -> str:
    """The SubscribeToMessage HELLO header: external subscriptions in cfg order, without
    repeats, then our entity cast ``eid{E}``, joined by ';'."""
    entries: list[str] = []
    for value in [*external, f"eid{entity_id}"]:
        if value not in entries:
            entries.append(value)
    return ";".join(entries)


@register_bridge
class LmcpObjectNetworkZeroMqZyreBridge(Bridge):
    """The cfg's Zyre bridge: ``NetworkDevice`` (default wlan0, replaced by
    ``--network-device``), ``ConsiderSelfGenerated`` (default false), SubscribeToMessage,
    SubscribeToExternalMessage; ``BeaconPort`` (our extension, default 5670)."""

    TYPE_NAME = "LmcpObjectNetworkZeroMqZyreBridge"
    GROUP = "ZyreBridge"
    CONSIDER_SELF_GENERATED_DEFAULT = False
    LOCAL_ONLY = True

    def __init__(self, node: UxasNode, element: ET.Element, options: BridgeOptions) -> None:
        super().__init__(node, element, options)
        if element.get("GossipEndpoint") is not None:
            raise BridgeError(
                f"{self.TYPE_NAME}: GossipEndpoint: gossip discovery not supported (pyre has no "
                "gossip); use NetworkDevice beacons"
            )
        if element.get("ZyreEndpoint") is not None:  # OpenUxAS reads it only with gossip too
            node.say(f"{self.name}: ZyreEndpoint ignored without GossipEndpoint, as in OpenUxAS")
        device = (options.network_device or element.get("NetworkDevice") or "").strip()
        self.device = device or DEFAULT_DEVICE
        try:
            self.interface: InterfaceAddress = interface_address(self.device)
        except ZreInterfaceError as exc:
            source = "--network-device" if options.network_device else "NetworkDevice"
            raise BridgeError(f"{self.TYPE_NAME}: {source}: {exc}") from None
        raw_port = element.get("BeaconPort", str(ZRE_DISCOVERY_PORT)).strip()
        if not raw_port.isdigit() or not 0 < int(raw_port) < 65536:
            raise BridgeError(f"{self.TYPE_NAME}: BeaconPort '{raw_port}' is not a UDP port")
        self.beacon_port = int(raw_port)
        self.headers = {
            "EntityID": str(node.entity_id),
            "EntityType": node.entity_type,
            "SubscribeToMessage": subscribe_header(self.external_subscriptions, node.entity_id),
        }
        self.peers: dict[uuid.UUID, ZyrePeer] = {}
        self.stats.update(ignored=0, peers_joined=0, peers_left=0, peers_rejected=0)
        self._zre: ZreNode | None = None
        self._poller: asyncio.Task | None = None

    # -- life cycle -------------------------------------------------------------------------
    async def start(self) -> None:
        """Start the ZRE node on the interface: beacons out, the inbox on its address."""
        zre = ZreNode(str(self.node.entity_id), self.interface, self.beacon_port)
        for key, value in self.headers.items():
            zre.set_header(key, value)
        zre.start()
        self._zre = zre
        if zre.beacon_log.error:
            await self.stop()
            raise BridgeError(f"{self.name}: {zre.beacon_log.error}")
        self.node.say(
            f"{self.name}: ZRE node {self.node.entity_id} on {self.interface.name} "
            f"({zre.endpoint()}), beacons to {self.interface.broadcast}:{self.beacon_port}"
        )
        self._poller = asyncio.get_running_loop().create_task(self._poll())

    async def stop(self) -> None:
        """Leave the ZRE network (peers see us go at once) and end pyre's threads."""
        if self.stopped:
            return
        self.stopped = True
        if self._poller is not None:
            self._poller.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await self._poller
        if self._zre is not None:
            self.stats["beacons_out"] = sum(self._zre.beacon_log.sent.values())
            self.stats["whispers_unsent"] = self._zre.whispers_dropped
            self._zre.stop()

    @property
    def beacon_destinations(self) -> set[tuple[str, int]]:
        """Where our beacons went (host, port): the interface's broadcast address only."""
        return self._zre.beacon_log.destinations() if self._zre is not None else set()

    @property
    def beacon_bound(self) -> tuple[str, int] | None:
        return self._zre.beacon_log.bound if self._zre is not None else None

    @property
    def endpoint(self) -> str:
        return self._zre.endpoint() if self._zre is not None else ""

    async def _poll(self) -> None:
        while not self.stopped:
            for event in self._zre.poll():
                try:
                    self.handle(event)
                except Exception as exc:  # one bad event must not end the bridge's polling
                    self.drop(f"{event.kind} from {event.name}: {type(exc).__name__}: {exc}")
            await asyncio.sleep(POLL_S)

    # -- ZRE events -------------------------------------------------------------------------
    def handle(self, event: ZreEvent) -> None:
        """One node event, in the loop's thread: a peer came, went, or whispered."""
        if event.kind == "ENTER":
            self._enter(event)
        elif event.kind == "EXIT":
            self._exit(event)
        elif event.kind == "WHISPER":
            self._whisper(event)
        # SHOUT, JOIN, LEAVE: we join no groups, as OpenUxAS

    def _enter(self, event: ZreEvent) -> None:
        raw = event.headers.get("EntityID")
        if raw is None or not (raw.isascii() and raw.isdigit()):
            why = "has no EntityID header" if raw is None else f"has EntityID '{raw}', no number"
            self._reject(event, why)
            return
        entity_id = int(raw)
        if entity_id == self.node.entity_id:
            self._reject(event, f"has our own EntityID {entity_id}")
            return
        prefixes = [p for p in event.headers.get("SubscribeToMessage", "").split(";") if p]
        entity_type = event.headers.get("EntityType", "")
        self.peers[event.peer] = ZyrePeer(entity_id, entity_type, prefixes, event.endpoint)
        self.stats["peers_joined"] += 1
        self.node.say(
            f"{self.name}: entity {entity_id} ({entity_type or 'no type'}) joined from "
            f"{event.endpoint}, wants {';'.join(prefixes) or 'nothing'}"
        )
        self._announce(uxnative.EntityJoin(EntityID=entity_id, Label=entity_type))

    def _reject(self, event: ZreEvent, why: str) -> None:
        self.stats["peers_rejected"] += 1
        self.node.say(f"{self.name}: ZRE peer '{event.name}' at {event.endpoint} refused: {why}")

    def _exit(self, event: ZreEvent) -> None:
        peer = self.peers.pop(event.peer, None)
        if peer is None:
            return
        self.stats["peers_left"] += 1
        self.node.say(f"{self.name}: entity {peer.entity_id} left")
        self._announce(uxnative.EntityExit(EntityID=peer.entity_id, Label=peer.entity_type))

    def _announce(self, obj: uxnative.EntityJoin | uxnative.EntityExit) -> None:
        """Broadcast on our bus as this bridge (node.deliver): the other bridges may export
        it, this one never does, as OpenUxAS's self filter keeps it from its sender."""
        wm = wrap(obj, entity_id=self.node.entity_id, service_id=self.network_id)
        self.node.deliver(self, wm)

    def _whisper(self, event: ZreEvent) -> None:
        peer = self.peers.get(event.peer)
        self.stats["frames_in"] += 1
        if peer is not None:
            peer.whispers_in += 1
        if not event.frames:
            self.drop(f"an empty whisper from {event.name}")
            return
        reader = SentinelReader()
        payloads = reader.feed(event.frames[0])
        if not payloads:
            self.drop(f"whisper from {event.name}: {reader.last_error or 'no complete frame'}")
            return
        if len(payloads) > 1 or len(event.frames) > 1:
            self.drop(f"whisper from {event.name}: more than one frame, only the first is taken")
        try:
            wm = WireMessage.decode(payloads[0])
        except EnvelopeError as exc:
            self.drop(f"whisper from {event.name}: {exc}")
            return
        if wm.entity_id == self.node.entity_id or wm.address == self.unicast:
            self.stats["ignored"] += 1
            return
        try:
            self.received(wm)
        except (EnvelopeError, LmcpError) as exc:  # received() drops these itself; belt and braces
            self.drop(f"whisper from {event.name}: {exc}")

    # -- export -----------------------------------------------------------------------------
    def wants(self, head: str, address: str, entity_id: int) -> bool:
        """Our own SubscribeToMessage prefixes, and every address a peer advertised."""
        if self.stopped or address == self.unicast or entity_id != self.node.entity_id:
            return False
        if any(head.startswith(p) for p in self.subscriptions):
            return True
        return any(head.startswith(p) for peer in self.peers.values() for p in peer.prefixes)

    def export(self, wm: WireMessage) -> None:
        """One whisper to each peer that advertised a prefix of the address (none: nothing)."""
        if self._zre is None or self.stopped or wm.entity_id != self.node.entity_id:
            return
        targets = [
            (key, peer)
            for key, peer in self.peers.items()
            if any(wm.address.startswith(p) for p in peer.prefixes)
        ]
        if not targets:
            return
        content = frame(wm.encode())
        for key, peer in targets:
            if self._zre.whisper(key, content):
                self.stats["frames_out"] += 1
                peer.whispers_out += 1
            else:
                self.drop(f"whisper of {wm.descriptor} to entity {peer.entity_id}: queue full")
