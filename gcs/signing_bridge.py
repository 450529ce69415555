"""MAVLink 2 signing on the gcs's UDP links.

mavsdk 4.1 cannot sign: neither its Python binding nor its C library has a call to set a key. So
with a key, each udpin/udpout link runs through this bridge, in a thread of its own (so telemetry
does not wait for the gcs's asyncio loop to be idle):

    vehicles ⇄ outer socket (the URL's address) ⇄ bridge ⇄ one inner socket per vehicle ⇄ mavsdk

From a vehicle only packets signed with the key, and newer than the last of their stream, are
passed on, verbatim (mavsdk reads a signed packet without checking it). Unsigned, wrongly signed,
replayed and stale packets are dropped and counted by sysid, so the gcs never sees telemetry it
cannot trust. From mavsdk every packet is re-packed by pymavlink with its own sequence number,
system and component, and signed. Each vehicle address has its own inner socket, so mavsdk sees
every vehicle as a remote of its own, as it would without the bridge. For udpout, mavsdk itself
gets udpout to the inner socket, so it speaks first, as a udpout gcs must.

Public API:
    SigningBridge(url, key, link_id=0)   url: udpin://HOST:PORT or udpout://HOST:PORT
        .open() -> str       bind; the URL mavsdk should use (give it to mavsdk, then start())
        .start()             start the bridge thread
        .close()             stop the thread, close the sockets
        .stats               BridgeStats: passed, signed, unsignable, bad, rejected by sysid
        .signer              vehicles.signing.MessageSigner (its .stats count by reason)
        .rejections(sysid) -> str   "57 unsigned, 3 wrong key" or "" if none
    signing_url_error(url) -> str | None   why a URL cannot be signed through the bridge
"""

from __future__ import annotations

import logging
import os
import re
import selectors
import socket
import threading
from collections import Counter
from dataclasses import dataclass, field

from vehicles.signing import MessageSigner

os.environ["MAVLINK20"] = "1"
from pymavlink.dialects.v20 import ardupilotmega as mavlink  # noqa: E402

log = logging.getLogger(__name__)
UDP_URL = re.compile(r"^(udpin|udpout)://([A-Za-z0-9.\-]*):(\d{1,5})$")
LOOPBACK = "127.0.0.1"
MAX_REMOTES = 64
MAX_DATAGRAMS_PER_WAKE = 256
MARKER_V1, MARKER_V2 = 0xFE, 0xFD
POLL_S = 0.1  # how soon the thread sees close()


def signing_url_error(url: str) -> str | None:
    """None if the bridge can sign this link, else the reason."""
    if UDP_URL.match(url):
        return None
    return f"MAVLink URL {url}: signing works on udpin:// and udpout:// links only"


@dataclass
class BridgeStats:
    passed: int = 0  # packets from vehicles passed on to mavsdk
    signed: int = 0  # packets from mavsdk signed and sent to a vehicle
    unsignable: int = 0  # packets from mavsdk pymavlink cannot decode (so cannot re-sign)
    bad: int = 0  # undecodable packets from vehicles
    dropped_remotes: int = 0  # datagrams from more vehicle addresses than MAX_REMOTES
    foreign: int = 0  # datagrams on an inner socket from anyone but mavsdk (never signed)
    errors: int = 0  # datagrams whose handling failed unexpectedly (logged, dropped)
    rejected: dict[int, Counter] = field(default_factory=dict)  # sysid -> why -> count


class SigningBridge:
    """Signs what mavsdk sends and lets through to it only what is signed with the key."""

    def __init__(self, url: str, key: bytes, link_id: int = 0) -> None:
        m = UDP_URL.match(url)
        if m is None:
            raise ValueError(signing_url_error(url))
        self.url = url
        self.mode, self.host, self.port = m.group(1), m.group(2) or "0.0.0.0", int(m.group(3))
        self.signer = MessageSigner(key, link_id)
        self.rx = mavlink.MAVLink(None)  # vehicle packets: the signature is checked
        self.rx.robust_parsing = True
        self.tx = mavlink.MAVLink(None)  # re-packs mavsdk's packets, signed
        self.signer.install(self.rx)
        self.signer.install(self.tx)
        self.plain = mavlink.MAVLink(None)  # reads mavsdk's (unsigned) packets
        self.plain.robust_parsing = True
        self.stats = BridgeStats()
        self.outer: socket.socket | None = None
        self.inner: dict[tuple[str, int], socket.socket] = {}
        self.mavsdk_addr: dict[tuple[str, int], tuple[str, int]] = {}  # by vehicle address
        self.mavsdk_port = 0
        self._selector = selectors.DefaultSelector()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def open(self) -> str:
        """Bind the sockets; returns mavsdk's URL. Serving starts with start(), once mavsdk has
        bound its port: no inner socket is bound before that, so none can take the port that
        was free for mavsdk (vehicles' packets wait in the socket buffer meanwhile)."""
        self.outer = _udp_socket()
        if self.mode == "udpin":
            self.outer.bind((self.host, self.port))
        else:
            self.outer.bind((LOOPBACK if self.host in (LOOPBACK, "localhost") else "", 0))
        self._selector.register(self.outer, selectors.EVENT_READ, self._from_vehicles)
        if self.mode == "udpout":
            host = LOOPBACK if self.host == "localhost" else self.host
            inner = self._inner_for((socket.gethostbyname(host), self.port))
            assert inner is not None
            url = f"udpout://{LOOPBACK}:{inner.getsockname()[1]}"  # mavsdk's address learnt
        else:
            with _udp_socket() as probe:  # a free port for mavsdk's own udpin
                probe.bind((LOOPBACK, 0))
                self.mavsdk_port = probe.getsockname()[1]
            url = f"udpin://{LOOPBACK}:{self.mavsdk_port}"
        return url

    def start(self) -> None:
        """Serve the sockets in the bridge thread."""
        if self._thread is not None:
            return
        self._stop.clear()
        self._thread = threading.Thread(target=self._serve, name="gcs-signing", daemon=True)
        self._thread.start()

    def _serve(self) -> None:
        while not self._stop.is_set():
            for key, _ in self._selector.select(POLL_S):
                try:
                    key.data()
                except Exception as exc:  # one bad datagram must not end the link
                    self.stats.errors += 1
                    log.warning("signing bridge %s: datagram dropped: %s", self.url, exc)

    def close(self) -> None:
        """Stop the thread and close every socket."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5 * POLL_S + 1.0)
            self._thread = None
        for sock in [self.outer, *self.inner.values()]:
            if sock is not None:
                self._selector.unregister(sock)
                sock.close()
        self._selector.close()
        self.outer = None
        self.inner.clear()
        self.mavsdk_addr.clear()

    def rejections(self, sysid: int) -> str:
        """How many packets of ``sysid`` were dropped, by reason ("" if none)."""
        counts = self.stats.rejected.get(sysid)
        if not counts:
            return ""
        return ", ".join(f"{n} {why}" for why, n in sorted(counts.items()))

    # -- vehicles → mavsdk ------------------------------------------------------------------

    def _from_vehicles(self) -> None:
        assert self.outer is not None
        for _ in range(MAX_DATAGRAMS_PER_WAKE):
            try:
                data, addr = self.outer.recvfrom(65535)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:
                continue  # an ICMP error of an earlier send
            good = b"".join(self._verified(data))
            if not good:
                continue
            inner = self.inner.get(addr) or self._inner_for(addr)
            if inner is None:
                self.stats.dropped_remotes += 1
                continue
            mavsdk = self.mavsdk_addr.get(addr)
            if mavsdk is None:
                continue  # udpout: mavsdk has not spoken yet, so its address is unknown
            try:
                inner.sendto(good, mavsdk)
            except OSError:
                pass  # mavsdk not bound yet: like a lost datagram

    def _verified(self, data: bytes) -> list[bytes]:
        out = []
        for msg in _parse_datagram(self.rx, data):
            if msg.get_type() != "BAD_DATA":
                self.stats.passed += 1
                out.append(bytes(msg.get_msgbuf()))
            elif msg.reason == "Invalid signature":
                sysid = _sysid_of(bytes(msg.data))
                self.stats.rejected.setdefault(sysid, Counter())[self.signer.last_rejection] += 1
            else:
                self.stats.bad += 1
        return out

    def _inner_for(self, addr: tuple[str, int]) -> socket.socket | None:
        if len(self.inner) >= MAX_REMOTES:
            return None
        sock = _udp_socket()
        sock.bind((LOOPBACK, 0))
        if self.mode == "udpin":
            self.mavsdk_addr[addr] = (LOOPBACK, self.mavsdk_port)
        self.inner[addr] = sock
        self._selector.register(sock, selectors.EVENT_READ, lambda: self._from_mavsdk(addr, sock))
        return sock

    # -- mavsdk → vehicles ------------------------------------------------------------------

    def _from_mavsdk(self, addr: tuple[str, int], sock: socket.socket) -> None:
        for _ in range(MAX_DATAGRAMS_PER_WAKE):
            try:
                data, source = sock.recvfrom(65535)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:
                continue  # ECONNREFUSED before mavsdk bound its port
            known = self.mavsdk_addr.setdefault(addr, source)
            if source != known or source[0] != LOOPBACK:
                self.stats.foreign += 1  # only our mavsdk may have packets signed
                continue
            packets = [self._signed(msg) for msg in _parse_datagram(self.plain, data)]
            out = b"".join(p for p in packets if p)
            if out and self.outer is not None:
                try:
                    self.outer.sendto(out, addr)
                except OSError:
                    pass  # the vehicle is gone; mavsdk's watch will notice

    def _signed(self, msg: mavlink.MAVLink_message) -> bytes:
        if msg.get_type() == "BAD_DATA":
            self.stats.unsignable += 1
            return b""
        tx = self.tx
        tx.seq, tx.srcSystem, tx.srcComponent = (
            msg.get_seq(),
            msg.get_srcSystem(),
            msg.get_srcComponent(),
        )
        self.signer.advance(tx)
        self.stats.signed += 1
        return msg.pack(tx)


def _udp_socket() -> socket.socket:
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
    sock.setblocking(False)
    return sock


def _parse_datagram(mav: mavlink.MAVLink, data: bytes) -> list:
    """Every message in one datagram; a truncated tail is dropped, never carried over."""
    try:
        msgs = mav.parse_buffer(data) or []
    except Exception:  # any decoder failure is bad input
        msgs = [mavlink.MAVLink_bad_data(bytearray(data), "undecodable")]
    if mav.buf_len() > 0:
        mav.buf = bytearray()
        mav.buf_index = 0
        mav.expected_length = mavlink.HEADER_LEN_V1 + 2
    return msgs


def _sysid_of(packet: bytes) -> int:
    if len(packet) > 5 and packet[0] == MARKER_V2:
        return packet[5]
    if len(packet) > 3 and packet[0] == MARKER_V1:
        return packet[3]
    return 0
