"""Hypothesis strategies for random instances of every generated LMCP class.

``instances(cls)`` draws what the XML and JSON codecs carry; ``instances(cls, wire=True)`` draws
what the LMCP binary format round-trips exactly: ASCII strings without NUL (C++ cuts a received
string at a NUL), one-byte chars, and null objects wherever the wire allows them (array items and
required object fields too). real32 values are always float32-representable.
"""

from __future__ import annotations

from hypothesis import strategies as st

from services.messages import ENUMS, STRUCTS, FieldSpec, subtypes
from services.messages.model import INT_RANGES

# Characters XML 1.0 can carry (surrogates and most C0 controls cannot).
_TEXT = st.text(
    alphabet=st.characters(
        blacklist_categories=("Cs",),
        blacklist_characters="".join(map(chr, [*range(0, 9), 11, 12, *range(14, 32)]))
        + "\ufffe\uffff",
    ),
    max_size=8,
)
_WIRE_CHAR = st.characters(min_codepoint=1, max_codepoint=127)
_WIRE_TEXT = st.text(alphabet=_WIRE_CHAR, max_size=8)


def _scalar(spec: FieldSpec, wire: bool) -> st.SearchStrategy:
    if spec.kind == "enum":
        return st.sampled_from(list(ENUMS[spec.type]))
    t = spec.type
    if t == "bool":
        return st.booleans()
    if t in ("real32", "real64"):
        return st.floats(allow_nan=False, allow_infinity=False, width=32 if t == "real32" else 64)
    if t == "char" and wire:
        return st.just("") | _WIRE_CHAR
    if t in ("string", "char"):
        return _WIRE_TEXT if wire else _TEXT
    lo, hi = INT_RANGES[t]
    return st.integers(lo, hi)


def _value(spec: FieldSpec, depth: int, wire: bool) -> st.SearchStrategy:
    if spec.kind == "struct":
        base = STRUCTS[spec.type]
        item = st.sampled_from(subtypes(base)).flatmap(lambda c: instances(c, depth - 1, wire=wire))
        if wire:
            item = st.none() | item
    else:
        item = _scalar(spec, wire)
    if spec.array:
        if spec.length is not None:
            return st.lists(item, min_size=spec.length, max_size=spec.length)
        return st.lists(item, max_size=2 if depth > 0 else 0)
    if spec.kind == "struct" and spec.optional:
        return st.none() | item if depth > 0 else st.none()
    return item


def instances(cls: type, depth: int = 2, *, wire: bool = False) -> st.SearchStrategy:
    """Random instances of ``cls``: every field drawn, nesting cut off after ``depth`` levels."""
    fields = {}
    for spec in cls.LMCP_FIELDS:
        if spec.kind == "struct" and depth <= 0 and not spec.optional and not spec.array:
            fields[spec.name] = st.builds(STRUCTS[spec.type])
        else:
            fields[spec.name] = _value(spec, depth, wire)
    return st.fixed_dictionaries(fields).map(lambda kw: cls(**kw))
