"""OpenUxAS's sentinel-framed stream (spec §3): how envelopes travel over TCP and Zyre whispers.

    "+=+=+=+=" size "#@#@#@#@" payload "!%!%!%!%" checksum "?^?^?^?^"

OpenUxAS's own reader hunts for the markers, so a payload holding a marker loses its frame; we
read by length instead (spec §3.4), which accepts every frame either original accepts.

Resynchronisation: every start marker in the stream is a candidate frame, parsed by length on
its own. A candidate that goes wrong (bad digits, a marker missing where the size says it must
be, a wrong byte sum, a size over ``max_payload``) is dropped, and the next start marker after
its own start is tried. The earliest candidate that completes wins and the candidates inside it
are forgotten, so a marker inside a payload never costs the frame. One more rule keeps a bogus
header (garbage claiming a large size) from holding the stream back: if a later candidate
completes while an earlier one still waits for bytes, the later one is delivered and the earlier
one dropped. The price is that a frame split across reads whose payload itself holds a complete,
valid frame loses to that inner frame; real LMCP traffic never carries one.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass

import numpy as np

START = b"+=+=+=+="
SIZE_END = b"#@#@#@#@"
PAYLOAD_END = b"!%!%!%!%"
FRAME_END = b"?^?^?^?^"
MARKER_LEN = 8
MAX_DIGITS = 10  # OpenUxAS parses both numbers as int: anything longer is no frame of theirs
CHECKSUM_MASK = 0xFFFFFFFF  # OpenUxAS sums into a uint32
OPENUXAS_TCP_CHUNK = 8192  # frames to OpenUxAS's TCP bridge should stay below this
_NUMPY_SUM_FROM = 512  # below this a plain sum() is faster than building an array

# Candidate states, in stream order.
_SIZE, _SIZE_END, _PAYLOAD, _PAYLOAD_END, _CHECKSUM, _FRAME_END, _VALID, _FAILED = range(8)
_MARKERS = {_SIZE_END: SIZE_END, _PAYLOAD_END: PAYLOAD_END, _FRAME_END: FRAME_END}
_NAMES = {_SIZE_END: "size", _PAYLOAD_END: "payload", _FRAME_END: "checksum"}


def _byte_sum(data: bytes | bytearray, start: int, stop: int) -> int:
    if stop - start < _NUMPY_SUM_FROM:
        return sum(data[start:stop])
    view = np.frombuffer(data, dtype=np.uint8, count=stop - start, offset=start)
    return int(view.sum(dtype=np.uint64))


def frame(payload: bytes | bytearray | memoryview) -> bytes:
    """One frame around one envelope: decimal size, decimal unsigned byte sum, no padding.
    Send it with a single write: AMASE's reader loses frames whose markers arrive split."""
    payload = bytes(payload)
    checksum = _byte_sum(payload, 0, len(payload)) & CHECKSUM_MASK
    return b"".join(
        (
            START,
            str(len(payload)).encode("ascii"),
            SIZE_END,
            payload,
            PAYLOAD_END,
            str(checksum).encode("ascii"),
            FRAME_END,
        )
    )


@dataclass(slots=True, eq=False)
class _Candidate:
    """A start marker at stream offset ``start`` and how far parsing it by length has got."""

    start: int
    pos: int  # stream offset of the next byte to look at
    state: int = _SIZE
    number_start: int = 0  # where the digits being read began
    matched: int = 0  # bytes of the current marker seen so far
    size: int = 0
    payload_start: int = 0
    remaining: int = 0  # payload bytes still to come
    total: int = 0  # byte sum of the payload so far
    checksum: int = 0
    end: int = 0  # stream offset just past the frame, once valid
    error: str = ""
    silent: bool = False  # a failure that is no dropped frame (one of a run of start markers)


class SentinelReader:
    """Turns a byte stream cut anywhere into the payloads of its valid frames, in order.

    Work is linear in the bytes fed for an honest stream; what is held between calls is at most
    one frame's bytes (never more than ``max_payload`` plus its markers) and a 7-byte tail.
    """

    def __init__(self, max_payload: int = 16 * 1024 * 1024) -> None:
        if max_payload < 0:
            raise ValueError(f"SentinelReader: max_payload {max_payload} is negative")
        self.max_payload = max_payload
        self.dropped = 0
        self.skipped_bytes = 0
        self.last_error: str | None = None
        self._buf = bytearray()
        self._base = 0  # stream offset of _buf[0]
        self._scan = 0  # stream offset where the next search for a start marker begins
        self._accounted = 0  # stream bytes before this were delivered or counted as skipped
        self._live: list[_Candidate] = []  # by start; after feed() only waiting ones remain
        self._failed: list[tuple[int, str]] = []  # failures not yet known to be real drops

    @property
    def buffered(self) -> int:
        """Bytes held for a frame still incomplete (or a possible start marker's first part)."""
        return len(self._buf)

    def feed(self, chunk: bytes | bytearray | memoryview) -> list[bytes]:
        """Add the next bytes of the stream; return the payloads of the frames they complete."""
        self._buf += chunk
        end = self._base + len(self._buf)
        self._spawn(end)
        self._advance(end)
        payloads = self._resolve()
        self._trim()
        return payloads

    # -- the three passes -------------------------------------------------------------------

    def _spawn(self, end: int) -> None:
        """A candidate at every start marker not searched before."""
        buf, base = self._buf, self._base
        i = buf.find(START, self._scan - base)
        while i >= 0:
            at = base + i + MARKER_LEN
            self._live.append(_Candidate(start=base + i, pos=at, number_start=at))
            i = buf.find(START, i + 1)
        self._scan = max(self._scan, end - (MARKER_LEN - 1))

    def _advance(self, end: int) -> None:
        """Parse every candidate as far as the bytes go; forget those inside a complete frame."""
        kept: list[_Candidate] = []
        valid_end = -1
        for c in self._live:
            if c.start < valid_end:
                continue
            if c.state != _VALID:
                self._step(c, end)
            if c.state == _VALID:
                valid_end = c.end
            if c.state == _FAILED:
                if not c.silent:
                    bisect.insort(self._failed, (c.start, c.error))
            else:
                kept.append(c)
        self._live = kept

    def _resolve(self) -> list[bytes]:
        """Deliver complete frames, dropping the candidates in front of each."""
        payloads: list[bytes] = []
        live = self._live
        done = 0  # live[:done] are delivered or abandoned
        while True:
            at = next((k for k in range(done, len(live)) if live[k].state == _VALID), None)
            if at is None:
                break
            frame_ = live[at]
            for waiting in live[done:at]:
                bisect.insort(
                    self._failed,
                    (
                        waiting.start,
                        f"frame at stream byte {waiting.start}: abandoned, a complete frame "
                        f"at byte {frame_.start} lies inside the {waiting.size} bytes it claims",
                    ),
                )
            done = at + 1
            self._commit_failures(frame_.start)
            self._forget_failures(frame_.end)
            self.skipped_bytes += frame_.start - self._accounted
            self._accounted = frame_.end
            self._scan = max(self._scan, frame_.end)
            p = frame_.payload_start - self._base
            payloads.append(bytes(self._buf[p : p + frame_.size]))
        del live[:done]
        self._commit_failures(live[0].start if live else None)
        return payloads

    def _trim(self) -> None:
        """Let go of bytes no frame can use any more, counting those that were no frame."""
        keep_from = min(self._live[0].start, self._scan) if self._live else self._scan
        if keep_from > self._accounted:
            self.skipped_bytes += keep_from - self._accounted
            self._accounted = keep_from
        cut = keep_from - self._base
        if cut > 0:
            del self._buf[:cut]
            self._base = keep_from

    # -- failures ---------------------------------------------------------------------------

    def _commit_failures(self, before: int | None) -> None:
        """Failures in front of ``before`` (all when None) can no longer be inside a frame."""
        failed = self._failed
        k = len(failed) if before is None else bisect.bisect_left(failed, (before, ""))
        if k:
            self.dropped += k
            self.last_error = failed[k - 1][1]
            del failed[:k]

    def _forget_failures(self, before: int) -> None:
        """Failures that started inside a delivered frame were markers in its payload."""
        k = bisect.bisect_left(self._failed, (before, ""))
        del self._failed[:k]

    # -- one candidate ----------------------------------------------------------------------

    def _fail(self, c: _Candidate, problem: str, *, silent: bool = False) -> None:
        c.state = _FAILED
        c.error = f"frame at stream byte {c.start}: {problem}"
        c.silent = silent

    def _step(self, c: _Candidate, end: int) -> None:
        buf, base = self._buf, self._base
        while c.pos < end:
            state = c.state
            if state in (_SIZE, _CHECKSUM):
                if not self._read_number(c, end):
                    return
            elif state == _PAYLOAD:
                take = min(c.remaining, end - c.pos)
                i = c.pos - base
                c.total += _byte_sum(buf, i, i + take)
                c.remaining -= take
                c.pos += take
                if c.remaining == 0:
                    c.state = _PAYLOAD_END
            else:
                marker = _MARKERS[state]
                take = min(MARKER_LEN - c.matched, end - c.pos)
                i = c.pos - base
                if buf[i : i + take] != marker[c.matched : c.matched + take]:
                    self._fail(c, f"no {marker.decode()} after the {_NAMES[state]}")
                    return
                c.matched += take
                c.pos += take
                if c.matched == MARKER_LEN:
                    c.matched = 0
                    self._marker_done(c)
                    if c.state in (_VALID, _FAILED):
                        return

    def _marker_done(self, c: _Candidate) -> None:
        if c.state == _SIZE_END:
            c.remaining = c.size
            c.payload_start = c.pos
            c.state = _PAYLOAD if c.size else _PAYLOAD_END
        elif c.state == _PAYLOAD_END:
            c.state = _CHECKSUM
            c.number_start = c.pos
        else:
            c.end = c.pos
            total = c.total & CHECKSUM_MASK
            if total != c.checksum:
                self._fail(c, f"checksum {c.checksum} but the payload's bytes sum to {total}")
            else:
                c.state = _VALID

    def _read_number(self, c: _Candidate, end: int) -> bool:
        """Read the size or checksum digits; False when the candidate waits or failed."""
        buf, base = self._buf, self._base
        what = "size" if c.state == _SIZE else "checksum"
        j = c.pos - base
        stop = min(end, c.number_start + MAX_DIGITS + 1) - base
        while j < stop and 48 <= buf[j] <= 57:
            j += 1
        c.pos = base + j
        digits = c.pos - c.number_start
        if digits > MAX_DIGITS:
            self._fail(c, f"{what} has more than {MAX_DIGITS} digits")
            return False
        if c.pos == end:
            return False
        if digits == 0:
            # '+' right after a start marker: a longer run of them, whose last one is the start
            self._fail(c, f"{what} is empty", silent=c.state == _SIZE and buf[j] == START[0])
            return False
        value = int(buf[c.number_start - base : j])
        if c.state == _SIZE:
            if value > self.max_payload:
                self._fail(c, f"size {value} is over the {self.max_payload}-byte limit")
                return False
            c.size = value
            c.state = _SIZE_END
        else:
            c.checksum = value
            c.state = _FRAME_END
        return True
