"""A ZRE (Zyre) node held to one network interface, on top of zeromq-pyre's threads.

pyre 0.3.4 picks the first non-loopback IPv4 interface for its UDP beacon, binds its inbox on every
interface (``tcp://*``) and ignores ``set_interface``. A UxAS cfg names the interface
(``NetworkDevice``), and our tests must stay on loopback, so this module keeps pyre's node and
peer machinery (HELLO/WHISPER/PING, sequences, expiry) and replaces the two places that choose
an address: the beacon (:class:`InterfaceBeacon`, bound to and sending to the interface's
broadcast address) and the inbox (:class:`InterfaceNode`, bound to the interface's address and
advertised with it). :class:`ZreNode` is the small front end the Zyre bridge drives: it lives
in the caller's thread and is polled without blocking, so the bus is only touched from there.
"""

from __future__ import annotations

import ipaddress
import json
import logging
import socket
import struct
import threading
import uuid
from collections import Counter
from dataclasses import dataclass, field

import zmq
from pyre import zhelper
from pyre.pyre_node import PyreNode
from pyre.zactor import ZActor
from pyre.zbeacon import ZBeacon

ZRE_DISCOVERY_PORT = 5670  # Zyre's default UDP beacon port, as OpenUxAS uses it
BEACON_VERSION = 1
BEACON = struct.Struct("!3sB16sH")  # "ZRE", version, sender UUID, mailbox port (0: leaving)
TERM_WAIT_S = 2.0
PIPE_HWM = 100_000  # messages queued between our thread and pyre's (pyre's own pipes hold 1000)

# pyre reports through the logging module; without a handler Python would print its warnings
# (a peer "isn't ready", an unknown leaving peer) raw on stderr, outside our one-line events.
logging.getLogger("pyre").addHandler(logging.NullHandler())


class ZreInterfaceError(ValueError):
    """The named interface does not exist or has no IPv4 address."""


@dataclass(frozen=True, slots=True)
class InterfaceAddress:
    """The IPv4 side of one interface: where the inbox binds and where beacons go."""

    name: str
    address: str
    netmask: str
    broadcast: str

    @property
    def is_loopback(self) -> bool:
        return ipaddress.IPv4Address(self.address).is_loopback


def interface_address(name: str) -> InterfaceAddress:
    """The IPv4 address, netmask and broadcast address of interface ``name``; no fallback to
    another interface, since beacons on the wrong network would find the wrong peers."""
    try:
        socket.if_nametoindex(name)
    except OSError:
        raise ZreInterfaceError(f"network interface {name!r} does not exist") from None
    for entry in zhelper.get_ifaddrs():
        ipv4 = entry.get(name, {}).get(socket.AF_INET)
        if ipv4 and ipv4.get("addr") and ipv4.get("netmask"):
            addr, mask = str(ipv4["addr"]), str(ipv4["netmask"])
            net = ipaddress.ip_interface(f"{addr}/{mask}").network
            return InterfaceAddress(name, addr, mask, str(net.broadcast_address))
    raise ZreInterfaceError(f"network interface {name!r} has no IPv4 address")


@dataclass
class BeaconLog:
    """What the beacon thread did, readable from the bridge's thread (for stats and tests)."""

    bound: tuple[str, int] | None = None
    sent: Counter = field(default_factory=Counter)  # (host, port) -> beacons sent there
    received: int = 0
    error: str | None = None
    lock: threading.Lock = field(default_factory=threading.Lock)

    def note_sent(self, host: str, port: int) -> None:
        with self.lock:
            self.sent[(host, port)] += 1

    def destinations(self) -> set[tuple[str, int]]:
        with self.lock:
            return set(self.sent)


class DaemonActor(ZActor):
    """pyre's actor (a thread plus a PAIR pipe) on a daemon thread: a run that ends without
    stopping its bridge (an exception, a failed test) must not hang the process at exit."""

    def __init__(self, ctx, actor, *args) -> None:
        self.tag = self.ZACTOR_TAG
        self.ctx = ctx
        self.pipe, self.shim_pipe = zhelper.zcreate_pipe(ctx, hwm=PIPE_HWM)
        self.shim_handler = actor
        self.shim_args = (ctx, self.shim_pipe, *args)
        self.shim_kwargs = {}
        self.is_running = False
        self.thread = threading.Thread(target=self.run, name=f"zre-{actor.__name__}", daemon=True)
        self.thread.start()
        self.pipe.wait()  # the actor has set itself up


class InterfaceBeacon(ZBeacon):
    """pyre's UDP beacon actor, bound to one interface's broadcast address instead of the first
    non-loopback interface pyre would pick. Runs in its own thread (ZActor)."""

    def __init__(self, ctx, pipe, interface: InterfaceAddress, log: BeaconLog) -> None:
        self._interface = interface
        self._log = log
        super().__init__(ctx, pipe)  # runs the actor loop until $TERM

    def _prepare_socket(self) -> None:
        iface = self._interface
        self.address = ipaddress.IPv4Address(iface.address)
        net = ipaddress.ip_interface(f"{iface.address}/{iface.netmask}").network
        self.network_address = net.network_address
        self.broadcast_address = ipaddress.IPv4Address(iface.broadcast)
        self.interface_name = iface.name

    def prepare_udp(self) -> None:
        """Bind to the broadcast address (Linux delivers broadcasts to sockets bound there), with
        address and port reuse so several nodes on one host all hear every beacon."""
        self._prepare_socket()
        sock = self.udpsock
        try:
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            if hasattr(socket, "SO_REUSEPORT"):
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
            sock.bind((str(self.broadcast_address), self.port_nbr))
            self._log.bound = sock.getsockname()
        except OSError as exc:
            self._log.error = f"beacon socket on {self.broadcast_address}:{self.port_nbr}: {exc}"

    def handle_pipe(self) -> None:
        super().handle_pipe()
        if self.transmit and len(self.transmit) == BEACON.size:
            if BEACON.unpack(self.transmit)[3] == 0:
                self.send_beacon()  # the leaving beacon goes out before $TERM can stop us

    def handle_udp(self) -> None:
        self._log.received += 1
        super().handle_udp()

    def send_beacon(self) -> None:
        host = str(self.broadcast_address)
        try:
            self.udpsock.sendto(self.transmit, (host, self.port_nbr))
            self._log.note_sent(host, self.port_nbr)
        except OSError as exc:  # network down: keep trying, as Zyre does
            self._log.error = f"beacon to {host}:{self.port_nbr}: {exc}"


class InterfaceNode(PyreNode):
    """pyre's node actor with the inbox bound to, and advertised at, the interface's address.
    A malformed message or beacon from a stray peer is counted, never the end of the thread."""

    def __init__(
        self,
        ctx,
        pipe,
        outbox,
        interface: InterfaceAddress,
        beacon_log: BeaconLog,
        discovery_port: int,
    ) -> None:
        self._interface = interface
        self._beacon_log = beacon_log
        self._discovery_port = discovery_port
        self.faults = 0
        super().__init__(ctx, pipe, outbox)  # runs the actor loop until $TERM
        for peer in list(self.peers.values()):
            peer.disconnect()  # close every socket of this thread, so the context can end
        self.inbox.close(linger=0)

    def start(self) -> None:
        iface = self._interface
        self.beacon_port = self._discovery_port
        self.beacon = DaemonActor(self._ctx, InterfaceBeacon, iface, self._beacon_log)
        self.beacon.send_unicode("CONFIGURE", zmq.SNDMORE)
        self.beacon.send(struct.pack("I", self._discovery_port))
        self.beacon.recv_unicode()  # the beacon's address: ours, by construction
        self.port = self.inbox.bind_to_random_port(f"tcp://{iface.address}")
        self.bound = True
        self.endpoint = f"tcp://{iface.address}:{self.port}"
        self.beacon.send_unicode("PUBLISH", zmq.SNDMORE)
        self.beacon.send(BEACON.pack(b"ZRE", BEACON_VERSION, self.identity.bytes, self.port))
        self.beacon.send_unicode("SUBSCRIBE", zmq.SNDMORE)
        self.beacon.send(b"ZRE")
        self.beacon_socket = self.beacon.resolve()
        self.poller.register(self.beacon_socket, zmq.POLLIN)
        self.poller.register(self.inbox, zmq.POLLIN)

    def recv_peer(self) -> None:
        try:
            super().recv_peer()
        except Exception:  # a malformed ZRE message from some peer: drop it, keep the node
            self.faults += 1

    def recv_beacon(self) -> None:
        try:
            super().recv_beacon()
        except Exception:  # a short or garbled beacon that starts with "ZRE"
            self.faults += 1


@dataclass(frozen=True, slots=True)
class ZreEvent:
    """One event from the node: ENTER (with headers), EXIT, WHISPER (with frames), ..."""

    kind: str
    peer: uuid.UUID
    name: str
    headers: dict[str, str] = field(default_factory=dict)
    endpoint: str = ""
    frames: tuple[bytes, ...] = ()


class ZreNode:
    """Front end of one :class:`InterfaceNode`: set headers, start, whisper, poll events, stop.
    Everything here is called from one thread (the asyncio loop's)."""

    def __init__(
        self,
        name: str,
        interface: InterfaceAddress,
        discovery_port: int = ZRE_DISCOVERY_PORT,
    ) -> None:
        self.name = name
        self.interface = interface
        self.discovery_port = discovery_port
        self.beacon_log = BeaconLog()
        self.whispers_dropped = 0
        self._ctx = zmq.Context()
        self._events, self._outbox = zhelper.zcreate_pipe(self._ctx, hwm=PIPE_HWM)
        self._actor = DaemonActor(
            self._ctx, InterfaceNode, self._outbox, interface, self.beacon_log, discovery_port
        )
        self._actor.send_unicode("SET NAME", zmq.SNDMORE)
        self._actor.send_unicode(name)
        self._running = False

    def set_header(self, key: str, value: str) -> None:
        self._actor.send_multipart([b"SET HEADER", key.encode(), value.encode()])

    def start(self) -> None:
        self._actor.send_unicode("START")
        self._actor.resolve().wait()
        self._running = True

    def uuid(self) -> uuid.UUID:
        self._actor.send_unicode("UUID")
        return uuid.UUID(bytes=self._actor.recv())

    def endpoint(self) -> str:
        self._actor.send_unicode("ENDPOINT")
        return self._actor.recv_unicode()

    def whisper(self, peer: uuid.UUID, content: bytes) -> bool:
        """Queue one single-frame WHISPER; False (and counted) if the node's pipe is full."""
        try:
            self._actor.send_multipart([b"WHISPER", peer.bytes, content], flags=zmq.NOBLOCK)
            return True
        except zmq.Again:
            self.whispers_dropped += 1
            return False

    def poll(self, limit: int = 1000) -> list[ZreEvent]:
        """Every event waiting now (up to ``limit``), without blocking."""
        out: list[ZreEvent] = []
        while len(out) < limit:
            try:
                frames = self._events.recv_multipart(flags=zmq.NOBLOCK)
            except zmq.Again:
                break
            event = _event(frames)
            if event is not None:
                out.append(event)
        return out

    def stop(self) -> None:
        """Leave politely (a port-0 beacon tells peers at once), then end both threads."""
        if self._running:
            self._running = False
            self._actor.send_unicode("STOP")
            self._actor.resolve().wait()
        self._actor.destroy()  # waits for the node thread, which closes its own sockets
        self._events.close(linger=0)
        self._outbox.close(linger=0)
        # Every socket is closed by now; should pyre have left one open (a peer socket that
        # outlived its peer), ending the context would wait forever, so it ends aside.
        ending = threading.Thread(target=self._ctx.term, name="zre-context-term", daemon=True)
        ending.start()
        ending.join(TERM_WAIT_S)


def _event(frames: list[bytes]) -> ZreEvent | None:
    if len(frames) < 3:
        return None
    kind = frames[0].decode("utf-8", "replace")
    try:
        peer = uuid.UUID(bytes=frames[1])
    except ValueError:
        return None
    name = frames[2].decode("utf-8", "replace")
    if kind == "ENTER" and len(frames) >= 5:
        try:
            headers = json.loads(frames[3])
        except ValueError:
            headers = {}
        if not isinstance(headers, dict):
            headers = {}
        clean = {str(k): str(v) for k, v in headers.items()}
        return ZreEvent(kind, peer, name, clean, frames[4].decode("utf-8", "replace"))
    if kind == "WHISPER":
        return ZreEvent(kind, peer, name, frames=tuple(frames[3:]))
    return ZreEvent(kind, peer, name)
