"""LMCP XML: the object format of OpenUxAS MessagesToSend files (uxas-services.md §9.2).

Reading is tolerant where real files are sloppy (``#`` lines, a second root element, unknown or
repeated child elements, empty scalars, an enum wrapped in an element of its type's name) and
strict where a value is wrong: each such case raises :class:`LmcpError` naming the source, the
element path and the problem.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from os import PathLike
from pathlib import Path

from services.messages.model import FieldSpec, LmcpError, LmcpObject
from services.messages.registry import SERIES, STRUCTS, STRUCTS_BY_NAME, STRUCTS_BY_SERIES
from services.messages.values import format_text, parse_text

_XML_INVALID = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff]")


def read_xml(source: str | PathLike, name: str | None = None) -> LmcpObject:
    """Read one LMCP object from XML text or from a file path.

    A ``str`` containing ``<`` is taken as XML text, anything else as a path. ``name`` labels the
    source in error messages (default: the path, or ``<string>``).
    """
    if isinstance(source, str) and "<" in source:
        text, label = source, name or "<string>"
    else:
        path = Path(source)
        label = name or str(path)
        try:
            text = path.read_text(encoding="utf-8", errors="replace")
        except FileNotFoundError:
            raise LmcpError(f"{label}: no such file") from None
        except IsADirectoryError:
            raise LmcpError(f"{label}: is a folder, not an LMCP XML file") from None
        except OSError as exc:
            raise LmcpError(f"{label}: cannot read: {exc.strerror or exc}") from None
    root = _first_root(text, label)
    return _read_object(root, None, label, root.tag)


def strip_hash_lines(text: str) -> str:
    """Drop the ``#`` lines OpenUxAS files may carry before the XML starts.

    Only lines ahead of the first element go: inside the XML a line may well begin with ``#``
    (a string value written across lines), and it must survive a round trip."""
    lines = text.lstrip("\ufeff").split("\n")
    i = 0
    while i < len(lines) and (not lines[i].strip() or lines[i].lstrip().startswith("#")):
        i += 1
    return "\n".join(lines[i:]).lstrip()


def _first_root(text: str, label: str) -> ET.Element:
    kept = strip_hash_lines(text)
    if not kept:
        raise LmcpError(f"{label}: no XML element found")
    parser = ET.XMLPullParser(events=("start", "end"))
    depth, root = 0, None
    try:
        parser.feed(kept)
        for event, el in parser.read_events():
            if event == "start":
                root = el if root is None else root
                depth += 1
            else:
                depth -= 1
                if depth == 0:
                    return el
        parser.close()
    except ET.ParseError as exc:
        raise LmcpError(f"{label}: not well-formed XML: {exc}") from None
    raise LmcpError(f"{label}: no XML element found")


def _resolve(el: ET.Element, where: str) -> type[LmcpObject]:
    series = el.get("Series")
    if series is not None:
        if series not in SERIES:
            known = ", ".join(sorted(SERIES))
            raise LmcpError(f"{where}: unknown Series '{series}' (known: {known})")
        cls = STRUCTS_BY_SERIES.get((series, el.tag))
        if cls is None:
            raise LmcpError(f"{where}: unknown struct '{el.tag}' in Series {series}")
        return cls
    cls = STRUCTS_BY_NAME.get(el.tag)
    if cls is None:
        raise LmcpError(f"{where}: unknown LMCP struct '{el.tag}'")
    return cls


def _read_object(
    el: ET.Element, expected: type[LmcpObject] | None, label: str, path: str
) -> LmcpObject:
    where = f"{label}: {path}"
    cls = _resolve(el, where)
    if expected is not None and not issubclass(cls, expected):
        raise LmcpError(f"{where}: a {cls.LMCP_NAME} cannot stand where a {expected.LMCP_NAME} is")
    groups: dict[str, list[ET.Element]] = {}
    for child in el:
        groups.setdefault(child.tag, []).append(child)
    values = {}
    for spec in cls.LMCP_FIELDS:
        found = groups.get(spec.name)
        if not found:
            continue
        fpath = f"{path}/{spec.name}"
        if spec.array:
            items = []
            for occurrence in found:
                items.extend(_read_items(spec, occurrence, label, fpath))
            if spec.length is not None and items and len(items) != spec.length:
                raise LmcpError(f"{label}: {fpath}: needs {spec.length} items, has {len(items)}")
            if items or spec.length is None:
                values[spec.name] = items
        else:
            value = _read_scalar(spec, found[-1], label, fpath)
            if value is not _DEFAULT:
                values[spec.name] = value
    return cls(**values)


_DEFAULT = object()


def _read_scalar(spec: FieldSpec, el: ET.Element, label: str, path: str) -> object:
    if spec.kind == "struct":
        children = list(el)
        if not children or children[0].tag == "null":
            return None if spec.optional else _DEFAULT
        return _read_object(children[0], STRUCTS[spec.type], label, f"{path}/{children[0].tag}")
    text = el.text or ""
    if spec.type in ("string", "char"):
        return text
    if not text.strip():
        children = list(el)
        if spec.kind == "enum" and len(children) == 1 and (children[0].text or "").strip():
            text = children[0].text  # an enum wrapped in an element named after its type
        else:
            return _DEFAULT
    return parse_text(spec, text, f"{label}: {path}")


def _read_items(spec: FieldSpec, el: ET.Element, label: str, path: str) -> list:
    items = []
    for i, child in enumerate(el):
        ipath = f"{path}[{i}]"
        if spec.kind == "struct":
            if child.tag == "null":
                items.append(None)
            else:
                items.append(_read_object(child, STRUCTS[spec.type], label, f"{ipath}/{child.tag}"))
        else:
            text = child.text or ""
            if spec.type not in ("string", "char") and not text.strip():
                raise LmcpError(f"{label}: {ipath}: empty {child.tag} item")
            items.append(parse_text(spec, text, f"{label}: {ipath}"))
    return items


def write_xml(obj: LmcpObject, indent: str = "    ") -> str:
    """The LMCP XML text of one object, every field written, in MDM order."""
    lines: list[str] = []
    _write_object(obj, 0, indent, lines)
    return "\n".join(lines) + "\n"


def _escape(text: str) -> str:
    if _XML_INVALID.search(text):
        raise LmcpError(f"string {text!r} holds a character that XML cannot carry")
    return (
        text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace("\r", "&#13;")
    )


def _write_object(obj: LmcpObject, depth: int, indent: str, lines: list[str]) -> None:
    pad = indent * depth
    lines.append(f'{pad}<{obj.LMCP_NAME} Series="{obj.LMCP_SERIES}">')
    inner = indent * (depth + 1)
    for spec in obj.LMCP_FIELDS:
        value = getattr(obj, spec.name)
        if spec.array:
            if not value:
                lines.append(f"{inner}<{spec.name}/>")
                continue
            lines.append(f"{inner}<{spec.name}>")
            for item in value:
                _write_item(spec, item, depth + 2, indent, lines)
            lines.append(f"{inner}</{spec.name}>")
        elif spec.kind == "struct":
            if value is None:
                lines.append(f"{inner}<{spec.name}/>")
            else:
                lines.append(f"{inner}<{spec.name}>")
                _write_object(value, depth + 2, indent, lines)
                lines.append(f"{inner}</{spec.name}>")
        else:
            lines.append(_leaf(inner, spec.name, format_text(spec, value)))
    lines.append(f"{pad}</{obj.LMCP_NAME}>")


def _write_item(spec: FieldSpec, item: object, depth: int, indent: str, lines: list[str]) -> None:
    pad = indent * depth
    if spec.kind == "struct":
        if item is None:
            lines.append(f"{pad}<null/>")
        else:
            _write_object(item, depth, indent, lines)
    else:
        tag = spec.type if spec.kind == "prim" else spec.type.rsplit(".", 1)[1]
        lines.append(_leaf(pad, tag, format_text(spec, item)))


def _leaf(pad: str, tag: str, text: str) -> str:
    return f"{pad}<{tag}/>" if text == "" else f"{pad}<{tag}>{_escape(text)}</{tag}>"
