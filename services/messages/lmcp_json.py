"""The ▶ JSON encoding of LMCP objects (DESIGN.md): MDM field names as keys plus "LmcpType"."""

from __future__ import annotations

import json

from services.messages.model import FieldSpec, LmcpError, LmcpObject
from services.messages.registry import STRUCTS
from services.messages.values import check_json_scalar


def to_json(obj: LmcpObject) -> dict:
    """A JSON-ready dict: enums by name, null objects as None, int64 as integers."""
    out: dict = {"LmcpType": obj.LMCP_FULL_NAME}
    for spec in obj.LMCP_FIELDS:
        value = getattr(obj, spec.name)
        if spec.array:
            out[spec.name] = [_encode(spec, v) for v in value]
        else:
            out[spec.name] = _encode(spec, value)
    return out


def _encode(spec: FieldSpec, value: object) -> object:
    if value is None:
        return None
    if spec.kind == "struct":
        return to_json(value)
    if spec.kind == "enum":
        return value.name
    return value


def from_json(data: dict | str, name: str = "<json>") -> LmcpObject:
    """Rebuild an LMCP object from :func:`to_json` output (a dict, or its JSON text)."""
    if isinstance(data, str):
        try:
            data = json.loads(data)
        except json.JSONDecodeError as exc:
            raise LmcpError(f"{name}: not valid JSON: {exc}") from None
    return _decode_object(data, None, name)


def _decode_object(data: object, expected: type[LmcpObject] | None, where: str) -> LmcpObject:
    if not isinstance(data, dict):
        raise LmcpError(f"{where}: expected an LMCP object, found {type(data).__name__}")
    full = data.get("LmcpType")
    cls = STRUCTS.get(full) if isinstance(full, str) else None
    if cls is None:
        raise LmcpError(f"{where}: unknown LmcpType {full!r}")
    if expected is not None and not issubclass(cls, expected):
        raise LmcpError(f"{where}: a {cls.LMCP_NAME} cannot stand where a {expected.LMCP_NAME} is")
    values = {}
    for spec in cls.LMCP_FIELDS:
        if spec.name not in data:
            continue
        raw = data[spec.name]
        fwhere = f"{where}.{spec.name}"
        if spec.array:
            if not isinstance(raw, list):
                raise LmcpError(f"{fwhere}: expected a list")
            if spec.length is not None and len(raw) != spec.length:
                raise LmcpError(f"{fwhere}: needs {spec.length} items, has {len(raw)}")
            values[spec.name] = [_decode(spec, v, f"{fwhere}[{i}]") for i, v in enumerate(raw)]
        else:
            values[spec.name] = _decode(spec, raw, fwhere)
    return cls(**values)


def _decode(spec: FieldSpec, raw: object, where: str) -> object:
    if spec.kind == "struct":
        if raw is None:
            if spec.optional or spec.array:
                return None
            raise LmcpError(f"{where}: may not be null")
        return _decode_object(raw, STRUCTS[spec.type], where)
    return check_json_scalar(spec, raw, where)
