"""We serve what AMASE serves: the TCP server that OpenUxAS's TcpBridge (``Server="FALSE"``,
``tcp://127.0.0.1:5555``) and any other LMCP peer connect to, played in front of MAVLink aircraft
(`gcs fly/connect --lmcp-server [HOST:]PORT`; spec: shared/reference/lmcp-network.md §6).

Sent to every client, each object one sentinel frame written in one piece, in AMASE's envelope
``<FullTypeName>$lmcp|<FullTypeName>||0|0$<LMCP>`` (group empty, entity 0, service 0, a real LMCP
checksum):

- on connect: the configuration (AirVehicleConfiguration…) of every vehicle flown, the
  scenario's KeepInZones, KeepOutZones, OperatingRegions and tasks. AMASE fires these once, at
  scenario load, and has no replay for a client that connects later; we replay them to each
  client as it connects, so a late client misses nothing;
- every ``SESSION_PERIOD_S`` wall seconds (AMASE's stock PublishRate, 2 Hz): a SessionStatus
  (Running, StartTime 0, ScenarioTime = scenario ms, RealTimeMultiple = the speed-up), then the
  latest AirVehicleState of every vehicle, built from its MAVLink telemetry;
- what another client sent, relayed as AMASE relays it (sendToOthers): to every other client,
  never back to its sender, re-enveloped as above;
- at the end a SessionStatus Stopped.

Taken from a client (each message also goes on our bus, sender ``lmcp-server``, so the bus log
shows it and our services know what the vehicles were told):

- MissionCommand: flown on vehicle VehicleID; VehicleActionCommand: its actions flown
  (gcs.vehicle_commands); AutomationResponse: each MissionCommand and VehicleActionCommand in it
  separately. A command for a vehicle not flown here: one event, not flown (it is still relayed:
  another peer may fly that vehicle). Who commands which vehicle then: gcs.external_planner;
- AirVehicleState / EntityState / SessionStatus: ignored, one event per kind; neither acted on,
  relayed nor put on the bus. AMASE would overwrite the vehicle's state (teleport it) or set its
  clock; a MAVLink aircraft cannot be teleported, and scenario time is the aircraft's own;
- anything else: relayed to the other clients.

Where we differ from AMASE on purpose: each client is read continuously into its own
SentinelReader, and a bad frame, envelope or LMCP object is dropped with an event while the
connection stays up (AMASE closes the socket). Sends go through a bounded per-client outbox: a
client that stops reading is dropped with an event once ``MAX_QUEUED_BYTES`` wait for it, and
the flight never waits for a client (AMASE writes on its event thread, and stalls).
"""

from __future__ import annotations

import asyncio
import socket
import time
from collections import Counter, deque
from collections.abc import Iterable
from typing import Protocol

from gcs.network.envelope import EnvelopeError, WireMessage, wrap
from gcs.network.sentinel import OPENUXAS_TCP_CHUNK, SentinelReader, frame
from services.messages import LmcpError, LmcpObject, cmasi

LMCP_SERVER = "lmcp-server"  # the bus sender of what clients send
DEFAULT_HOST = "127.0.0.1"
SESSION_PERIOD_S = 0.5
MAX_QUEUED_BYTES = 8 * 1024 * 1024  # frames waiting for one client before it is dropped
READ_CHUNK = 65536
DROPS_REPORTED = 20  # dropped-frame events said per client; ``stats`` counts them all
FLUSH_S = 1.0  # how long the last frames (SessionStatus Stopped) may take to go out
IGNORED_KINDS = (cmasi.EntityState, cmasi.SessionStatus)  # AirVehicleState is an EntityState


class LmcpServerError(ValueError):
    """A bad ``--lmcp-server`` value, or an address that cannot be listened on: one line."""


def parse_server_address(text: str) -> tuple[str, int]:
    """``PORT``, ``HOST:PORT`` or ``[IPv6]:PORT`` -> (host, port); the host defaults to
    127.0.0.1 (loopback: serving every interface must be asked for, e.g. ``0.0.0.0:5555``)."""
    host, sep, port_text = text.strip().rpartition(":")
    if host.startswith("[") and host.endswith("]"):
        host = host[1:-1]
    elif ":" in host:
        raise LmcpServerError(f"--lmcp-server {text!r}: write an IPv6 host in brackets: [::1]:PORT")
    if not (port_text.isascii() and port_text.isdigit()) or not 0 < int(port_text) < 65536:
        raise LmcpServerError(f"--lmcp-server {text!r}: the port must be a number 1..65535")
    if sep and not host:
        raise LmcpServerError(f"--lmcp-server {text!r}: empty host before ':'")
    return host or DEFAULT_HOST, int(port_text)


def listen(text: str) -> socket.socket:
    """Bind and listen at once (before any aircraft starts), so that a port in use is one line
    and exit status 2; clients that connect before the flight starts wait in the backlog."""
    host, port = parse_server_address(text)
    try:
        family = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0][0]
        sock = socket.create_server((host, port), family=family, backlog=16)
    except OSError as exc:
        raise LmcpServerError(
            f"--lmcp-server {text}: cannot listen on {host}:{port}: {exc.strerror or exc}"
        ) from None
    sock.setblocking(False)
    return sock


class ServedFlight(Protocol):
    """What the server needs of the flight (gcs.external_planner.ServedStation)."""

    @property
    def speedup(self) -> float: ...
    def scenario_ms(self) -> int: ...
    def initial_objects(self) -> list[LmcpObject]: ...
    def latest_states(self) -> list[cmasi.AirVehicleState]: ...
    def flown(self, vehicle_id: int) -> bool: ...
    def take_mission(self, command: cmasi.MissionCommand, client: str) -> None: ...
    def take_action(self, command: cmasi.VehicleActionCommand, client: str) -> None: ...
    def publish(self, obj: LmcpObject) -> None: ...
    def event(self, text: str, level: str = "INFO", vehicle: int | None = None) -> None: ...


def amase_frame(obj: LmcpObject) -> bytes:
    """One object as AMASE frames it: type-name address, no group, entity 0, service 0."""
    return frame(wrap(obj).encode())


class LmcpClient:
    """One connected peer: its stream, its sentinel reader and its bounded outbox."""

    def __init__(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        peer = writer.get_extra_info("peername")
        self.name = f"{peer[0]}:{peer[1]}" if peer else "?"
        self.reader, self.writer = reader, writer
        self.sentinel = SentinelReader()
        self.outbox: deque[bytes] = deque()
        self.queued_bytes = 0
        self.ready = asyncio.Event()
        self.closed = False
        self.stats: Counter[str] = Counter()
        self.said = 0  # dropped-frame events said so far
        sock = writer.get_extra_info("socket")
        if sock is not None:
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        # drain() waits until each frame is handed to the kernel: one write per frame
        writer.transport.set_write_buffer_limits(high=0)

    def close(self) -> None:
        """Stop at once: the transport is aborted, so a client that reads nothing never blocks."""
        self.closed = True
        self.outbox.clear()
        self.ready.set()
        self.writer.transport.abort()


class LmcpServer:
    """AMASE's TcpServer in front of the fleet (module docstring)."""

    def __init__(
        self,
        sock: socket.socket,
        flight: ServedFlight,
        *,
        max_queued_bytes: int = MAX_QUEUED_BYTES,
        period_s: float = SESSION_PERIOD_S,
    ) -> None:
        self.sock = sock
        host, port = sock.getsockname()[:2]
        self.address = f"[{host}]:{port}" if ":" in host else f"{host}:{port}"
        self.flight = flight
        self.max_queued_bytes = max_queued_bytes
        self.period_s = period_s
        self.clients: list[LmcpClient] = []
        self.stats: Counter[str] = Counter()
        self._server: asyncio.Server | None = None
        self._ticker: asyncio.Task | None = None
        self._tasks: set[asyncio.Task] = set()  # the session's and the writers'
        self._handlers: set[asyncio.Task] = set()  # one per connection (asyncio's)
        self._initial: list[bytes] | None = None
        self._ignored: set[str] = set()
        self._big: set[str] = set()
        self._actions_said: set[tuple[int, str]] = set()  # (vehicle, actions) already reported

    # -- lifecycle ------------------------------------------------------------------------------
    async def start(self) -> None:
        """Accept clients (those waiting in the backlog first) and start the 2 Hz session."""
        self._server = await asyncio.start_server(self._serve, sock=self.sock)
        self._ticker = self._spawn(self._session(), "lmcp-session")

    async def close(self, final: cmasi.SimulationStatusType = cmasi.SimulationStatusType.Stopped):
        """Tell every client the session's end (SessionStatus ``final``), give the frames up to
        ``FLUSH_S`` to go out, then close every connection and the listening socket."""
        if self._server is not None:
            self._server.close()
        if self._ticker is not None:
            self._ticker.cancel()  # no Running after the Stopped
        self._broadcast([self._frame(self._status(final))])
        end = time.monotonic() + FLUSH_S
        while time.monotonic() < end and any(
            c.outbox or c.writer.transport.get_write_buffer_size() for c in self.clients
        ):
            await asyncio.sleep(0.01)
        for client in list(self.clients):
            client.close()  # its reader then ends, and so its connection's task
        if self._handlers:
            await asyncio.wait(set(self._handlers), timeout=FLUSH_S)
        for task in self._tasks | self._handlers:
            task.cancel()
        await asyncio.gather(*self._tasks, *self._handlers, return_exceptions=True)
        self.sock.close()

    def _spawn(self, coro, name: str) -> asyncio.Task:
        task = asyncio.get_running_loop().create_task(coro, name=name)
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)
        return task

    # -- sending --------------------------------------------------------------------------------
    def _status(self, state: cmasi.SimulationStatusType) -> cmasi.SessionStatus:
        return cmasi.SessionStatus(
            State=state,
            StartTime=0,
            ScenarioTime=int(self.flight.scenario_ms()),
            RealTimeMultiple=float(self.flight.speedup),
        )

    def _frame(self, obj: LmcpObject) -> bytes:
        data = amase_frame(obj)
        self.stats["frames_encoded"] += 1
        if len(data) > OPENUXAS_TCP_CHUNK and obj.LMCP_FULL_NAME not in self._big:
            self._big.add(obj.LMCP_FULL_NAME)
            self.flight.event(
                f"lmcp server: a {obj.LMCP_NAME} frame is {len(data)} bytes, more than an "
                f"OpenUxAS TcpBridge reads at once ({OPENUXAS_TCP_CHUNK}): such a client may "
                "lose it",
                "WARNING",
            )
        return data

    def tick(self) -> None:
        """One publish tick: a Running SessionStatus, then every vehicle's latest state."""
        if not self.clients:
            return
        objs: list[LmcpObject] = [self._status(cmasi.SimulationStatusType.Running)]
        objs += self.flight.latest_states()
        self._broadcast([self._frame(o) for o in objs])

    def _broadcast(self, frames: list[bytes], besides: LmcpClient | None = None) -> int:
        """Queue the frames for every client but ``besides``; how many clients that was."""
        others = [c for c in self.clients if c is not besides]
        for client in others:
            self._send(client, frames)
        return len(others)

    def _send(self, client: LmcpClient, frames: Iterable[bytes]) -> None:
        """Queue frames for one client; drop the client if it let too much pile up."""
        if client.closed:
            return
        for data in frames:
            client.outbox.append(data)
            client.queued_bytes += len(data)
        client.ready.set()
        if client.queued_bytes > self.max_queued_bytes:
            self.stats["clients_dropped"] += 1
            self.flight.event(
                f"lmcp client {client.name} is not reading: {client.queued_bytes} bytes wait "
                f"for it (more than {self.max_queued_bytes}): dropped",
                "WARNING",
            )
            client.close()

    async def _session(self) -> None:
        while True:
            await asyncio.sleep(self.period_s)
            self.tick()

    async def _write(self, client: LmcpClient) -> None:
        try:
            while not client.closed:
                if not client.outbox:
                    client.ready.clear()
                    await client.ready.wait()
                    continue
                data = client.outbox.popleft()
                client.queued_bytes -= len(data)
                client.writer.write(data)
                await client.writer.drain()
                client.stats["frames_out"] += 1
        except (ConnectionError, OSError):
            client.close()  # the reader then sees the end of the stream

    # -- receiving ------------------------------------------------------------------------------
    async def _serve(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        task = asyncio.current_task()
        if task is not None:
            self._handlers.add(task)
            task.add_done_callback(self._handlers.discard)
        client = LmcpClient(reader, writer)
        self.clients.append(client)
        self.stats["clients"] += 1
        self.flight.event(f"lmcp client {client.name} connected")
        if self._initial is None:
            self._initial = [self._frame(o) for o in self.flight.initial_objects()]
        self._send(client, self._initial)
        writing = self._spawn(self._write(client), f"lmcp-write-{client.name}")
        try:
            await self._read(client)
        except asyncio.CancelledError:
            pass  # the connection's own task: ending here keeps asyncio's stream callback quiet
        finally:
            self.clients.remove(client)
            client.close()
            writing.cancel()
            self.flight.event(
                f"lmcp client {client.name} disconnected ({client.stats['frames_in']} messages "
                f"in, {client.stats['frames_out']} frames out)"
            )

    async def _read(self, client: LmcpClient) -> None:
        while not client.closed:
            try:
                chunk = await client.reader.read(READ_CHUNK)
            except (ConnectionError, OSError):
                return
            if not chunk:
                return
            reader = client.sentinel
            dropped, skipped = reader.dropped, reader.skipped_bytes
            payloads = reader.feed(chunk)
            if reader.dropped > dropped:
                self._bad(client, f"frame dropped: {reader.last_error}", reader.dropped - dropped)
            if reader.skipped_bytes > skipped:
                self._bad(client, f"{reader.skipped_bytes - skipped} bytes of garbage skipped", 0)
            for payload in payloads:
                self._payload(client, payload)

    def _bad(self, client: LmcpClient, what: str, n: int) -> None:
        self.stats["dropped"] += n
        client.said += 1
        if client.said <= DROPS_REPORTED:
            more = " (no more such events for this client)" if client.said == DROPS_REPORTED else ""
            self.flight.event(f"lmcp client {client.name}: {what}{more}", "WARNING")

    def _payload(self, client: LmcpClient, payload: bytes) -> None:
        try:
            obj = WireMessage.decode(payload).object()
        except (EnvelopeError, LmcpError) as exc:
            self._bad(client, f"message dropped: {exc}", 1)
            return
        client.stats["frames_in"] += 1
        self.stats["messages_in"] += 1
        self.take(client, obj)

    def take(self, client: LmcpClient, obj: LmcpObject) -> None:
        """Act on one object a client sent, put it on our bus, relay it to the others."""
        name = client.name
        if isinstance(obj, IGNORED_KINDS):
            if obj.LMCP_NAME not in self._ignored:
                self._ignored.add(obj.LMCP_NAME)
                self.flight.event(
                    f"lmcp client {name}: {obj.LMCP_NAME} ignored (we never teleport MAVLink "
                    "aircraft or move scenario time; no further such events)",
                    "WARNING",
                )
            self.stats["ignored"] += 1
            return
        self.flight.publish(obj)
        if isinstance(obj, cmasi.AutomationResponse):
            for command in [*obj.MissionCommandList, *obj.VehicleCommandList]:
                self._command(name, command)
        elif isinstance(obj, cmasi.VehicleActionCommand):  # a MissionCommand is one too
            self._command(name, obj)
        self.stats["relayed"] += self._broadcast([self._frame(obj)], besides=client)

    def _command(self, client: str, command: cmasi.VehicleActionCommand | None) -> None:
        if command is None:
            return
        vid, kind = command.VehicleID, command.LMCP_NAME
        if not self.flight.flown(vid):
            self.flight.event(
                f"lmcp client {client}: {kind} {command.CommandID}: vehicle {vid} is not flown "
                "here, ignored",
                "WARNING",
            )
            return
        self.stats["commands"] += 1
        if isinstance(command, cmasi.MissionCommand):
            self.flight.event(
                f"lmcp client {client}: MissionCommand {command.CommandID} for vehicle {vid}, "
                f"{len(command.WaypointList)} waypoints",
                vehicle=vid,
            )
            self.flight.take_mission(command, client)
        else:
            actions = ", ".join(a.LMCP_NAME for a in command.VehicleActionList if a is not None)
            if (vid, actions) not in self._actions_said:  # a planner re-sends gimbal stares often
                self._actions_said.add((vid, actions))
                self.flight.event(
                    f"lmcp client {client}: VehicleActionCommand {command.CommandID} for vehicle "
                    f"{vid}: {actions or 'no actions'} (more of this kind: counted, not said)",
                    vehicle=vid,
                )
            self.flight.take_action(command, client)
