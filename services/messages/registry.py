"""Look-ups over the generated model: by full LMCP name, by (series, struct name), subtypes."""

from __future__ import annotations

from functools import cache

from services.messages.model import LmcpEnum, LmcpObject
from services.messages.series import SERIES_MODULES

SERIES: dict[str, object] = {m.SERIES: m for m in SERIES_MODULES}
STRUCTS: dict[str, type[LmcpObject]] = {}
STRUCTS_BY_SERIES: dict[tuple[str, str], type[LmcpObject]] = {}
STRUCTS_BY_NAME: dict[str, type[LmcpObject]] = {}
ENUMS: dict[str, type[LmcpEnum]] = {}

for _module in SERIES_MODULES:
    for _name in _module.__all__:
        _obj = getattr(_module, _name)
        if issubclass(_obj, LmcpEnum):
            ENUMS[_obj.LMCP_FULL_NAME] = _obj
        else:
            STRUCTS[_obj.LMCP_FULL_NAME] = _obj
            STRUCTS_BY_SERIES[(_obj.LMCP_SERIES, _obj.LMCP_NAME)] = _obj
            STRUCTS_BY_NAME[_obj.LMCP_NAME] = _obj


@cache
def subtypes(cls: type[LmcpObject]) -> tuple[type[LmcpObject], ...]:
    """The class and every generated descendant, in a fixed order (for fields typed as a base)."""
    return tuple(c for c in STRUCTS.values() if issubclass(c, cls))


@cache
def ancestry(cls: type[LmcpObject]) -> tuple[type[LmcpObject], ...]:
    """The class and its LMCP base classes, nearest first (what a base-type subscriber matches)."""
    return tuple(c for c in cls.__mro__ if isinstance(c, type) and c.__dict__.get("LMCP_NAME"))
