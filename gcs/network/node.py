"""One UxAS entity on the network: our in-process Bus seen through OpenUxAS addresses and
network ids, and the cfg ``<Bridge>``s that carry it to other UxAS nodes, AMASE and viewers.

OpenUxAS names every service and bridge by a network id (10 upward, in construction order) and
addresses messages as strings: a type name for a broadcast, ``eid{E}.sid{N}`` for one service, a
group name for a mailbox (reference/lmcp-network.md §2.3). The node maps our Bus's envelopes to
those addresses on the way out and back again on the way in. It watches every message put on the
bus (``bus.observers`` run synchronously inside publish/send), so a message is offered to the
bridges in bus order, and an imported one is recognised by identity and exported unchanged,
never back through the bridge it came in by.
"""

from __future__ import annotations

import asyncio
import re
from collections import OrderedDict
from collections.abc import Callable
from typing import TYPE_CHECKING

from gcs.network.bridge import KILL_SERVICE
from gcs.network.envelope import WireMessage
from services.bus import BROADCAST, Bus, Envelope
from services.messages import LmcpError, LmcpObject, uxnative
from services.messages.lmcp_binary import to_binary
from services.messages.registry import STRUCTS

if TYPE_CHECKING:
    from gcs.network.bridge import Bridge

FIRST_NETWORK_ID = 10  # ids below are OpenUxAS's own (the hub is 1)
ORIGINS_KEPT = 4096  # imported messages remembered for return-to-sender replies
_UNICAST = re.compile(r"eid(\d+)\.sid(\d+)")


def head(wm: WireMessage) -> str:
    """The start of a message's wire string, ``address$contentType|descriptor|group|E|S$``:
    what a prefix subscription is matched against."""
    return (
        f"{wm.address}${wm.content_type}|{wm.descriptor}|{wm.group}|{wm.entity_id}|{wm.service_id}$"
    )


class UxasNode:
    """One UxAS entity: our in-process Bus seen through OpenUxAS addresses and network ids."""

    def __init__(self, bus: Bus, entity_id: int, entity_type: str, say: Callable[[str], None]):
        self.bus = bus
        self.entity_id = int(entity_id)
        self.entity_type = entity_type
        self.say = say
        self.bridges: list[Bridge] = []
        self.on_export: Callable[[Bridge, WireMessage, LmcpObject], None] | None = None
        self._ids: dict[str, int] = {}
        self._next_id = FIRST_NETWORK_ID
        self._importing: tuple[Bridge, WireMessage, LmcpObject] | None = None
        self._origins: OrderedDict[int, tuple[LmcpObject, WireMessage]] = OrderedDict()
        self._stopping: set[asyncio.Task] = set()
        self._sync_services()
        bus.observers.append(self._observe)

    # -- names and ids ----------------------------------------------------------------------
    def _sync_services(self) -> None:
        """Services get their ids in the order they joined the bus."""
        for name in self.bus.services:
            if name not in self._ids:
                self._ids[name] = self._next_id
                self._next_id += 1

    def reserve(self, type_name: str) -> tuple[str, int]:
        """A unique name and the next network id for a bridge being built."""
        self._sync_services()
        name, n = type_name, 1
        while name in self._ids or name in self.bus.services:
            n += 1
            name = f"{type_name}#{n}"
        self._ids[name] = self._next_id
        self._next_id += 1
        return name, self._ids[name]

    def add_bridge(self, bridge: Bridge) -> None:
        """Offer the bus's messages to this bridge from now on."""
        if bridge not in self.bridges:
            self.bridges.append(bridge)

    def network_id(self, name: str) -> int:
        """Service or bridge name -> its network id; 0 for anything else (e.g. "gcs")."""
        if name not in self._ids and name in self.bus.services:
            self._sync_services()
        return self._ids.get(name, 0)

    def unicast(self, network_id: int) -> str:
        return f"eid{self.entity_id}.sid{network_id}"

    def _owner(self, network_id: int) -> str | None:
        return next((n for n, i in self._ids.items() if i == network_id), None)

    def _bridge_named(self, name: str) -> Bridge | None:
        return next((b for b in self.bridges if b.name == name), None)

    # -- import -----------------------------------------------------------------------------
    def deliver(self, bridge: Bridge, wm: WireMessage) -> None:
        """Put a message a bridge imported on the bus: a type name or ``eid{E}.sidall`` is a
        broadcast, one of our services' unicasts goes to that service, anything else is sent
        to that address (a group of that name, or nobody; the other bridges still see it).
        Raises EnvelopeError / LmcpError if the payload is no LMCP object."""
        obj = wm.object()
        target = self._bus_target(wm.address)
        self._origins[id(obj)] = (obj, wm)
        while len(self._origins) > ORIGINS_KEPT:
            self._origins.popitem(last=False)
        self._importing = (bridge, wm, obj)
        try:
            if target is None:
                self.bus.publish(obj, sender=bridge.name)
            else:
                self.bus.send(obj, to=target, sender=bridge.name)
        finally:
            self._importing = None

    def _bus_target(self, address: str) -> str | None:
        """None for a broadcast, else the bus address (a service name, or the address itself)."""
        if address in STRUCTS or address == f"eid{self.entity_id}.sidall":
            return None
        m = _UNICAST.fullmatch(address)
        if m and int(m.group(1)) == self.entity_id:
            owner = self._owner(int(m.group(2)))
            if owner is not None and owner in self.bus.services:
                return owner
        return address

    # -- export -----------------------------------------------------------------------------
    def _observe(self, env: Envelope) -> None:
        imported = self._importing
        if imported is not None and env.msg is imported[2]:
            bridge, wm, obj = imported
            if isinstance(obj, uxnative.KillService):
                self._kill(wm.address, obj)
                return
            self._offer(wm, obj, exclude=bridge)
            return
        msg = env.msg
        address = self._address(env)
        if isinstance(msg, uxnative.KillService):
            self._kill(address, msg)
            return
        if not self.bridges:
            return
        service = self.bus.services.get(env.sender)
        group = service.config.get("MessageGroup", "") if service is not None else ""
        local = WireMessage(
            address, msg.LMCP_FULL_NAME, group, self.entity_id, self.network_id(env.sender), b""
        )
        self._offer(local, msg, exclude=None, pack=True)

    def _address(self, env: Envelope) -> str:
        """Our envelope's OpenUxAS address (§2.3)."""
        if env.to == BROADCAST:
            return env.msg.LMCP_FULL_NAME
        if env.to in self.bus.services:
            return self.unicast(self.network_id(env.to))
        bridge = self._bridge_named(env.to)
        if bridge is not None:  # return-to-sender of an imported message: back to its source
            origin = self._origin_of(env.sender, bridge)
            if origin is not None:
                return f"eid{origin.entity_id}.sid{origin.service_id}"
            return bridge.unicast
        return env.to

    def _origin_of(self, sender: str, bridge: Bridge) -> WireMessage | None:
        """The imported message the replying service is handling, if it came by ``bridge``."""
        service = self.bus.services.get(sender)
        handling = getattr(service, "envelope", None)
        if handling is None or handling.sender != bridge.name:
            return None
        kept = self._origins.get(id(handling.msg))
        return kept[1] if kept is not None and kept[0] is handling.msg else None

    def _offer(
        self, wm: WireMessage, obj: LmcpObject, *, exclude: Bridge | None, pack: bool = False
    ) -> None:
        """Export to every bridge that wants it; a local message is packed once, if at all."""
        start = head(wm)
        takers = [
            b for b in self.bridges if b is not exclude and b.wants(start, wm.address, wm.entity_id)
        ]
        if not takers:
            return
        if pack:
            try:
                wm = WireMessage(
                    wm.address, wm.descriptor, wm.group, wm.entity_id, wm.service_id,
                    to_binary(obj),
                )  # fmt: skip
            except LmcpError as exc:
                for b in takers:
                    b.drop(f"{wm.descriptor} cannot be packed: {exc}")
                return
        for b in takers:
            try:
                b.export(wm)
            except Exception as exc:  # a bridge fault must not land on the publishing service
                b.drop(f"export of {wm.descriptor} failed: {type(exc).__name__}: {exc}")
                continue
            if self.on_export is not None:
                self.on_export(b, wm, obj)

    # -- KillService --------------------------------------------------------------------------
    def _kill(self, address: str, msg: uxnative.KillService) -> None:
        """KillService{ServiceID} reaches the service or bridge of that id if addressed as a
        broadcast, to all of our services, or to its own unicast: that one stops."""
        target = self._owner(int(msg.ServiceID))
        if target is None:
            return
        sid = int(msg.ServiceID)
        if address not in (KILL_SERVICE, f"eid{self.entity_id}.sidall", self.unicast(sid)):
            return
        bridge = self._bridge_named(target)
        if bridge is not None:
            self.say(f"KillService: bridge {bridge.name} (sid {sid}) stops")
            self.stop_bridge(bridge)
            return
        service = self.bus.services.get(target)
        if service is not None:
            self.say(f"KillService: service {target} (sid {sid}) removed")
            self.bus.remove(service)

    def stop_bridge(self, bridge: Bridge) -> None:
        """Take a bridge off the node at once and stop it (in the running loop, if any)."""
        if bridge in self.bridges:
            self.bridges.remove(bridge)
        try:
            loop = asyncio.get_running_loop()
        except RuntimeError:
            asyncio.run(bridge.stop())
            return
        task = loop.create_task(bridge.stop())
        self._stopping.add(task)
        task.add_done_callback(self._stopping.discard)

    async def stop(self) -> None:
        """Stop every bridge (and wait for those KillService stopped)."""
        for bridge in list(self.bridges):
            self.bridges.remove(bridge)
            await bridge.stop()
        if self._stopping:
            await asyncio.gather(*self._stopping, return_exceptions=True)
