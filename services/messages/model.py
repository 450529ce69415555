"""Base classes and field descriptions shared by the generated LMCP message classes.

The generated modules (one per MDM series) only declare data; every codec walks the
``LMCP_FIELDS`` tuple of a class, so adding an MDM never means touching a codec.
"""

from __future__ import annotations

import copy
import enum
from dataclasses import dataclass
from typing import Any, ClassVar, Self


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


class _Default:
    """The default of a list or struct field not given: each object gets a fresh one."""

    __slots__ = ()

    def __repr__(self) -> str:
        return "DEFAULT"


DEFAULT: Any = _Default()


class LmcpObject:
    """Base of every generated struct (a slotted class with a keyword-only __init__); class
    attributes carry the MDM identity."""

    __slots__ = ()
    LMCP_SERIES: ClassVar[str] = ""
    LMCP_NAME: ClassVar[str] = ""
    LMCP_FULL_NAME: ClassVar[str] = ""
    LMCP_TYPE_ID: ClassVar[int] = 0
    LMCP_VERSION: ClassVar[int] = 0  # the series' MDM <Version>, sent in every object prefix
    LMCP_FIELDS: ClassVar[tuple[FieldSpec, ...]] = ()

    # Equality and repr are written once here rather than generated for each of
    # the ~170 structs: the generated ones were a third of the model's import time (`gcs plan`
    # pays it on every run). Same meaning as the dataclass ones: same class, fields equal.
    def __eq__(self, other: object) -> bool:
        if other.__class__ is not self.__class__:
            return NotImplemented
        return all(getattr(self, f.name) == getattr(other, f.name) for f in self.LMCP_FIELDS)

    __hash__ = None  # type: ignore[assignment]  # mutable values, compared by content

    def __repr__(self) -> str:
        inner = ", ".join(f"{f.name}={getattr(self, f.name)!r}" for f in self.LMCP_FIELDS)
        return f"{self.__class__.__qualname__}({inner})"

    def __deepcopy__(self, memo: dict[int, Any]) -> Self:
        """copy.deepcopy, field by field: a message is a tree of primitives, enums, lists and
        LMCP objects, so the generic reduce protocol (a third of building a plan's waypoints
        on 2 x 72 lines) is not needed. A value of another kind (a list-like of legs) is
        handed back to copy.deepcopy."""
        done = memo.get(id(self))
        if done is not None:
            return done
        new = object.__new__(self.__class__)
        memo[id(self)] = new
        for f in self.LMCP_FIELDS:
            value = getattr(self, f.name)
            if f.array:
                if type(value) is not list:
                    value = copy.deepcopy(value, memo)
                elif f.kind == "struct":
                    value = [v if v is None else v.__deepcopy__(memo) for v in value]
                else:
                    value = list(value)
            elif f.kind == "struct" and value is not None:
                value = value.__deepcopy__(memo)
            setattr(new, f.name, value)
        return new

    def with_changes(self, **changes: Any) -> Self:
        """A new object of the same class, with the same field values but ``changes`` (a
        shallow copy, as dataclasses.replace makes)."""
        values = {f.name: getattr(self, f.name) for f in self.LMCP_FIELDS}
        unknown = set(changes) - set(values)
        if unknown:
            raise TypeError(f"{self.__class__.__name__} has no field {sorted(unknown)[0]}")
        return self.__class__(**(values | changes))
