"""LMCP XML: the object format of OpenUxAS MessagesToSend files (uxas-services.md §9.2).

Reading is tolerant where real files are sloppy (``#`` lines, a second root element, unknown or
repeated child elements, empty scalars, an enum wrapped in an element of its type's name) and
strict where a value is wrong: each such case raises :class:`LmcpError` naming the source, the
element path and the problem.

Text that is not well-formed XML (a file cut off before its closing tags, a comment holding
``--``) is read as OpenUxAS's lenient reader reads it: lxml's recovering parser keeps every
element it could read, and one warning names the file, the line and what was read. A struct
written straight inside its parent without its field element (uxas-tasks-extended.md §16) is
read as the one struct field of the parent its type fits, with a warning too.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from os import PathLike
from pathlib import Path

from services.messages.model import FieldSpec, LmcpError, LmcpObject
from services.messages.registry import SERIES, STRUCTS, STRUCTS_BY_NAME, STRUCTS_BY_SERIES
from services.messages.values import format_text, parse_text
from services.messages.xml_recovery import parse_lenient, summary

_XML_INVALID = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff]")


def read_xml(
    source: str | PathLike, name: str | None = None, warnings: list[str] | None = None
) -> LmcpObject:
    """Read one LMCP object from XML text or from a file path.

    A ``str`` containing ``<`` is taken as XML text, anything else as a path. ``name`` labels the
    source in error messages (default: the path, or ``<string>``). What had to be read leniently
    (malformed XML, a struct without its field element) is appended to ``warnings``, one line each.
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
    root, recovery = parse_lenient(text, label)
    notes: list[str] = []
    try:
        obj = _read_object(root, None, label, root.tag, notes)
    except LmcpError:
        if recovery is None or not recovery.drop_cut_value():
            raise
        notes.clear()  # the value the text ends in was cut short so that it no longer reads
        obj = _read_object(root, None, label, root.tag, notes)
    if warnings is not None:
        if recovery is not None:
            warnings.append(recovery.note(label, summary(root, obj.LMCP_NAME)))
        warnings.extend(notes)
    return obj


def read_element(
    element: ET.Element, name: str = "<element>", warnings: list[str] | None = None
) -> LmcpObject:
    """:func:`read_xml` of an element already parsed (a task in a service's configuration):
    the same object, without writing the element out and parsing it again."""
    notes: list[str] = []
    obj = _read_object(element, None, name, element.tag, notes)
    if warnings is not None:
        warnings.extend(notes)
    return obj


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
    el: ET.Element, expected: type[LmcpObject] | None, label: str, path: str, notes: list[str]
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
                items.extend(_read_items(spec, occurrence, label, fpath, notes))
            if spec.length is not None and items and len(items) != spec.length:
                raise LmcpError(f"{label}: {fpath}: needs {spec.length} items, has {len(items)}")
            if items or spec.length is None:
                values[spec.name] = items
        else:
            value = _read_scalar(spec, found[-1], label, fpath, notes)
            if value is not _DEFAULT:
                values[spec.name] = value
    for spec, child in _bare_structs(cls, el, groups):
        notes.append(
            f"{label}: {path} has a {child.tag} without its <{spec.name}> field element;"
            f" read as its {spec.name}"
        )
        values[spec.name] = _read_object(
            child, STRUCTS[spec.type], label, f"{path}/{child.tag}", notes
        )
    return cls(**values)


def _bare_structs(
    cls: type[LmcpObject], el: ET.Element, groups: dict[str, list[ET.Element]]
) -> list[tuple[FieldSpec, ET.Element]]:
    """Structs written straight inside ``el`` without their field element (§16), each with the
    field it fits: the one struct field not given whose type it is. OpenUxAS ignores them and
    leaves the field at its default (Location (0, 0)); one that fits no field, several fields
    or only an array stays ignored. Of several for the same field, the last wins, as for a
    repeated field element."""
    fields = {spec.name for spec in cls.LMCP_FIELDS}
    open_fields = [s for s in cls.LMCP_FIELDS if s.kind == "struct" and s.name not in groups]
    found: dict[str, tuple[FieldSpec, ET.Element]] = {}
    for child in el:
        if child.tag in fields:
            continue
        series = child.get("Series")
        child_cls = (
            STRUCTS_BY_SERIES.get((series, child.tag))
            if series is not None
            else STRUCTS_BY_NAME.get(child.tag)
        )
        if child_cls is None:
            continue
        fits = [s for s in open_fields if issubclass(child_cls, STRUCTS[s.type])]
        if len(fits) == 1 and not fits[0].array:
            found[fits[0].name] = (fits[0], child)
    return [found[s.name] for s in open_fields if s.name in found]


_DEFAULT = object()


def _read_scalar(
    spec: FieldSpec, el: ET.Element, label: str, path: str, notes: list[str]
) -> object:
    if spec.kind == "struct":
        children = list(el)
        if not children or children[0].tag == "null":
            return None if spec.optional else _DEFAULT
        return _read_object(
            children[0], STRUCTS[spec.type], label, f"{path}/{children[0].tag}", notes
        )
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


def _read_items(spec: FieldSpec, el: ET.Element, label: str, path: str, notes: list[str]) -> list:
    items = []
    for i, child in enumerate(el):
        ipath = f"{path}[{i}]"
        if spec.kind == "struct":
            if child.tag == "null":
                items.append(None)
            else:
                items.append(
                    _read_object(child, STRUCTS[spec.type], label, f"{ipath}/{child.tag}", notes)
                )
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
