"""Checking and converting scalar field values, shared by the XML and JSON codecs."""

from __future__ import annotations

import math

from services.messages.model import INT_RANGES, FieldSpec, LmcpEnum, LmcpError
from services.messages.registry import ENUMS


def enum_class(spec: FieldSpec) -> type[LmcpEnum]:
    return ENUMS[spec.type]


def parse_text(spec: FieldSpec, text: str, where: str) -> object:
    """Turn an XML text node into the field's Python value (the caller handles empty text)."""
    t = spec.type
    if spec.kind == "enum":
        cls = enum_class(spec)
        name = text.strip()
        if name in cls.__members__:
            return cls[name]
        try:
            return cls(int(name))
        except ValueError:
            raise LmcpError(f"{where}: '{name}' is not a {cls.__name__}") from None
    if t == "string" or t == "char":
        return text
    s = text.strip()
    if t == "bool":
        low = s.lower()
        if low in ("true", "1"):
            return True
        if low in ("false", "0"):
            return False
        raise LmcpError(f"{where}: '{s}' is not a bool")
    if t in ("real32", "real64"):
        try:
            return float(s)
        except ValueError:
            raise LmcpError(f"{where}: '{s}' is not a {t}") from None
    try:
        value = int(s)
    except ValueError:
        try:
            f = float(s)
        except ValueError:
            raise LmcpError(f"{where}: '{s}' is not an {t}") from None
        if not f.is_integer():
            raise LmcpError(f"{where}: '{s}' is not an {t}") from None
        value = int(f)
    return check_int(t, value, where)


def check_int(t: str, value: int, where: str) -> int:
    lo, hi = INT_RANGES[t]
    if not lo <= value <= hi:
        raise LmcpError(f"{where}: {value} is out of range for {t}")
    return value


def format_text(spec: FieldSpec, value: object) -> str:
    """The XML text of a scalar value (enum by name, bool as true/false, floats exactly)."""
    if spec.kind == "enum":
        return value.name
    if spec.type == "bool":
        return "true" if value else "false"
    if spec.type in ("real32", "real64"):
        v = float(value)
        return repr(v) if math.isfinite(v) else ("NaN" if math.isnan(v) else str(v))
    if spec.type in ("string", "char"):
        return value
    return str(int(value))


def check_json_scalar(spec: FieldSpec, value: object, where: str) -> object:
    """Validate one JSON scalar against the field type and return the Python value."""
    t = spec.type
    if spec.kind == "enum":
        cls = enum_class(spec)
        if isinstance(value, str) and value in cls.__members__:
            return cls[value]
        raise LmcpError(f"{where}: {value!r} is not a {cls.__name__}")
    if t in ("string", "char"):
        if isinstance(value, str):
            return value
        raise LmcpError(f"{where}: {value!r} is not a string")
    if t == "bool":
        if isinstance(value, bool):
            return value
        raise LmcpError(f"{where}: {value!r} is not a bool")
    if isinstance(value, bool):
        raise LmcpError(f"{where}: {value!r} is not a {t}")
    if t in ("real32", "real64"):
        if isinstance(value, int | float):
            return float(value)
        raise LmcpError(f"{where}: {value!r} is not a {t}")
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if not isinstance(value, int):
        raise LmcpError(f"{where}: {value!r} is not an {t}")
    return check_int(t, value, where)
