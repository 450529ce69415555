"""Finite-value checks on LMCP objects: the XML and JSON readers accept ``nan`` and ``inf``, and
no geometry can be built from them, so services refuse such input with a clear error."""

from __future__ import annotations

import math

from services.messages import LmcpObject


def non_finite(obj: LmcpObject, where: str = "") -> str | None:
    """The path of the first NaN or infinite real field in ``obj`` (at any depth), or None.

    The XML and JSON readers accept ``nan`` and ``inf``; no geometry can be built from them."""
    for spec in obj.LMCP_FIELDS:
        value = getattr(obj, spec.name)
        path = f"{where}.{spec.name}" if where else spec.name
        items = value if spec.array else (value,)
        if spec.kind == "struct":
            for k, item in enumerate(items):
                if item is not None:
                    found = non_finite(item, f"{path}[{k}]" if spec.array else path)
                    if found:
                        return found
        elif spec.type in ("real32", "real64") and not all(math.isfinite(v) for v in items):
            return path
    return None
