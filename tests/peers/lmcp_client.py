"""A test-made LMCP TCP client, written from the spec (shared/reference/lmcp-network.md §2-§4)
with framing of its own: it sends what OpenUxAS's TcpBridge in ``Server="FALSE"`` sends (each
object one sentinel frame, envelope ``<type>$lmcp|<type>||<entity>|<service>$<LMCP>``) and reads
frames the way OpenUxAS's C++ reader does (marker based: the first ``?^?^?^?^``, then back to the
nearest ``!%!%!%!%``, ``#@#@#@#@`` and ``+=+=+=+=``; size and byte sum checked). Only the LMCP
objects come from our codec, so the server's framing is checked by an independent reader.

A background thread reads the socket, so a test can wait for what arrives.
"""

from __future__ import annotations

import asyncio
import socket
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

from services.messages import LmcpError, LmcpObject, from_binary, to_binary

START, SIZE_END, PAYLOAD_END, FRAME_END = b"+=+=+=+=", b"#@#@#@#@", b"!%!%!%!%", b"?^?^?^?^"


def frame_of(payload: bytes) -> bytes:
    """A sentinel frame (§3.1): size and byte sum in decimal ASCII."""
    return (
        START
        + b"%d" % len(payload)
        + SIZE_END
        + payload
        + PAYLOAD_END
        + b"%d" % sum(payload)
        + FRAME_END
    )


def envelope_of(obj: LmcpObject, entity_id: int, service_id: int, address: str = "") -> bytes:
    """OpenUxAS's addressed attributed message (§2.1) around one LMCP message."""
    name = obj.LMCP_FULL_NAME
    head = f"{address or name}$lmcp|{name}||{entity_id}|{service_id}$"
    return head.encode("ascii") + to_binary(obj)


@dataclass
class Received:
    """One frame read: its envelope fields, the LMCP bytes and the object."""

    address: str
    content_type: str
    descriptor: str
    group: str
    entity_id: str
    service_id: str
    lmcp: bytes
    obj: LmcpObject
    t: float  # time.monotonic() when read


def next_payload(buf: bytearray) -> tuple[bytes | None, bool]:
    """One payload out of the buffer, as OpenUxAS's getNextPayloadString: (payload, more)."""
    end = buf.find(FRAME_END)
    if end < 0:
        return None, False
    pe = buf.rfind(PAYLOAD_END, 0, end)
    se = buf.rfind(SIZE_END, 0, pe) if pe >= 0 else -1
    st = buf.rfind(START, 0, se) if se >= 0 else -1
    if st < 0:
        del buf[: end + len(FRAME_END)]
        return None, True
    size, checksum = bytes(buf[st + 8 : se]), bytes(buf[pe + 8 : end])
    payload = bytes(buf[se + 8 : pe])
    del buf[: end + len(FRAME_END)]
    ok = size.isdigit() and checksum.isdigit()
    if not ok or int(size) != len(payload) or int(checksum) != sum(payload):
        return None, True
    return payload, True


def read_envelope(payload: bytes) -> Received:
    """Split at the first two '$' (§2.2), the attributes at '|'; the LMCP object decoded."""
    first = payload.index(b"$")
    second = payload.index(b"$", first + 1)
    attrs = payload[first + 1 : second].decode("ascii").split("|")
    lmcp = payload[second + 1 :]
    obj = from_binary(lmcp)
    return Received(payload[:first].decode("ascii"), *attrs, lmcp, obj, time.monotonic())


class LmcpTestClient:
    """Connects, reads every frame into ``received`` (thread), sends objects or raw bytes."""

    def __init__(
        self,
        host: str,
        port: int,
        *,
        entity_id: int = 100,
        service_id: int = 10,
        connect_timeout: float = 10.0,
    ) -> None:
        self.entity_id, self.service_id = entity_id, service_id
        deadline = time.monotonic() + connect_timeout
        while True:
            try:
                self.sock = socket.create_connection((host, port), timeout=1.0)
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.1)
        self.sock.settimeout(None)
        self.received: list[Received] = []
        self.bad_frames = 0
        self.undecodable: list[str] = []
        self.chunks = 0
        self.closed_by_server = False
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self) -> None:
        buf = bytearray()
        while True:
            try:
                chunk = self.sock.recv(65536)
            except OSError:
                chunk = b""
            if not chunk:
                self.closed_by_server = True
                return
            self.chunks += 1
            buf += chunk
            while True:
                payload, more = next_payload(buf)
                if payload is not None:
                    self._take(payload)
                elif not more:
                    break
                else:
                    self.bad_frames += 1

    def _take(self, payload: bytes) -> None:
        try:
            r = read_envelope(payload)
        except LmcpError as exc:  # the test reports what it could not read
            self.undecodable.append(str(exc))
            return
        with self._lock:
            self.received.append(r)

    # -- sending --------------------------------------------------------------------------------
    def send(self, obj: LmcpObject, address: str = "") -> None:
        self.sock.sendall(frame_of(envelope_of(obj, self.entity_id, self.service_id, address)))

    def send_raw(self, data: bytes) -> None:
        self.sock.sendall(data)

    # -- waiting --------------------------------------------------------------------------------
    def snapshot(self) -> list[Received]:
        with self._lock:
            return list(self.received)

    def of(self, cls: type) -> list[LmcpObject]:
        return [r.obj for r in self.snapshot() if isinstance(r.obj, cls)]

    def wait_for(
        self, test: Callable[[list[Received]], object], timeout: float, what: str
    ) -> object:
        """Poll until ``test(received)`` is truthy; its value, else AssertionError naming what."""
        deadline = time.monotonic() + timeout
        while True:
            value = test(self.snapshot())
            if value:
                return value
            if time.monotonic() > deadline:
                raise AssertionError(f"no {what} within {timeout:g} s")
            time.sleep(0.05)

    def wait_closed(self, timeout: float) -> bool:
        self._thread.join(timeout)
        return self.closed_by_server

    def close(self) -> None:
        try:
            self.sock.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass
        self.sock.close()
        self._thread.join(2.0)


class AsyncLmcpPeer:
    """The same client on the caller's asyncio loop, for tests that run the server in it."""

    def __init__(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        self.reader, self.writer = reader, writer
        self.buf = bytearray()
        self.got = []

    @classmethod
    async def connect(cls, port: int) -> AsyncLmcpPeer:
        return cls(*await asyncio.open_connection("127.0.0.1", port))

    def send(self, obj) -> None:
        self.writer.write(frame_of(envelope_of(obj, 100, 10)))

    def send_raw(self, data: bytes) -> None:
        self.writer.write(data)

    async def take(self, n: int, timeout: float = 5.0) -> list:
        """The next n frames' envelopes and objects."""
        end = time.monotonic() + timeout
        while len(self.got) < n:
            chunk = await asyncio.wait_for(self.reader.read(65536), end - time.monotonic())
            assert chunk, "the server closed the connection"
            self.buf += chunk
            while True:
                payload, more = next_payload(self.buf)
                if payload is not None:
                    self.got.append(read_envelope(payload))
                elif not more:
                    break
        out, self.got = self.got[:n], self.got[n:]
        return out

    async def quiet(self, seconds: float = 0.3) -> list:
        """Everything that arrives within ``seconds`` (expected: nothing)."""
        try:
            await self.take(1, seconds)
        except TimeoutError:
            pass
        out, self.got = self.got, []
        return out
