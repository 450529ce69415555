"""TCP bridge throughput on loopback: how many LMCP frames a second our LmcpObjectNetworkTcpBridge
moves, both ways, through the whole path (bus observer, envelope, frame, socket, frame reader).

    tools/run python -m tools.bench.lmcp_bridge [--frames N]

Export: N small messages published on a bus go out through a client bridge to a plain asyncio
TCP server that reads them with a SentinelReader. Import: a plain TCP client writes N AMASE-style
frames to a server bridge, and the clock stops when the N-th is on the bus. One run each, one
event loop (both ends share a core, as on a busy node); figures are frames/s and MB/s of framed
bytes. Nothing here is asserted by tests.
"""

from __future__ import annotations

import argparse
import asyncio
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass

from gcs.network.bridge import BridgeOptions
from gcs.network.envelope import wrap
from gcs.network.node import UxasNode
from gcs.network.sentinel import SentinelReader, frame
from gcs.network.tcp_bridge import LmcpObjectNetworkTcpBridge
from services.bus import Bus
from services.messages import cmasi

FRAMES = 20_000
TIMEOUT_S = 120.0


@dataclass
class Throughput:
    direction: str
    frames: int
    seconds: float
    framed_bytes: int

    @property
    def per_second(self) -> float:
        return self.frames / self.seconds if self.seconds > 0 else float("inf")

    def line(self) -> str:
        mb = self.framed_bytes / self.seconds / 1e6 if self.seconds > 0 else float("inf")
        return (
            f"  {self.direction:<44} {self.frames:>7} frames  {self.seconds:7.3f} s  "
            f"{self.per_second:>9,.0f} frames/s  {mb:6.1f} MB/s"
        )


def _message(k: int) -> cmasi.KeyValuePair:
    return cmasi.KeyValuePair(Key="bench", Value=str(k))


def _node() -> tuple[Bus, UxasNode]:
    bus = Bus()
    return bus, UxasNode(bus, 100, "Aircraft", lambda _t: None)


async def _export(n: int) -> Throughput:
    """Bus -> client bridge -> plain server reading frames by length."""
    got = 0
    framed = 0
    done = asyncio.Event()

    async def serve(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        nonlocal got, framed
        frames = SentinelReader()
        while chunk := await reader.read(65536):
            framed += len(chunk)
            got += len(frames.feed(chunk))
            if got >= n:
                done.set()
        writer.close()

    server = await asyncio.start_server(serve, "127.0.0.1", 0)
    port = server.sockets[0].getsockname()[1]
    bus, node = _node()
    el = ET.Element("Bridge", TcpAddress=f"tcp://127.0.0.1:{port}", Server="false")
    ET.SubElement(el, "SubscribeToMessage", MessageType="afrl.cmasi.KeyValuePair")
    bridge = LmcpObjectNetworkTcpBridge(node, el, BridgeOptions())
    node.add_bridge(bridge)
    await bridge.start()
    while not bridge.connected:  # connected: measure the sending, not the first connect
        await asyncio.sleep(0.001)
    start = time.perf_counter()
    for k in range(n):
        bus.publish(_message(k), sender="bench")
        if k % 500 == 499:
            await asyncio.sleep(0)  # let the server side read, as the live loop would
    await asyncio.wait_for(done.wait(), TIMEOUT_S)
    seconds = time.perf_counter() - start
    await bridge.stop()
    server.close()
    await server.wait_closed()
    return Throughput("export: bus -> client bridge -> plain server", got, seconds, framed)


async def _write_frames(port: int, n: int, done: asyncio.Event) -> tuple[float, int]:
    """A plain client writes N prebuilt AMASE-style frames to PORT; the clock runs until
    ``done``. Returns the seconds and the framed bytes."""
    frames = [frame(wrap(_message(k)).encode()) for k in range(n)]
    _reader, writer = await asyncio.open_connection("127.0.0.1", port)
    start = time.perf_counter()
    for k, data in enumerate(frames):
        writer.write(data)
        if k % 500 == 499:
            await writer.drain()
    await writer.drain()
    await asyncio.wait_for(done.wait(), TIMEOUT_S)
    seconds = time.perf_counter() - start
    writer.close()
    return seconds, sum(map(len, frames))


async def _import(n: int) -> Throughput:
    """Plain client writing AMASE-style frames -> server bridge -> bus."""
    bus, node = _node()
    arrived = 0
    done = asyncio.Event()

    def count(_env) -> None:
        nonlocal arrived
        arrived += 1
        if arrived >= n:
            done.set()

    el = ET.Element("Bridge", TcpAddress="tcp://*:0", Server="true")
    bridge = LmcpObjectNetworkTcpBridge(node, el, BridgeOptions(bind_address="127.0.0.1"))
    node.add_bridge(bridge)
    await bridge.start()
    bus.observers.append(count)
    seconds, framed = await _write_frames(bridge.port, n, done)
    await bridge.stop()
    return Throughput("import: plain client -> server bridge -> bus", arrived, seconds, framed)


async def _raw(n: int) -> Throughput:
    """The reference: the same frames, already built, from a plain client to a plain server
    reading them by length: what loopback and the frame reader alone cost."""
    got = 0
    done, ended = asyncio.Event(), asyncio.Event()

    async def serve(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        nonlocal got
        frames = SentinelReader()
        while chunk := await reader.read(65536):
            got += len(frames.feed(chunk))
            if got >= n:
                done.set()
        writer.close()
        ended.set()

    server = await asyncio.start_server(serve, "127.0.0.1", 0)
    port = server.sockets[0].getsockname()[1]
    seconds, framed = await _write_frames(port, n, done)
    await asyncio.wait_for(ended.wait(), TIMEOUT_S)  # the server side has read to the end
    server.close()
    await server.wait_closed()
    return Throughput("reference: prebuilt frames, plain sockets", got, seconds, framed)


def bridge_throughput(n: int = FRAMES) -> list[Throughput]:
    """Both directions through a TcpBridge on loopback, N small frames each, and the plain-socket
    reference (last)."""

    async def both() -> list[Throughput]:
        return [await _export(n), await _import(n), await _raw(n)]

    return asyncio.run(both())


def bridge_section(n: int = FRAMES) -> list[str]:
    """Printable lines for tools/bench/lmcp.py."""
    results = bridge_throughput(n)
    size = len(frame(wrap(_message(n - 1)).encode()))
    *bridged, reference = results
    lines = [f"TCP bridge throughput on loopback (KeyValuePair frames of ~{size} bytes):"]
    lines += [r.line() for r in results]
    lines += [
        f"  {r.direction.split(':')[0]} / reference: {r.per_second / reference.per_second:.2f}"
        for r in bridged
    ]
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=FRAMES, help=f"frames each way ({FRAMES})")
    args = ap.parse_args(argv)
    for line in bridge_section(args.frames):
        print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
