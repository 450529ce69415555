"""LmcpObjectNetworkPublishPullBridge (reference/lmcp-network.md §5.4): a ZeroMQ PUB that
publishes our entity's messages and a PULL that takes messages in, both bound.

Each ZeroMQ message is one frame holding one envelope (``address$attributes$LMCP``), with no
sentinel framing, so plain pyzmq interoperates: a SUB that connects and subscribes to an address
prefix (or ``""``) hears what we export, and a PUSH that connects can put messages on our bus,
as OpenUxAS's own Python tests do (entity = the UxAS id, service 0). Departures, on purpose: a
multi-frame message or a bad envelope is dropped and counted rather than logged and forgotten.
"""

from __future__ import annotations

import asyncio
import contextlib
import re
import xml.etree.ElementTree as ET
from typing import TYPE_CHECKING

import zmq
import zmq.asyncio

from gcs.network.bridge import Bridge, BridgeError, BridgeOptions, register_bridge
from gcs.network.envelope import EnvelopeError, WireMessage
from services.messages import LmcpError

if TYPE_CHECKING:
    from gcs.network.node import UxasNode

DEFAULT_PUB = "tcp://*:5556"
DEFAULT_PULL = "tcp://*:5555"
HIGH_WATER_MARK = 100_000  # OpenUxAS's, on both sockets
_TCP = re.compile(r"tcp://(\*|\[[0-9A-Fa-f:.]+\]|[^:/\s\[\]]+):(\*|\d{1,5})")


def bind_endpoint(text: str, attribute: str, bind_address: str | None) -> str:
    """A ZeroMQ bind endpoint from the cfg, with ``*`` as host replaced by ``bind_address``
    (when given); a tcp endpoint must be ``tcp://HOST:PORT`` (PORT may be ``*``: any free)."""
    text = text.strip()
    if text.startswith("tcp://"):
        m = _TCP.fullmatch(text)
        if m is None or (m.group(2) != "*" and int(m.group(2)) > 65535):
            raise BridgeError(
                f"LmcpObjectNetworkPublishPullBridge: {attribute} '{text}' is not tcp://HOST:PORT"
            )
        if m.group(1) == "*" and bind_address:
            host = f"[{bind_address}]" if ":" in bind_address else bind_address
            return f"tcp://{host}:{m.group(2)}"
        return text
    if re.fullmatch(r"(ipc|inproc)://\S+", text):
        return text
    raise BridgeError(
        f"LmcpObjectNetworkPublishPullBridge: {attribute} '{text}' is no ZeroMQ endpoint "
        "(tcp://HOST:PORT, ipc://PATH or inproc://NAME)"
    )


@register_bridge
class LmcpObjectNetworkPublishPullBridge(Bridge):
    """The cfg's Publish/Pull bridge: ``AddressPUB`` (default tcp://*:5556), ``AddressPULL``
    (default tcp://*:5555), ``ConsiderSelfGenerated`` (default false), SubscribeToMessage."""

    TYPE_NAME = "LmcpObjectNetworkPublishPullBridge"
    GROUP = "PublishPullBridge"
    CONSIDER_SELF_GENERATED_DEFAULT = False
    LOCAL_ONLY = True

    def __init__(self, node: UxasNode, element: ET.Element, options: BridgeOptions) -> None:
        super().__init__(node, element, options)
        self.address_pub = bind_endpoint(
            element.get("AddressPUB", DEFAULT_PUB), "AddressPUB", options.bind_address
        )
        self.address_pull = bind_endpoint(
            element.get("AddressPULL", DEFAULT_PULL), "AddressPULL", options.bind_address
        )
        self.stats.update(ignored=0, send_dropped=0)
        self.pub_endpoint = ""  # where the sockets are bound, once started (ports resolved)
        self.pull_endpoint = ""
        self._ctx: zmq.asyncio.Context | None = None
        self._pub: zmq.Socket | None = None  # a plain view of the PUB, sent to without waiting
        self._pub_async: zmq.asyncio.Socket | None = None
        self._pull: zmq.asyncio.Socket | None = None
        self._reader: asyncio.Task | None = None

    # -- life cycle -------------------------------------------------------------------------
    async def start(self) -> None:
        """Bind both sockets; BridgeError naming the attribute if one cannot be bound."""
        self._ctx = zmq.asyncio.Context()
        pub = self._ctx.socket(zmq.PUB)
        pull = self._ctx.socket(zmq.PULL)
        self._pub_async, self._pull = pub, pull
        for sock in (pub, pull):
            sock.setsockopt(zmq.LINGER, 0)
        pub.setsockopt(zmq.SNDHWM, HIGH_WATER_MARK)
        pull.setsockopt(zmq.RCVHWM, HIGH_WATER_MARK)
        for sock, attribute, endpoint in (
            (pub, "AddressPUB", self.address_pub),
            (pull, "AddressPULL", self.address_pull),
        ):
            try:
                sock.bind(endpoint)
            except zmq.ZMQError as exc:
                await self.stop()
                where = f"{self.name}: {attribute}={endpoint}"
                raise BridgeError(f"{where}: cannot bind: {exc}") from None
        self.pub_endpoint = pub.getsockopt_string(zmq.LAST_ENDPOINT)
        self.pull_endpoint = pull.getsockopt_string(zmq.LAST_ENDPOINT)
        self._pub = zmq.Socket.shadow(pub.underlying)
        self.node.say(f"{self.name}: PUB on {self.pub_endpoint}, PULL on {self.pull_endpoint}")
        self._reader = asyncio.get_running_loop().create_task(self._read())

    async def stop(self) -> None:
        if self.stopped:
            return
        self.stopped = True
        if self._reader is not None:
            self._reader.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await self._reader
        for sock in (self._pub_async, self._pull):
            if sock is not None:
                sock.close(linger=0)
        if self._ctx is not None:
            self._ctx.term()
        self._pub = None

    # -- import -----------------------------------------------------------------------------
    async def _read(self) -> None:
        while not self.stopped:
            frames = await self._pull.recv_multipart()
            self.take(frames)

    def take(self, frames: list[bytes]) -> None:
        """One ZeroMQ message off the PULL: exactly one frame holding one envelope."""
        self.stats["frames_in"] += 1
        if len(frames) != 1:
            self.drop(f"a {len(frames)}-frame message on PULL (one envelope frame expected)")
            return
        try:
            wm = WireMessage.decode(frames[0])
        except EnvelopeError as exc:
            self.drop(f"PULL: {exc}")
            return
        try:
            self.received(wm)
        except (EnvelopeError, LmcpError) as exc:  # received() drops these itself; belt and braces
            self.drop(f"PULL: {exc}")

    # -- export -----------------------------------------------------------------------------
    def export(self, wm: WireMessage) -> None:
        """Publish the envelope as one frame; a full queue drops it (PUB never blocks)."""
        if self._pub is None or self.stopped:
            return
        try:
            self._pub.send(wm.encode(), flags=zmq.NOBLOCK)
        except zmq.Again:
            self.stats["send_dropped"] += 1
            return
        self.stats["frames_out"] += 1
