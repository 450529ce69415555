"""Base classes and field descriptions shared by the generated LMCP message classes.

The generated modules (one per MDM series) only declare data; every codec walks the
``LMCP_FIELDS`` tuple of a class, so adding an MDM never means touching a codec.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import ClassVar


class LmcpError(ValueError):
    """Bad LMCP input: the message names the source (file), the element and the problem."""


PRIMITIVES: dict[str, type] = {
    "bool": bool,
    "byte": int,
    "char": str,
    "int16": int,
    "uint16": int,
    "int32": int,
    "uint32": int,
    "int64": int,
    "real32": float,
    "real64": float,
    "string": str,
}

INT_RANGES: dict[str, tuple[int, int]] = {
    "byte": (0, 255),
    "int16": (-(2**15), 2**15 - 1),
    "uint16": (0, 2**16 - 1),
    "int32": (-(2**31), 2**31 - 1),
    "uint32": (0, 2**32 - 1),
    "int64": (-(2**63), 2**63 - 1),
}


@dataclass(frozen=True, slots=True)
class FieldSpec:
    """One MDM field: ``kind`` is "prim", "enum" or "struct"; ``type`` the primitive name or
    the full LMCP name of the enum/struct; ``length`` is set for fixed-size arrays; ``large``
    marks a LargeArray (its element count is a uint32 on the LMCP wire, not a uint16)."""

    name: str
    kind: str
    type: str
    array: bool = False
    length: int | None = None
    optional: bool = False
    large: bool = False


class LmcpEnum(enum.IntEnum):
    """An MDM enumeration; members are named and numbered exactly as in the MDM."""

    LMCP_FULL_NAME: ClassVar[str]


class LmcpObject:
    """Base of every generated struct (a dataclass); class attributes carry the MDM identity."""

    __slots__ = ()
    LMCP_SERIES: ClassVar[str] = ""
    LMCP_NAME: ClassVar[str] = ""
    LMCP_FULL_NAME: ClassVar[str] = ""
    LMCP_TYPE_ID: ClassVar[int] = 0
    LMCP_VERSION: ClassVar[int] = 0  # the series' MDM <Version>, sent in every object prefix
    LMCP_FIELDS: ClassVar[tuple[FieldSpec, ...]] = ()
