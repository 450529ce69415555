"""A test-made LMCP TCP server in AMASE's role (reference/lmcp-network.md §3.3, §6).

Written from the spec, not from our bridge: its own frame writer (AMASE's envelope
``T$lmcp|T||0|0$`` and the sentinel frame, one ``sendall`` each) and its own reader, which reads
as AMASE's ``getMessageBytes`` does (skip to ``#@#@#@#@``, skip two ``$``, take the size from the
8-byte LMCP header, read size+4), ignoring the frame size, checksum and envelope. Only the LMCP
objects themselves go through our codec, which is checked against independent vectors.

Like AMASE it sends, to every client: each SessionStatus tick (2 Hz) and every vehicle's
AirVehicleState with it, and the AirVehicleConfigurations (here when a client connects, as the
scenario's time-0 events of an AMASE loaded before the client came). It reads continuously and
keeps every byte it got, so a test can check the stream with another reader too.
"""

from __future__ import annotations

import copy
import socket
import threading
import time
from dataclasses import dataclass, field

from services.messages import LmcpObject, cmasi
from services.messages.lmcp_binary import from_binary, to_binary

START, SIZE_END, PAYLOAD_END, FRAME_END = b"+=+=+=+=", b"#@#@#@#@", b"!%!%!%!%", b"?^?^?^?^"


def amase_frame(obj: LmcpObject) -> bytes:
    """A frame as AMASE's ``packMessage(obj, true)`` writes it: address = type name, group
    empty, entity 0, service 0."""
    name = obj.LMCP_FULL_NAME
    return sentinel_frame(f"{name}$lmcp|{name}||0|0$".encode("ascii") + to_binary(obj))


def sentinel_frame(payload: bytes) -> bytes:
    """Size and byte sum in decimal between the four markers (spec §3.1)."""
    return (
        START + str(len(payload)).encode() + SIZE_END + payload + PAYLOAD_END
        + str(sum(payload)).encode() + FRAME_END
    )  # fmt: skip


class AmaseStreamReader:
    """AMASE's reader over a blocking ``read(n)`` (returns fewer bytes only at end of stream)."""

    def __init__(self, read) -> None:
        self.read = read

    def next_lmcp(self) -> bytes | None:
        """The next LMCP message's bytes, or None at end of stream."""
        while True:
            while True:  # skip to a '#'
                b = self.read(1)
                if not b:
                    return None
                if b == b"#":
                    break
            rest = self.read(7)
            if len(rest) < 7:
                return None
            if rest != b"@#@#@#@":
                continue  # AMASE starts over looking for '#'
            for _ in range(2):  # the envelope's address and attributes: skipped, never parsed
                while True:
                    b = self.read(1)
                    if not b:
                        return None
                    if b == b"$":
                        break
            header = self.read(8)
            if len(header) < 8:
                return None
            size = int.from_bytes(header[4:8], "big")
            body = self.read(size + 4)
            if len(body) < size + 4:
                return None
            return header + body


class _SocketSource:
    """``read(n)`` over a socket that keeps a copy of every byte received."""

    def __init__(self, sock: socket.socket) -> None:
        self.sock = sock
        self.buffer = bytearray()
        self.raw = bytearray()

    def read(self, n: int) -> bytes:
        while len(self.buffer) < n:
            try:
                chunk = self.sock.recv(65536)
            except OSError:
                chunk = b""
            if not chunk:
                break
            self.buffer += chunk
            self.raw += chunk
        out = bytes(self.buffer[:n])
        del self.buffer[:n]
        return out


@dataclass
class Client:
    sock: socket.socket
    source: _SocketSource
    lock: threading.Lock = field(default_factory=threading.Lock)
    open: bool = True

    def send(self, data: bytes) -> None:
        with self.lock:
            if self.open:
                try:
                    self.sock.sendall(data)
                except OSError:
                    self.open = False


class AmaseRole:
    """Listen on (host, port); serve SessionStatus + AirVehicleStates at ``rate_hz``."""

    def __init__(
        self,
        host: str,
        port: int,
        configurations: list[LmcpObject],
        states: list[LmcpObject],
        rate_hz: float = 2.0,
    ) -> None:
        self.configurations, self.states, self.period = configurations, states, 1.0 / rate_hz
        self.server = socket.create_server((host, port))
        self.port = self.server.getsockname()[1]
        self.clients: list[Client] = []
        self.received: list[tuple[float, LmcpObject]] = []  # (monotonic s, object), in order
        self.errors: list[str] = []  # LMCP that failed (AMASE's TcpServer would drop the client)
        self._stop = threading.Event()
        self._threads: list[threading.Thread] = []
        self.started = time.monotonic()

    def start(self) -> AmaseRole:
        for target in (self._accept, self._tick):
            t = threading.Thread(target=target, daemon=True)
            t.start()
            self._threads.append(t)
        return self

    def stop(self) -> None:
        self._stop.set()
        self.server.close()
        for c in self.clients:
            with c.lock:
                c.open = False
            try:
                c.sock.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            c.sock.close()
        for t in self._threads:
            t.join(timeout=2.0)

    def send_all(self, data: bytes) -> None:
        """Raw bytes to every client (one write)."""
        for c in list(self.clients):
            c.send(data)

    def raw(self) -> bytes:
        """Every byte received, all clients in connection order."""
        return b"".join(bytes(c.source.raw) for c in self.clients)

    def objects(self, cls: type | None = None) -> list[LmcpObject]:
        return [o for _, o in self.received if cls is None or isinstance(o, cls)]

    def _accept(self) -> None:
        self.server.settimeout(0.1)
        while not self._stop.is_set():
            try:
                sock, _ = self.server.accept()
            except TimeoutError:
                continue
            except OSError:
                return
            sock.setblocking(True)
            client = Client(sock, _SocketSource(sock))
            self.clients.append(client)
            for obj in self.configurations:
                client.send(amase_frame(obj))
            t = threading.Thread(target=self._read, args=(client,), daemon=True)
            t.start()
            self._threads.append(t)

    def _read(self, client: Client) -> None:
        reader = AmaseStreamReader(client.source.read)
        while True:
            data = reader.next_lmcp()
            if data is None:
                return
            try:
                obj = from_binary(data, name="AMASE role")
            except Exception as exc:  # noqa: BLE001 - kept for the test to report
                self.errors.append(f"{type(exc).__name__}: {exc}")
                continue
            self.received.append((time.monotonic(), obj))

    def _tick(self) -> None:
        while not self._stop.wait(self.period):
            now_ms = int((time.monotonic() - self.started) * 1000)
            frames = [
                amase_frame(
                    cmasi.SessionStatus(
                        State=cmasi.SimulationStatusType.Running,
                        ScenarioTime=now_ms,
                        RealTimeMultiple=1.0,
                    )
                )
            ]
            for state in self.states:
                s = copy.deepcopy(state)
                s.Time = now_ms
                frames.append(amase_frame(s))
            for data in frames:
                self.send_all(data)
