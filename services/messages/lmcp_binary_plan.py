"""Compiled per-class plans for the LMCP binary codec (used by services.messages.lmcp_binary).

The first time a class is packed or unpacked its ``LMCP_FIELDS`` (parent fields first) become a
plan of steps; runs of consecutive fixed-size scalars (numbers, bools, enums) become one
precompiled big-endian ``struct.Struct``. Plans are cached per class, so no class needs code of
its own. Every step names its ``Class.Field`` in errors; read errors also give the byte offset.
"""

from __future__ import annotations

import struct
from operator import attrgetter

from services.messages.model import FieldSpec, LmcpError, LmcpObject
from services.messages.registry import ENUMS, STRUCTS


class LmcpBinaryError(LmcpError):
    """Bytes that are not one valid LMCP message, or an object that cannot be packed."""


PREFIX = struct.Struct(">qIH")  # series id, type id, series version (after the 01 flag)
_U16, _U32 = struct.Struct(">H"), struct.Struct(">I")
_CODES = {
    **{"bool": "?", "byte": "B", "int16": "h", "uint16": "H", "int32": "i"},
    **{"uint32": "I", "int64": "q", "real32": "f", "real64": "d"},
}
_PACK_ERRORS = (struct.error, OverflowError, TypeError, AttributeError, UnicodeEncodeError)
_READ_ERRORS = (struct.error, IndexError)


def series_id(series_name: str) -> int:
    """The int64 on the wire for a series: its name in ASCII, NUL-padded to 8 bytes."""
    try:
        raw = series_name.encode("ascii")
    except UnicodeEncodeError:
        raise LmcpBinaryError(f"series name {series_name!r} is not ASCII") from None
    if not 1 <= len(raw) <= 8:
        raise LmcpBinaryError(f"series name {series_name!r} must be 1 to 8 characters")
    return int.from_bytes(raw.ljust(8, b"\0"), "big", signed=True)


_BY_ID: dict[tuple[int, int], type[LmcpObject]] = {
    (series_id(c.LMCP_SERIES), c.LMCP_TYPE_ID): c for c in STRUCTS.values()
}
_SERIES_BY_ID: dict[int, str] = {sid: c.LMCP_SERIES for (sid, _), c in _BY_ID.items()}


def _short(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


# -- elements: one value of a field's type ----------------------------------------------------
class _Prim:
    """A fixed-size primitive; arrays of them pack and unpack with one struct call."""

    def __init__(self, spec: FieldSpec, where: str) -> None:
        self.code, self.where = _CODES[spec.type], where
        self.min_size = struct.calcsize(">" + self.code)

    def write_many(self, values: list, buf: bytearray) -> None:
        buf += struct.pack(f">{len(values)}{self.code}", *values)

    def read_many(self, data: bytes, off: int, n: int) -> tuple[list, int]:
        return list(struct.unpack_from(f">{n}{self.code}", data, off)), off + n * self.min_size


class _Enum(_Prim):
    """An int32 that must be one of the enum's MDM values, both ways."""

    def __init__(self, spec: FieldSpec, where: str) -> None:
        self.code, self.where, self.min_size = "i", where, 4
        self.cls = ENUMS[spec.type]
        self.members = self.cls._value2member_map_

    def check(self, value: object) -> None:
        if value not in self.members:
            raise LmcpBinaryError(
                f"{self.where}: {_short(value)} is not a value of {self.cls.__name__}"
            )

    def convert(self, value: int, off: int) -> object:
        member = self.members.get(value)
        if member is None:
            raise LmcpBinaryError(
                f"byte {off}: {self.where}: {value} is not a value of {self.cls.__name__}"
            )
        return member

    def write_many(self, values: list, buf: bytearray) -> None:
        for v in values:
            self.check(v)
        super().write_many(values, buf)

    def read_many(self, data: bytes, off: int, n: int) -> tuple[list, int]:
        raw, end = super().read_many(data, off, n)
        return [self.convert(v, off + 4 * i) for i, v in enumerate(raw)], end


class _Looped:
    """An element read and written one at a time (strings, chars, objects)."""

    min_size = 1

    def write_many(self, values: list, buf: bytearray) -> None:
        for v in values:
            self.write(v, buf)

    def read_many(self, data: bytes, off: int, n: int) -> tuple[list, int]:
        out = []
        for _ in range(n):
            value, off = self.read(data, off)
            out.append(value)
        return out, off


class _String(_Looped):
    min_size = 2

    def __init__(self, where: str) -> None:
        self.where = where

    def write(self, value: str, buf: bytearray) -> None:
        raw = value.encode("utf-8")
        if len(raw) > 0xFFFF:
            raise LmcpBinaryError(f"{self.where}: string of {len(raw)} bytes, at most 65535")
        buf += _U16.pack(len(raw))
        buf += raw

    def read(self, data: bytes, off: int) -> tuple[str, int]:
        (n,) = _U16.unpack_from(data, off)
        start, end = off + 2, off + 2 + n
        if end > len(data):
            raise LmcpBinaryError(
                f"byte {off}: {self.where}: string length {n} runs past the end "
                f"({len(data) - start} bytes left)"
            )
        raw = data[start:end]
        cut = raw.find(0)
        return (raw if cut < 0 else raw[:cut]).decode("utf-8", "replace"), end


class _Char(_Looped):
    def __init__(self, where: str) -> None:
        self.where = where

    def write(self, value: str, buf: bytearray) -> None:
        if not isinstance(value, str) or len(value) > 1 or (value and ord(value) > 255):
            raise LmcpBinaryError(f"{self.where}: {_short(value)} is not one 8-bit char")
        buf.append(ord(value) if value else 0)

    def read(self, data: bytes, off: int) -> tuple[str, int]:
        return (chr(data[off]) if data[off] else ""), off + 1


class _Object(_Looped):
    """A nested object, null or polymorphic: any generated subtype of the declared class."""

    def __init__(self, spec: FieldSpec, where: str) -> None:
        self.declared = LmcpObject if spec.type == "LmcpObject" else STRUCTS[spec.type]
        self.where = where

        self.plans: dict[type, _Plan] = {}  # concrete classes already accepted here
        self.prefixes: dict[tuple[int, int, int], _Plan] = {}  # and their wire prefixes

    def write(self, value: LmcpObject | None, buf: bytearray) -> None:
        if value is None:
            buf.append(0)
            return
        plan = self.plans.get(type(value)) or self._accept_class(value)
        buf += plan.prefix
        plan.write(value, buf)

    def read(self, data: bytes, off: int) -> tuple[LmcpObject | None, int]:
        flag = data[off]
        if flag == 0:
            return None, off + 1
        plan = self.prefixes.get(PREFIX.unpack_from(data, off + 1)) if flag == 1 else None
        return (plan or self._accept_prefix(data, off)).read(data, off + 15)

    def _accept_class(self, value: object) -> _Plan:
        if not isinstance(value, self.declared):
            raise LmcpBinaryError(
                f"{self.where}: a {type(value).__name__} cannot stand where a "
                f"{self.declared.__name__} is"
            )
        plan = self.plans[type(value)] = plan_for(type(value))
        return plan

    def _accept_prefix(self, data: bytes, off: int) -> _Plan:
        if data[off] != 1:
            raise LmcpBinaryError(
                f"byte {off}: {self.where}: object flag {data[off]:02x} is neither 00 nor 01"
            )
        cls = class_at(data, off + 1)
        if not issubclass(cls, self.declared):
            raise LmcpBinaryError(
                f"byte {off}: {self.where}: a {cls.LMCP_NAME} cannot stand where a "
                f"{self.declared.__name__} is"
            )
        plan = plan_for(cls)
        self.prefixes[PREFIX.unpack_from(data, off + 1)] = plan
        return plan


def _element(spec: FieldSpec, where: str) -> _Prim | _Looped:
    if spec.kind == "struct":
        return _Object(spec, where)
    if spec.kind == "enum":
        return _Enum(spec, where)
    if spec.type == "string":
        return _String(where)
    if spec.type == "char":
        return _Char(where)
    return _Prim(spec, where)


# -- steps: what one plan does per field, or per run of scalar fields ---------------------------
class _Scalars:
    """Consecutive fixed-size scalar fields (numbers, bools, enums) as one struct.Struct."""

    def __init__(self, cls: type[LmcpObject], specs: list[FieldSpec]) -> None:
        self.specs = specs
        self.wheres = [f"{cls.LMCP_NAME}.{s.name}" for s in specs]
        self.where = self.wheres[0]
        names = [s.name for s in specs]
        self.get = attrgetter(*names) if len(names) > 1 else lambda o, n=names[0]: (getattr(o, n),)
        self.st = struct.Struct(
            ">" + "".join("i" if s.kind == "enum" else _CODES[s.type] for s in specs)
        )
        pairs = zip(specs, self.wheres, strict=True)
        enums = [(i, _Enum(s, w)) for i, (s, w) in enumerate(pairs) if s.kind == "enum"]
        self.enums = [(i, enum.members, enum) for i, enum in enums]
        self.offsets = [
            struct.calcsize(">" + self.st.format[1 : i + 1]) for i in range(len(specs) + 1)
        ]

    def write(self, obj: LmcpObject, buf: bytearray) -> None:
        values = self.get(obj)
        for i, _, enum in self.enums:
            enum.check(values[i])
        buf += self.st.pack(*values)

    def read(self, data: bytes, off: int, out: list) -> int:
        values = self.st.unpack_from(data, off)
        if self.enums:
            values = list(values)
            for i, members, enum in self.enums:
                member = members.get(values[i])
                if member is None:
                    enum.convert(values[i], off + self.offsets[i])  # raises, naming the field
                values[i] = member
        out += values
        return off + self.st.size

    def pack_error(self, obj: LmcpObject, exc: Exception) -> LmcpBinaryError:
        values = [getattr(obj, spec.name, None) for spec in self.specs]
        for spec, where, value in zip(self.specs, self.wheres, values, strict=True):
            try:
                struct.pack(">" + ("i" if spec.kind == "enum" else _CODES[spec.type]), value)
            except _PACK_ERRORS:
                return LmcpBinaryError(f"{where}: {_short(value)} is not a valid {spec.type}")
        return LmcpBinaryError(f"{self.where}: cannot pack: {exc}")

    def truncated(self, data: bytes, off: int) -> LmcpBinaryError:
        i = next(i for i in range(len(self.specs)) if off + self.offsets[i + 1] > len(data))
        return _truncation(self.wheres[i], off + self.offsets[i], len(data))


class _One:
    """A scalar field that is not fixed-size: a string, a char or a nested object."""

    def __init__(self, spec: FieldSpec, where: str) -> None:
        self.name, self.where, self.spec = spec.name, where, spec
        self.elem = _element(spec, where)

    def write(self, obj: LmcpObject, buf: bytearray) -> None:
        self.elem.write(getattr(obj, self.name), buf)

    def read(self, data: bytes, off: int, out: list) -> int:
        value, off = self.elem.read(data, off)
        out.append(value)
        return off

    def pack_error(self, obj: LmcpObject, exc: Exception) -> LmcpBinaryError:
        kind = self.spec.type + ("[]" if self.spec.array else "")
        value = _short(getattr(obj, self.name, None))
        return LmcpBinaryError(f"{self.where}: cannot pack {value} as {kind}: {exc}")

    def truncated(self, data: bytes, off: int) -> LmcpBinaryError:
        return _truncation(self.where, off, len(data))


class _Array(_One):
    """``T[]`` (uint16 count, uint32 for a LargeArray, then the items) or ``T[N]`` (no count)."""

    def __init__(self, spec: FieldSpec, where: str) -> None:
        super().__init__(spec, where)
        self.fixed = spec.length
        self.max_count = 0xFFFFFFFF if spec.large else 0xFFFF
        self.count = _U32 if spec.large else _U16

    def write(self, obj: LmcpObject, buf: bytearray) -> None:
        value = getattr(obj, self.name)
        n = len(value)
        if self.fixed is not None:
            if n != self.fixed:
                raise LmcpBinaryError(f"{self.where}: needs exactly {self.fixed} items, has {n}")
        elif n > self.max_count:
            raise LmcpBinaryError(f"{self.where}: {n} items, at most {self.max_count}")
        else:
            buf += self.count.pack(n)
        self.elem.write_many(value, buf)

    def read(self, data: bytes, off: int, out: list) -> int:
        start = off
        if self.fixed is None:
            (n,) = self.count.unpack_from(data, off)
            off += self.count.size
        else:
            n = self.fixed
        if n * self.elem.min_size > len(data) - off:
            raise LmcpBinaryError(
                f"byte {start}: {self.where}: {n} items cannot fit in the "
                f"{len(data) - off} bytes left"
            )
        value, off = self.elem.read_many(data, off, n)
        out.append(value)
        return off


def _truncation(where: str, off: int, end: int) -> LmcpBinaryError:
    return LmcpBinaryError(
        f"byte {off}: truncated inside {where} (the object data ends at byte {end})"
    )


# -- plans: a class's steps, compiled once --------------------------------------------------
class _Plan:
    """How to pack and unpack one class: its object prefix and its steps, in field order."""

    def __init__(self, cls: type[LmcpObject]) -> None:
        self.cls = cls
        self.names = tuple(spec.name for spec in cls.LMCP_FIELDS)
        sid = series_id(cls.LMCP_SERIES)
        self.prefix = b"\x01" + PREFIX.pack(sid, cls.LMCP_TYPE_ID, cls.LMCP_VERSION)
        self.steps: list[_Scalars | _One] = []
        run: list[FieldSpec] = []
        for spec in cls.LMCP_FIELDS:
            if not spec.array and (spec.kind == "enum" or spec.type in _CODES):
                run.append(spec)
                continue
            if run:
                self.steps.append(_Scalars(cls, run))
                run = []
            step = _Array if spec.array else _One
            self.steps.append(step(spec, f"{cls.LMCP_NAME}.{spec.name}"))
        if run:
            self.steps.append(_Scalars(cls, run))

    def write(self, obj: LmcpObject, buf: bytearray) -> None:
        for step in self.steps:
            try:
                step.write(obj, buf)
            except _PACK_ERRORS as exc:
                raise step.pack_error(obj, exc) from None

    def read(self, data: bytes, off: int) -> tuple[LmcpObject, int]:
        values: list = []
        for step in self.steps:
            try:
                off = step.read(data, off, values)
            except _READ_ERRORS:
                raise step.truncated(data, off) from None
        obj = object.__new__(self.cls)
        for name, value in zip(self.names, values, strict=True):
            setattr(obj, name, value)
        return obj, off


_PLANS: dict[type, _Plan] = {}


def plan_for(cls: type) -> _Plan:
    plan = _PLANS.get(cls)
    if plan is None:
        if _BY_ID.get((series_id(cls.LMCP_SERIES), cls.LMCP_TYPE_ID)) is not cls:
            raise LmcpBinaryError(f"{cls.__name__} is not a generated LMCP class")
        plan = _PLANS[cls] = _Plan(cls)
    return plan


def class_at(data: bytes, off: int) -> type[LmcpObject]:
    """The class an object prefix names (series id, type id, version at ``off``)."""
    sid, type_id, version = PREFIX.unpack_from(data, off)
    cls = _BY_ID.get((sid, type_id))
    if cls is None:
        series = _SERIES_BY_ID.get(sid)
        if series is None:
            text = data[off : off + 8].rstrip(b"\0").decode("latin-1")
            raise LmcpBinaryError(
                f"byte {off}: unknown series id {text!r} ({data[off : off + 8].hex()})"
            )
        raise LmcpBinaryError(f"byte {off + 8}: unknown type id {type_id} in series {series}")
    if version != cls.LMCP_VERSION:
        raise LmcpBinaryError(
            f"byte {off + 12}: {cls.LMCP_FULL_NAME} version {version}, expected {cls.LMCP_VERSION}"
        )
    return cls
