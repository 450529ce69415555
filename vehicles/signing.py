"""MAVLink 2 message signing with one shared secret key, as the MAVLink spec describes it: the key
file, and a checker pymavlink calls for every signed packet it receives.

pymavlink frames, signs and verifies; what this module adds is the order of the checks. pymavlink's
own check records a packet's timestamp before it has verified the signature, so a single forged
packet carrying a far-future timestamp would make every genuine packet of that stream look like a
replay. Here the signature is verified first and only a genuine packet moves a stream's clock on.

Public API:
    read_key(path) -> bytes         32-byte key from a file: 64 hex digits are the key itself,
                                    any other text is a passphrase hashed with SHA-256 (what
                                    MAVProxy's `signing setup` and QGroundControl do);
                                    SigningKeyError (a ValueError) naming the file otherwise
    read_key_option(path | None)    read_key for an optional --signing-key: None without a file
    key_from_text(text) -> bytes    the same rule for a string
    timestamp_now(now_s) -> int     the signing clock: 10 us ticks since 2015-01-01 UTC
    MessageSigner(key, link_id=0, clock=time.time)
        .install(mav)               sign everything ``mav`` sends, accept only packets signed
                                    with the key (RADIO_STATUS may come unsigned, per the spec)
        .advance(mav)               move the outgoing timestamp up to the wall clock; call before
                                    each send so a restarted sender never reuses old timestamps
        .stats                      SigningStats: good, unsigned, bad_signature, replayed, stale
        .last_rejection             why the last packet was turned away ("unsigned", "wrong key",
                                    "replayed", "stale")
"""

from __future__ import annotations

import hashlib
import hmac
import re
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

SIGNING_EPOCH_S = 1420070400  # 2015-01-01T00:00:00Z
TICKS_PER_S = 100_000
NEW_STREAM_WINDOW = 60 * TICKS_PER_S  # a new stream may start at most one minute in the past
SIGNATURE_BLOCK_LEN = 13  # link id (1) + timestamp (6) + signature (6)
MSG_ID_RADIO_STATUS = 109  # inserted unsigned by radios; the spec lets it through
MAX_STREAMS = 256
HEX_KEY = re.compile(r"^[0-9a-fA-F]{64}$")


class SigningKeyError(ValueError):
    """A key file that cannot be read or holds no key."""


def key_from_text(text: str) -> bytes:
    """64 hex digits -> those 32 bytes; any other non-empty text -> SHA-256 of it."""
    text = text.strip()
    if not text:
        raise SigningKeyError("empty signing key")
    if HEX_KEY.match(text):
        return bytes.fromhex(text)
    return hashlib.sha256(text.encode()).digest()


def read_key(path: str | Path) -> bytes:
    """The signing key held in ``path`` (see key_from_text)."""
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise SigningKeyError(f"signing key {path}: {exc.strerror or exc}") from None
    try:
        return key_from_text(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise SigningKeyError(
            f"signing key {path}: not text (64 hex digits or a passphrase)"
        ) from None
    except SigningKeyError:
        raise SigningKeyError(f"signing key {path}: the file is empty") from None


def read_key_option(path: str | Path | None) -> bytes | None:
    """The key of an optional ``--signing-key FILE``; None when none was given."""
    return None if path is None else read_key(path)


def timestamp_now(now_s: float) -> int:
    """The MAVLink signing timestamp for a wall time in seconds."""
    return max(0, int((now_s - SIGNING_EPOCH_S) * TICKS_PER_S))


@dataclass
class SigningStats:
    """How incoming packets fared; every field but ``good`` counts a rejected packet (RADIO_STATUS
    let through unsigned is counted in ``unsigned_allowed``)."""

    good: int = 0
    unsigned: int = 0
    unsigned_allowed: int = 0
    bad_signature: int = 0  # signed, but not with this key (or altered on the way)
    replayed: int = 0  # timestamp not after the last one of its stream
    stale: int = 0  # a new stream starting more than a minute in the past

    @property
    def rejected(self) -> int:
        return self.unsigned + self.bad_signature + self.replayed + self.stale


class MessageSigner:
    """One key, one link id, the last timestamp of every stream (link id, sysid, compid) seen."""

    def __init__(
        self, key: bytes, link_id: int = 0, clock: Callable[[], float] = time.time
    ) -> None:
        if len(key) != 32:
            raise SigningKeyError(f"a MAVLink signing key is 32 bytes, not {len(key)}")
        if not 0 <= link_id <= 255:
            raise ValueError(f"link id {link_id} is not in 0..255")
        self.key = bytes(key)
        self.link_id = link_id
        self.clock = clock
        self.stats = SigningStats()
        self.streams: dict[tuple[int, int, int], int] = {}
        self._last_failed = False
        self.last_rejection = ""

    def install(self, mav: Any) -> None:
        """Make a pymavlink ``MAVLink`` sign what it sends and check what it receives."""
        signing = mav.signing
        signing.secret_key = self.key
        signing.link_id = self.link_id
        signing.sign_outgoing = True
        signing.allow_unsigned_callback = self._allow_unsigned
        self.advance(mav)
        mav.check_signature = self.check  # pymavlink's decode calls self.check_signature

    def advance(self, mav: Any) -> None:
        """Never send a timestamp behind the wall clock (pymavlink only counts up by one)."""
        mav.signing.timestamp = max(mav.signing.timestamp, timestamp_now(self.clock()))

    def check(self, msgbuf: bytearray, src_system: int, src_component: int) -> bool:
        """Whether a signed packet is genuine and new; called by pymavlink's decode."""
        self._last_failed = True
        block = bytes(msgbuf[-SIGNATURE_BLOCK_LEN:])
        link_id = block[0]
        stamp = int.from_bytes(block[1:7], "little")
        expected = hashlib.sha256(self.key + bytes(msgbuf[:-6])).digest()[:6]
        if not hmac.compare_digest(expected, block[7:]):
            self.stats.bad_signature += 1
            self.last_rejection = "wrong key"
            return False
        stream = (link_id, src_system, src_component)
        last = self.streams.get(stream)
        if last is not None and stamp <= last:
            self.stats.replayed += 1
            self.last_rejection = "replayed"
            return False
        if last is None and stamp + NEW_STREAM_WINDOW < timestamp_now(self.clock()):
            self.stats.stale += 1
            self.last_rejection = "stale"
            return False
        if last is None and len(self.streams) >= MAX_STREAMS:
            self.streams.pop(min(self.streams, key=self.streams.__getitem__))
        self.streams[stream] = stamp
        self._last_failed = False
        self.stats.good += 1
        return True

    def _allow_unsigned(self, _mav: Any, msg_id: int) -> bool:
        if self._last_failed:  # called after a failed check too: a bad signature stays rejected
            self._last_failed = False
            return False
        if msg_id == MSG_ID_RADIO_STATUS:
            self.stats.unsigned_allowed += 1
            return True
        self.stats.unsigned += 1
        self.last_rejection = "unsigned"
        return False
