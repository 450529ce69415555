"""Reading LMCP MDM XML files into plain data: structs, fields, enums, type ids (the part of
tools/gen_lmcp.py that knows the MDM format; rendering the Python model is the generator's)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

PRIMITIVES = {
    "bool": "bool",
    "byte": "int",
    "char": "str",
    "int16": "int",
    "uint16": "int",
    "int32": "int",
    "uint32": "int",
    "int64": "int",
    "real32": "float",
    "real64": "float",
    "string": "str",
}


@dataclass
class MdmField:
    name: str
    type: str  # bare type name (primitive, struct or enum), series prefix removed
    series: str | None  # series named on the field, if any
    array: bool
    length: int | None
    default: str | None
    optional: bool
    large: bool = False  # LargeArray="true": a uint32 element count on the wire, not uint16


@dataclass
class MdmStruct:
    name: str
    series: str
    extends: str | None
    type_id: int
    fields: list[MdmField] = field(default_factory=list)


@dataclass
class MdmEnum:
    name: str
    series: str
    entries: list[tuple[str, int]]


@dataclass
class Mdm:
    series: str
    namespace: str
    version: int
    module: str
    structs: list[MdmStruct]
    enums: list[MdmEnum]


class GenError(Exception):
    pass


def _split_type(text: str) -> tuple[str | None, str, bool, int | None]:
    series = None
    if "/" in text:
        series, text = text.split("/", 1)
    array, length = False, None
    if text.endswith("]"):
        text, _, rest = text.partition("[")
        array = True
        size = rest[:-1].strip()
        length = int(size) if size else None
    return series, text, array, length


def parse_mdm(path: Path) -> Mdm:
    """Read one MDM file into plain records."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise GenError(f"{path}: not valid XML: {exc}") from exc
    series = (root.findtext("SeriesName") or "").strip()
    namespace = (root.findtext("Namespace") or "").strip()
    version = int((root.findtext("Version") or "0").strip())
    if not series or not namespace:
        raise GenError(f"{path}: missing SeriesName or Namespace")
    structs = []
    elements = list(root.iterfind("StructList/Struct"))
    for el, type_id in zip(elements, _type_ids(path, elements), strict=True):
        extends = el.get("Extends")
        st = MdmStruct(
            name=el.get("Name"),
            series=series,
            extends=extends.split("/")[-1] if extends else None,
            type_id=type_id,
        )
        for f in el.iterfind("Field"):
            fseries, ftype, array, length = _split_type(f.get("Type"))
            st.fields.append(
                MdmField(
                    name=f.get("Name"),
                    type=ftype,
                    series=fseries or f.get("Series"),
                    array=array,
                    length=length,
                    default=f.get("Default"),
                    optional=(f.get("Optional") or "false").lower() == "true",
                    large=(f.get("LargeArray") or "false").lower() == "true",
                )
            )
        structs.append(st)
    enums = []
    for el in root.iterfind("EnumList/Enum"):
        entries = []
        for position, e in enumerate(el.iterfind("Entry")):
            # LmcpGen: the Value attribute, else the entry's 0-based position in the Enum
            value = int(e.get("Value")) if e.get("Value") is not None else position
            entries.append((e.get("Name"), value))
        enums.append(MdmEnum(name=el.get("Name"), series=series, entries=entries))
    return Mdm(series, namespace, version, series.lower(), structs, enums)


def _type_ids(path: Path, elements: list[ET.Element]) -> list[int]:
    """LmcpGen's numbering: an explicit ``ID="n"`` wins; the others count on, in file order,
    from max(explicit ids) + 1 (from 1 when none is explicit)."""
    try:
        explicit = [int(el.get("ID")) for el in elements if el.get("ID") is not None]
    except ValueError as exc:
        raise GenError(f"{path}: a Struct ID is not an integer: {exc}") from exc
    next_id = max(explicit, default=0) + 1
    ids = []
    for el in elements:
        if el.get("ID") is not None:
            ids.append(int(el.get("ID")))
        else:
            ids.append(next_id)
            next_id += 1
    if len(set(ids)) != len(ids):
        raise GenError(f"{path}: two Structs have the same type id")
    return ids
