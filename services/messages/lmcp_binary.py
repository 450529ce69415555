"""The LMCP binary encoding (shared/reference/lmcp-network.md §1) for every generated class.

``to_binary`` / ``from_binary`` handle one whole message: "LMCP", the uint32 size, the root object
(flag 01, series id, type id, version, fields) and the checksum. The per-class work lives in
services.messages.lmcp_binary_plan, compiled once per class from ``LMCP_FIELDS``.

Choices where the originals differ or leave room:
- strings go out as UTF-8 with the *byte* count (as C++). Received strings are cut at the first
  NUL (as C++) and decoded as UTF-8 with ``errors="replace"``: C++ keeps raw bytes, a ``str``
  cannot, and one odd byte should not cost the whole message. Send ASCII to be safe with AMASE.
- a bool byte is true when non-zero (as C++). An object flag must be 00 or 01: any other byte
  means the reader is misaligned, so it is an error, not C++'s "non-zero means present".
- null elements of variable arrays stay ``None`` (as LmcpGen Python; C++ drops them), and
  ``None`` in a required object field is packed as the null flag 00, which is legal LMCP.
- out-of-range values are refused on packing (C++ would clamp a long string or wrap an int).
- a ``char`` is one byte: "" is 00, otherwise one character U+0001..U+00FF.
"""

from __future__ import annotations

import struct

from services.messages.lmcp_binary_plan import (
    PREFIX,
    LmcpBinaryError,
    class_at,
    plan_for,
    series_id,
)
from services.messages.model import LmcpObject

__all__ = ["CONTROL", "LmcpBinaryError", "from_binary", "message_size", "series_id", "to_binary"]

CONTROL = b"LMCP"
_HEADER = struct.Struct(">4sI")  # control string, size of the root object (total - 12)
_U32 = struct.Struct(">I")
_ROOT_AT = _HEADER.size  # the root object's 01 flag
_FIELDS_AT = _ROOT_AT + 1 + PREFIX.size
_SMALLEST = _FIELDS_AT + _U32.size  # a root object without fields
_NUMPY_SUM_FROM = 4096  # bytes: above this numpy sums faster than the builtin sum()


def _byte_sum(data: bytes | bytearray | memoryview) -> int:
    """The LMCP checksum: every byte as 0..255, summed modulo 2^32."""
    if len(data) < _NUMPY_SUM_FROM:
        return sum(data) & 0xFFFFFFFF
    import numpy as np  # noqa: PLC0415 - only large messages need it

    return int(np.frombuffer(data, dtype=np.uint8).sum(dtype=np.uint64)) & 0xFFFFFFFF


# -- messages ---------------------------------------------------------------------------------
def to_binary(obj: LmcpObject) -> bytes:
    """One whole LMCP message: "LMCP", size, the root object (flag 01 + prefix), checksum."""
    if not isinstance(obj, LmcpObject):
        raise LmcpBinaryError(f"to_binary: {type(obj).__name__} is not an LMCP object")
    plan = plan_for(type(obj))
    buf = bytearray(b"LMCP\0\0\0\0")
    buf += plan.prefix
    try:
        plan.write(obj, buf)
    except RecursionError:
        raise LmcpBinaryError(f"{obj.LMCP_NAME}: objects nested too deeply (a cycle?)") from None
    _U32.pack_into(buf, 4, len(buf) - 8)
    buf += _U32.pack(_byte_sum(buf))
    return bytes(buf)


def message_size(header: bytes | bytearray | memoryview) -> int:
    """The total length of the message these (at least 8) bytes start, for stream readers."""
    if len(header) < 8:
        raise LmcpBinaryError(f"LMCP header: {len(header)} bytes, needs 8")
    control, size = _HEADER.unpack_from(header)
    if control != CONTROL:
        raise LmcpBinaryError(f"byte 0: control string {bytes(control)!r}, expected b'LMCP'")
    return size + 12


def from_binary(data: bytes | bytearray | memoryview, *, name: str = "<lmcp>") -> LmcpObject:
    """Exactly one LMCP message back into its object; a checksum of 0 is accepted unchecked."""
    if not isinstance(data, bytes | bytearray | memoryview):
        raise LmcpBinaryError(f"{name}: expected bytes, got {type(data).__name__}")
    try:
        return _read_message(bytes(data))
    except LmcpBinaryError as exc:
        raise LmcpBinaryError(f"{name}: {exc}") from None
    except RecursionError:
        raise LmcpBinaryError(f"{name}: objects nested too deeply") from None


def _read_message(data: bytes) -> LmcpObject:
    total, have = message_size(data), len(data)
    if have < total:
        raise LmcpBinaryError(f"truncated: the size field makes {total} bytes, have {have}")
    if have > total:
        raise LmcpBinaryError(f"{have - total} trailing bytes after the {total}-byte message")
    if total < _SMALLEST:
        raise LmcpBinaryError(f"size field {total - 12} is below the 15-byte object prefix")
    (stated,) = _U32.unpack_from(data, total - 4)
    if stated:
        summed = _byte_sum(memoryview(data)[: total - 4])
        if summed != stated:
            raise LmcpBinaryError(f"bad checksum: message says {stated}, its bytes sum to {summed}")
    body = data[: total - 4]
    flag = body[_ROOT_AT]
    if flag != 1:
        what = "packed as null" if flag == 0 else f"flag {flag:02x}"
        raise LmcpBinaryError(f"byte {_ROOT_AT}: root object {what}, expected 01")
    cls = class_at(body, _ROOT_AT + 1)
    obj, end = plan_for(cls).read(body, _FIELDS_AT)
    if end != len(body):
        raise LmcpBinaryError(
            f"byte {end}: the {cls.LMCP_NAME} ends here, but the size field leaves "
            f"{len(body) - end} more bytes before the checksum"
        )
    return obj
