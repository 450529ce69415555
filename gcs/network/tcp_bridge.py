"""LmcpObjectNetworkTcpBridge (reference/lmcp-network.md §4): sentinel frames of envelopes over
raw TCP, as a client of AMASE's TcpServer or as a server for any number of viewers.

OpenUxAS's bridge is a ZMQ_STREAM socket, which is raw TCP, so plain asyncio sockets speak to it
and to AMASE. Where the original is fragile we do better and stay compatible on the wire: the
client's outage queue is bounded (the oldest frames go first, counted), the server keeps one
frame reader per client (not one shared buffer), a client that vanishes or stops reading is
dropped from the sends instead of ending the bridge, and a bad frame is counted, never fatal.
"""

from __future__ import annotations

import asyncio
import contextlib
import re
import socket
import xml.etree.ElementTree as ET
from collections import deque
from typing import TYPE_CHECKING

from gcs.network.bridge import Bridge, BridgeError, BridgeOptions, register_bridge, xml_bool
from gcs.network.envelope import EnvelopeError, WireMessage
from gcs.network.sentinel import OPENUXAS_TCP_CHUNK, SentinelReader, frame

if TYPE_CHECKING:
    from gcs.network.node import UxasNode

QUEUE_LIMIT = 100_000  # frames kept for a peer that is not connected (OpenUxAS: unbounded)
WRITE_BUFFER_LIMIT = 64 * 1024 * 1024  # bytes waiting for a peer that does not read
RECONNECT_S = 0.1  # libzmq's default reconnect interval, which OpenUxAS keeps
READ_CHUNK = 65536
CONNECT_TIMEOUT_S = 3.0  # a peer that never answers a SYN is retried like one that refuses
DRAIN_ON_STOP_S = 0.5
_ENDPOINT = re.compile(r"tcp://(\[[0-9A-Fa-f:.]+\]|[^:/\s\[\]]+):(\d{1,5})")


def parse_tcp_address(text: str, where: str) -> tuple[str, int]:
    """``tcp://HOST:PORT`` (HOST may be ``*`` or ``[v6]``) -> (host, port); BridgeError else."""
    m = _ENDPOINT.fullmatch(text.strip())
    if m is None:
        raise BridgeError(f"{where}: TcpAddress '{text}' is not tcp://HOST:PORT")
    host, port = m.group(1).strip("[]"), int(m.group(2))
    if port > 65535:
        raise BridgeError(f"{where}: TcpAddress '{text}': port {port} is beyond 65535")
    return host, port


@register_bridge
class LmcpObjectNetworkTcpBridge(Bridge):
    """The cfg's TCP bridge: ``TcpAddress`` (required), ``Server`` (default true),
    ``ConsiderSelfGenerated`` (default true), SubscribeToMessage, TransformReceivedMessage."""

    TYPE_NAME = "LmcpObjectNetworkTcpBridge"
    GROUP = "TcpBridge"
    CONSIDER_SELF_GENERATED_DEFAULT = True
    LOCAL_ONLY = False

    def __init__(self, node: UxasNode, element: ET.Element, options: BridgeOptions) -> None:
        super().__init__(node, element, options)
        raw = element.get("TcpAddress")
        if raw is None or not raw.strip():
            raise BridgeError(
                f"{self.TYPE_NAME}: TcpAddress is required (tcp://HOST:PORT, or tcp://*:PORT "
                "for a server)"
            )
        self.address = raw.strip()
        self.server = xml_bool(element, "Server", True)
        host, self.port = parse_tcp_address(self.address, self.TYPE_NAME)
        if host == "*":
            if not self.server:
                raise BridgeError(
                    f"{self.TYPE_NAME}: TcpAddress '{raw}': a client (Server=false) cannot "
                    "connect to '*'"
                )
            host = options.bind_address or "0.0.0.0"
        elif self.server and options.bind_address and host in ("0.0.0.0", "::"):
            host = options.bind_address
        self.host = host
        self.stats.update(queue_dropped=0, skipped_bytes=0, oversize=0)
        self._queue: deque[bytes] = deque()
        self._writer: asyncio.StreamWriter | None = None  # client: the connection, if up
        self._clients: dict[asyncio.StreamWriter, str] = {}  # server: connection -> label
        self._tasks: set[asyncio.Task] = set()  # the client's connect-and-read loop
        self._handlers: set[asyncio.Task] = set()  # the server's per-client readers
        self._server: asyncio.Server | None = None
        self._reported: set[str] = set()

    @property
    def endpoint(self) -> str:
        return f"{self.host}:{self.port}"

    @property
    def connected(self) -> bool:
        """Client: the peer is connected; server: at least one client is."""
        if self.server:
            return bool(self._clients)
        return self._writer is not None and not self._writer.is_closing()

    @property
    def clients(self) -> list[str]:
        """Server: the connected clients' addresses."""
        return list(self._clients.values())

    def _once(self, key: str, text: str) -> None:
        if key not in self._reported:
            self._reported.add(key)
            self.node.say(text)

    # -- life cycle -------------------------------------------------------------------------
    async def start(self) -> None:
        """Listen (server) or begin connecting (client); BridgeError if the address is unusable."""
        loop = asyncio.get_running_loop()
        where = f"{self.name} TcpAddress={self.address}"
        if self.server:
            try:
                self._server = await asyncio.start_server(
                    self._serve_client, self.host, self.port, reuse_address=True
                )
            except (OSError, OverflowError) as exc:
                reason = getattr(exc, "strerror", None) or str(exc)
                raise BridgeError(f"{where}: cannot listen on {self.endpoint}: {reason}") from None
            self.port = self._server.sockets[0].getsockname()[1]
            self.node.say(f"{self.name}: listening on {self.endpoint}")
            return
        try:
            await loop.getaddrinfo(self.host, self.port, type=socket.SOCK_STREAM)
        except (OSError, UnicodeError) as exc:
            reason = getattr(exc, "strerror", None) or str(exc)
            raise BridgeError(f"{where}: cannot resolve {self.host}: {reason}") from None
        self._spawn(self._run_client())

    def _spawn(self, coro) -> None:
        task = asyncio.get_running_loop().create_task(coro)
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)

    async def stop(self) -> None:
        """Flush briefly what is still buffered, then close every connection and the listener."""
        if self.stopped:
            return
        self.stopped = True
        writers = list(self._clients) + ([self._writer] if self._writer is not None else [])
        for w in writers:
            with contextlib.suppress(Exception):
                await asyncio.wait_for(w.drain(), DRAIN_ON_STOP_S)
        if self._server is not None:
            self._server.close()
        for task in list(self._tasks):
            task.cancel()
        for w in writers:
            w.close()  # a server's readers then see the end of their stream and return
        if self._handlers:
            await asyncio.wait(list(self._handlers), timeout=DRAIN_ON_STOP_S)
        if self._tasks:
            await asyncio.gather(*self._tasks, return_exceptions=True)
        if self._server is not None:
            with contextlib.suppress(Exception):
                await asyncio.wait_for(self._server.wait_closed(), DRAIN_ON_STOP_S)
        self._writer = None
        self._clients.clear()
        if not self.server:
            self.stats["unsent"] = len(self._queue)  # queued for a peer that never came back

    # -- client -----------------------------------------------------------------------------
    async def _run_client(self) -> None:
        """Connect, deliver the queue, read until the peer goes; retry every 100 ms forever."""
        waiting_said = False
        while not self.stopped:
            try:
                reader, writer = await asyncio.wait_for(
                    asyncio.open_connection(self.host, self.port), CONNECT_TIMEOUT_S
                )
            except OSError as exc:  # refused, unreachable, or timed out (TimeoutError)
                if not waiting_said:
                    reason = exc.strerror or str(exc) or type(exc).__name__
                    self.node.say(
                        f"{self.name}: {self.endpoint} not reachable ({reason}); "
                        f"reconnecting every {RECONNECT_S * 1000:g} ms"
                    )
                    waiting_said = True
                await asyncio.sleep(RECONNECT_S)
                continue
            waiting_said = False
            queued = len(self._queue)
            self.node.say(
                f"{self.name}: connected to {self.endpoint}"
                + (f", delivering {queued} queued frames" if queued else "")
            )
            while self._queue:
                if self._send(writer, self._queue.popleft(), self.endpoint):
                    self.stats["frames_out"] += 1
            self._writer = writer
            try:
                await self._read(reader, SentinelReader(), self.endpoint)
            except (ConnectionError, OSError):
                pass
            finally:
                self._writer = None
                writer.close()
            if not self.stopped:
                self.node.say(f"{self.name}: disconnected from {self.endpoint}; reconnecting")
                await asyncio.sleep(RECONNECT_S)

    # -- server -----------------------------------------------------------------------------
    async def _serve_client(
        self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter
    ) -> None:
        peer = writer.get_extra_info("peername")
        label = f"{peer[0]}:{peer[1]}" if isinstance(peer, tuple) else str(peer)
        task = asyncio.current_task()
        if self.stopped or task is None:
            writer.close()
            return
        self._handlers.add(task)
        self._clients[writer] = label
        self.node.say(f"{self.name}: client {label} connected")
        try:
            await self._read(reader, SentinelReader(), label)
        except (ConnectionError, OSError):
            pass
        finally:
            self._handlers.discard(task)
            self._clients.pop(writer, None)
            writer.close()
            if not self.stopped:
                self.node.say(f"{self.name}: client {label} disconnected")

    # -- both -------------------------------------------------------------------------------
    async def _read(self, reader: asyncio.StreamReader, frames: SentinelReader, label: str):
        """Read continuously (a peer must never stall on us), one frame reader per peer."""
        while True:
            chunk = await reader.read(READ_CHUNK)
            if not chunk:
                return
            self.take(frames, chunk, label)

    def take(self, frames: SentinelReader, chunk: bytes, label: str) -> None:
        """Feed one chunk; every complete frame's envelope goes to ``received``."""
        dropped, skipped = frames.dropped, frames.skipped_bytes
        payloads = frames.feed(chunk)
        if frames.skipped_bytes > skipped:
            self.stats["skipped_bytes"] += frames.skipped_bytes - skipped
            self._once("garbage", f"{self.name}: skipping bytes between frames from {label}")
        for _ in range(frames.dropped - dropped):
            self.drop(f"bad frame from {label}: {frames.last_error}")
        for payload in payloads:
            self.stats["frames_in"] += 1
            try:
                wm = WireMessage.decode(payload)
            except EnvelopeError as exc:
                self.drop(f"bad envelope from {label}: {exc}")
                continue
            self.received(wm)

    def export(self, wm: WireMessage) -> None:
        """Frame once and write it whole, to the peer (client; queued while it is absent) or to
        every connected client (server; with none, the frame goes nowhere, as with ZMQ)."""
        if self.server and not self._clients:
            return
        data = frame(wm.encode())
        if len(data) >= OPENUXAS_TCP_CHUNK:
            self.stats["oversize"] += 1
            self._once(
                "oversize",
                f"{self.name}: warning: a {wm.descriptor} frame of {len(data)} bytes is >= "
                f"{OPENUXAS_TCP_CHUNK}; an OpenUxAS TCP bridge on the other end would crash on "
                "it (sent anyway; reported once)",
            )
        if self.server:
            sent = False
            for writer, label in list(self._clients.items()):
                sent = self._send(writer, data, label) or sent
            if sent:
                self.stats["frames_out"] += 1
            return
        if self.connected:
            if self._send(self._writer, data, self.endpoint):
                self.stats["frames_out"] += 1
            return
        if len(self._queue) >= QUEUE_LIMIT:
            self._queue.popleft()
            self.stats["queue_dropped"] += 1
            self._once(
                "queue",
                f"{self.name}: {self.endpoint} absent: outage queue full ({QUEUE_LIMIT} "
                "frames), dropping the oldest",
            )
        self._queue.append(data)

    def _send(self, writer: asyncio.StreamWriter, data: bytes, label: str) -> bool:
        """One write per frame; a peer gone or not reading loses the frame, not the bridge."""
        if writer.is_closing():
            return False
        if writer.transport.get_write_buffer_size() > WRITE_BUFFER_LIMIT:
            self.drop(f"{label} is not reading ({WRITE_BUFFER_LIMIT} bytes waiting)")
            return False
        try:
            writer.write(data)
        except (ConnectionError, OSError, RuntimeError) as exc:
            self.drop(f"{label}: write failed: {exc}")
            return False
        return True
