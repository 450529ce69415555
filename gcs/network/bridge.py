"""The base of every cfg ``<Bridge>`` (OpenUxAS's LmcpObjectNetworkBridge): the attributes all
bridges share, the self filter and re-stamp on import, and what a bridge wants exported.

A bridge is one network client of its UxasNode: it has a network id and a unicast address like a
service, subscribes by prefix to the bus as the node sees it in OpenUxAS addresses, and hands
what it imports to the node. Sockets and tasks are the subclasses' business.
"""

from __future__ import annotations

import dataclasses
import xml.etree.ElementTree as ET
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

from gcs.network.envelope import EnvelopeError, WireMessage
from services.messages import LmcpError

if TYPE_CHECKING:
    from gcs.network.node import UxasNode

KILL_SERVICE = "uxas.messages.uxnative.KillService"
DROPS_REPORTED = 10  # dropped-frame lines said per bridge; the summary counts them all


class BridgeError(ValueError):
    """A ``<Bridge>`` that cannot be configured or opened: one line naming attribute and problem."""


@dataclass
class BridgeOptions:
    """Run-wide overrides that keep a cfg unchanged: where ``*`` binds, which Zyre interface."""

    bind_address: str | None = None  # replaces "*" in bind endpoints (tests: "127.0.0.1")
    network_device: str | None = None  # replaces the Zyre NetworkDevice (tests: "lo")


BRIDGE_TYPES: dict[str, type[Bridge]] = {}


def register_bridge(cls: type[Bridge]) -> type[Bridge]:
    """Class decorator: make a bridge buildable by its UxAS type name from a cfg file."""
    BRIDGE_TYPES[cls.TYPE_NAME] = cls
    return cls


def xml_bool(element: ET.Element, key: str, default: bool) -> bool:
    """A cfg boolean as pugixml's ``as_bool`` reads it: true iff the first character is one of
    ``1tTyY`` (so "FALSE", "no" and "" are false); a missing attribute gives ``default``."""
    raw = element.get(key)
    if raw is None:
        return default
    text = raw.strip()
    return bool(text) and text[0] in "1tTyY"


def _message_types(element: ET.Element, tag: str, type_name: str) -> list[str]:
    out = []
    for child in element.iter(tag):
        value = (child.get("MessageType") or "").strip()
        if not value:
            raise BridgeError(f"{type_name}: a <{tag}> has no MessageType attribute")
        if value not in out:
            out.append(value)
    return out


class Bridge(ABC):
    """One cfg ``<Bridge>``. Subclasses set the class constants, read their own attributes after
    ``super().__init__``, and implement ``start``, ``stop`` and ``export``; each message they
    read off their network goes to :meth:`received`."""

    TYPE_NAME: ClassVar[str] = "Bridge"
    GROUP: ClassVar[str] = ""  # the source group a re-stamped import carries
    CONSIDER_SELF_GENERATED_DEFAULT: ClassVar[bool] = False
    LOCAL_ONLY: ClassVar[bool] = False  # export only messages of our own entity

    def __init__(self, node: UxasNode, element: ET.Element, options: BridgeOptions) -> None:
        self.node = node
        self.element = element
        self.options = options
        self.consider_self_generated = xml_bool(
            element, "ConsiderSelfGenerated", self.CONSIDER_SELF_GENERATED_DEFAULT
        )
        self.subscriptions = _message_types(element, "SubscribeToMessage", self.TYPE_NAME)
        self.external_subscriptions = _message_types(
            element, "SubscribeToExternalMessage", self.TYPE_NAME
        )
        self.transforms: dict[str, str] = {}
        for child in element.iter("TransformReceivedMessage"):
            source = (child.get("MessageType") or "").strip()
            alias = (child.get("Alias") or "").strip()
            if not source or not alias:
                raise BridgeError(
                    f"{self.TYPE_NAME}: a <TransformReceivedMessage> needs both MessageType "
                    "and Alias"
                )
            self.transforms[source] = alias
        self.stats: dict[str, int] = {"frames_in": 0, "frames_out": 0, "dropped": 0}
        self.stopped = False
        self.name, self.network_id = node.reserve(self.TYPE_NAME)

    @property
    def unicast(self) -> str:
        """This bridge's own address, ``eid{E}.sid{N}``."""
        return self.node.unicast(self.network_id)

    def __repr__(self) -> str:
        return f"<{self.name} sid {self.network_id}>"

    # -- life cycle (subclasses) ------------------------------------------------------------
    async def start(self) -> None:  # noqa: B027 - a bridge with nothing to open needs none
        """Open sockets and start tasks; a BridgeError if the address cannot be used."""

    async def stop(self) -> None:
        """Close everything; idempotent."""
        self.stopped = True

    @abstractmethod
    def export(self, wm: WireMessage) -> None:
        """Send one message out, without blocking (queue it if need be)."""

    # -- what the node offers ---------------------------------------------------------------
    def wants(self, head: str, address: str, entity_id: int) -> bool:
        """Whether to export a message whose wire string starts with ``head``
        (``address$attributes$``): a subscription is a prefix of it, it is not addressed to this
        bridge, and (for local-only bridges) it comes from our own entity. The node has already
        left out KillService and what this bridge imported itself."""
        if self.stopped or address == self.unicast:
            return False
        if self.LOCAL_ONLY and entity_id != self.node.entity_id:
            return False
        return any(head.startswith(p) for p in self.subscriptions)

    # -- import -----------------------------------------------------------------------------
    def received(self, wm: WireMessage) -> None:
        """One message read off the network: self filter, re-stamp, alias, then onto the bus.
        A payload that is no LMCP object is dropped and counted, never raised."""
        if wm.address == self.unicast:
            self.stats["ignored"] = self.stats.get("ignored", 0) + 1
            return
        if (wm.entity_id, wm.service_id) == (self.node.entity_id, self.network_id):
            self.stats["ignored"] = self.stats.get("ignored", 0) + 1
            return
        source = f"{wm.descriptor} from {wm.entity_id}/{wm.service_id}"
        if self.consider_self_generated:
            wm = wm.restamped(self.GROUP, self.node.entity_id, self.network_id)
        alias = self.transforms.get(wm.address)
        if alias is not None:
            wm = dataclasses.replace(wm, address=alias)
        try:
            self.node.deliver(self, wm)
        except (EnvelopeError, LmcpError) as exc:
            self.drop(f"{source}: {exc}")

    def drop(self, reason: str) -> None:
        """Count a dropped frame or message; the first few are said with their reason."""
        self.stats["dropped"] += 1
        n = self.stats["dropped"]
        if n <= DROPS_REPORTED:
            more = " (further drops only counted)" if n == DROPS_REPORTED else ""
            self.node.say(f"{self.name}: dropped: {reason}{more}")

    def summary(self) -> str:
        """One line of counts for the end of a run."""
        counts = ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in self.stats.items())
        return f"{self.name} (sid {self.network_id}): {counts}"
