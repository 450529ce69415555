"""One vehicle's UDP MAVLink link: a loopback socket of its own, MAVLink 2 framing by pymavlink,
sending to the ground station's port and answering whoever talks to it. Bad input is counted and
dropped, never raised. With a signing key every message sent is signed and only messages signed
with that key (new, not replayed) are taken in."""

from __future__ import annotations

import os
import socket
from dataclasses import dataclass

from vehicles.signing import MessageSigner

os.environ["MAVLINK20"] = "1"
from pymavlink.dialects.v20 import ardupilotmega as mavlink  # noqa: E402

LOOPBACK = "127.0.0.1"
MAX_PEERS = 8
MAV_COMP_ID_AUTOPILOT1 = 1


@dataclass
class LinkStats:
    """Counters a test or an operator can read."""

    rx_datagrams: int = 0
    rx_messages: int = 0
    rx_bad: int = 0  # bad prefix, bad CRC, unknown message id, undecodable payload
    rx_truncated: int = 0  # datagrams that ended inside a message
    rx_foreign: int = 0  # datagrams from a non-loopback address (dropped)
    rx_rejected: int = 0  # failed the signing check: unsigned, wrong key, replayed, stale
    tx_messages: int = 0
    tx_errors: int = 0


class Link:
    """Non-blocking UDP endpoint bound to 127.0.0.1:port (0 = any free port)."""

    def __init__(
        self,
        sysid: int,
        gcs_port: int,
        port: int = 0,
        gcs_host: str = LOOPBACK,
        signing_key: bytes | None = None,
    ) -> None:
        if gcs_host not in (LOOPBACK, "localhost"):
            raise ValueError(f"the sim talks to loopback only, not {gcs_host}")
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        self.sock.bind((LOOPBACK, port))
        self.sock.setblocking(False)
        self.port = self.sock.getsockname()[1]
        self.gcs = (LOOPBACK, gcs_port)
        self.peers: list[tuple[str, int]] = [self.gcs]
        self.mav = mavlink.MAVLink(self, sysid, MAV_COMP_ID_AUTOPILOT1)
        self.mav.robust_parsing = True
        self.signer: MessageSigner | None = None
        if signing_key is not None:
            self.signer = MessageSigner(signing_key)
            self.signer.install(self.mav)
        self.stats = LinkStats()

    # pymavlink writes packed messages here (MAVLink.send -> file.write).
    def write(self, buf: bytes) -> None:
        """Send one packed message to every known peer."""
        for peer in self.peers:
            try:
                self.sock.sendto(buf, peer)
            except OSError:
                self.stats.tx_errors += 1  # e.g. ECONNREFUSED from an ICMP of a past send

    def send(self, msg: mavlink.MAVLink_message) -> None:
        """Pack and send a message (sequence numbers handled by pymavlink)."""
        if self.signer is not None:
            self.signer.advance(self.mav)
        self.mav.send(msg)
        self.stats.tx_messages += 1

    def receive(self, limit: int = 256) -> list[tuple[mavlink.MAVLink_message, tuple[str, int]]]:
        """Every message waiting on the socket (at most limit datagrams), with its sender."""
        out = []
        for _ in range(limit):
            try:
                data, addr = self.sock.recvfrom(65535)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                continue  # ICMP port unreachable reported on a later recv
            self.stats.rx_datagrams += 1
            if addr[0] != LOOPBACK:
                self.stats.rx_foreign += 1
                continue
            good = False
            for msg in self._parse(data):
                if msg.get_type() == "BAD_DATA":
                    if getattr(msg, "reason", "") == "Invalid signature":
                        self.stats.rx_rejected += 1
                    else:
                        self.stats.rx_bad += 1
                    continue
                self.stats.rx_messages += 1
                good = True
                out.append((msg, addr))
            if good and addr not in self.peers and len(self.peers) < MAX_PEERS:
                self.peers.append(addr)
        return out

    def _parse(self, data: bytes) -> list:
        mav = self.mav
        try:
            msgs = mav.parse_buffer(data) or []
        except Exception:  # any decoder failure is bad input, never a crash
            msgs = []
            self.stats.rx_bad += 1
        if mav.buf_len() > 0:
            # A datagram carries whole messages; leftovers are a truncated packet. Drop them so
            # they cannot swallow the start of the next datagram.
            self.stats.rx_truncated += 1
            mav.buf = bytearray()
            mav.buf_index = 0
            mav.expected_length = mavlink.HEADER_LEN_V1 + 2
        return msgs

    def fileno(self) -> int:
        """The socket's descriptor, for select()."""
        return self.sock.fileno()

    def close(self) -> None:
        """Close the socket."""
        self.sock.close()
