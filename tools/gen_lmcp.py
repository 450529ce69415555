"""Generate the Python LMCP message model from the MDM XML files.

    python -m tools.gen_lmcp [--mdm-dir DIR] [--out-dir DIR] [--check]

Reads every ``*.xml`` MDM in ``--mdm-dir`` (default ``../shared/reference/lmcp``) and writes one
module per series into ``services/messages/`` plus ``series.py`` listing them. ``--check`` writes
nothing and exits 1 if the committed files differ from what would be generated. Only names, types,
defaults and inheritance are taken from the MDMs, plus what the LMCP wire format needs
(series version, type ids, enum values, LargeArray); their comment text is not copied.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from graphlib import CycleError, TopologicalSorter
from pathlib import Path

from tools.mdm_reader import (  # noqa: F401 - parse_mdm is also the tests' way in
    PRIMITIVES,
    GenError,
    Mdm,
    MdmEnum,
    MdmField,
    MdmStruct,
    parse_mdm,
)

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_MDM_DIR = ROOT.parent / "shared" / "reference" / "lmcp"
DEFAULT_OUT_DIR = ROOT / "services" / "messages"


class Model:
    """All MDMs together, with names resolved across series."""

    def __init__(self, mdms: list[Mdm]):
        self.mdms = sorted(mdms, key=lambda m: m.series)
        self.structs: dict[str, MdmStruct] = {}
        self.enums: dict[str, MdmEnum] = {}
        self.mdm_of: dict[str, Mdm] = {m.series: m for m in self.mdms}
        for m in self.mdms:
            for s in m.structs:
                self._claim(s.name, m.series)
                self.structs[s.name] = s
            for e in m.enums:
                self._claim(e.name, m.series)
                self.enums[e.name] = e

    def _claim(self, name: str, series: str) -> None:
        if name in self.structs or name in self.enums:
            raise GenError(f"type name {name} is defined twice (second in {series})")

    def full_name(self, name: str) -> str:
        owner = self.structs.get(name) or self.enums.get(name)
        if owner is None:
            raise GenError(f"unknown type {name}")
        ns = self.mdm_of[owner.series].namespace.replace("/", ".")
        return f"{ns}.{name}"

    def all_fields(self, st: MdmStruct) -> list[MdmField]:
        chain = []
        cur: MdmStruct | None = st
        while cur is not None:
            chain.append(cur)
            if cur.extends and cur.extends not in self.structs:
                raise GenError(f"{cur.series}/{cur.name} extends unknown {cur.extends}")
            cur = self.structs.get(cur.extends) if cur.extends else None
        out = []
        for s in reversed(chain):
            out.extend(s.fields)
        return out

    def module_deps(self, m: Mdm) -> set[str]:
        deps = set()
        for s in m.structs:
            refs = [s.extends] if s.extends else []
            # inherited fields too: a struct's own __init__ makes their defaults
            refs += [f.type for f in self.all_fields(s) if f.type not in PRIMITIVES]
            for r in refs:
                owner = self.structs.get(r) or self.enums.get(r)
                if owner is None:
                    raise GenError(f"{m.series}/{s.name} refers to unknown type {r}")
                if owner.series != m.series:
                    deps.add(owner.series)
        return deps

    def module_order(self) -> list[Mdm]:
        graph = {m.series: self.module_deps(m) for m in self.mdms}
        try:
            order = list(TopologicalSorter(graph).static_order())
        except CycleError as exc:
            raise GenError(f"series depend on each other in a cycle: {exc.args[1]}") from exc
        return [self.mdm_of[s] for s in order]


def _struct_order(m: Mdm, model: Model) -> list[MdmStruct]:
    """MDM order, except that a base class always comes before its subclasses."""
    local = {s.name for s in m.structs}
    done: set[str] = set()
    ordered: list[MdmStruct] = []
    pending = list(m.structs)
    while pending:
        ready = next(s for s in pending if s.extends not in local or s.extends in done)
        pending.remove(ready)
        ordered.append(ready)
        done.add(ready.name)
    return ordered


def _ref(model: Model, name: str, here: str) -> str:
    owner = model.structs.get(name) or model.enums.get(name)
    return name if owner.series == here else f"{owner.series.lower()}.{name}"


def _primitive_default(f: MdmField) -> str:
    py = PRIMITIVES[f.type]
    text = f.default
    if text is None:
        return {"bool": "False", "int": "0", "float": "0.0", "str": '""'}[py]
    if py == "bool":
        return "True" if text.strip().lower() == "true" else "False"
    if py == "int":
        return str(int(float(text)))
    if py == "float":
        return repr(float(text))
    return repr(text)


def _annotation_and_default(model: Model, f: MdmField, here: str) -> tuple[str, str, bool]:
    """The field's annotation, its default's expression, and whether that expression makes a
    fresh value for each object (a list, a struct) rather than being a shared constant."""
    if f.type in PRIMITIVES:
        base = PRIMITIVES[f.type]
    else:
        base = _ref(model, f.type, here)
    if f.array:
        if f.length:
            if f.type in model.enums:
                item = _enum_default(model, f, here)
            else:
                item = _primitive_default(MdmField(**{**vars(f), "default": None}))
            return f"list[{base}]", f"[{item}] * {f.length}", True
        return f"list[{base}]", "[]", True
    if f.type in model.structs:
        if f.optional or (f.default or "").strip() == "null":
            return f"{base} | None", "None", False
        return base, f"{base}()", True
    if f.type in model.enums:
        return base, _enum_default(model, f, here), False
    return base, _primitive_default(f), False


def _enum_default(model: Model, f: MdmField, here: str) -> str:
    enum = model.enums[f.type]
    names = [n for n, _ in enum.entries]
    text = (f.default or "").strip()
    chosen = text if text in names else names[0]
    return f"{_ref(model, f.type, here)}.{chosen}"


def _field_spec(model: Model, f: MdmField) -> str:
    if f.type in PRIMITIVES:
        kind, type_ = "prim", f.type
    else:
        kind = "struct" if f.type in model.structs else "enum"
        type_ = model.full_name(f.type)
    args = [repr(f.name), repr(kind), repr(type_)]
    if f.array:
        args.append("array=True")
    if f.length:
        args.append(f"length={f.length}")
    if f.large:
        args.append("large=True")
    if kind == "struct" and (f.optional or (f.default or "").strip() == "null"):
        args.append("optional=True")
    return f"FieldSpec({', '.join(args)})"


def render_module(model: Model, m: Mdm) -> str:
    deps = sorted(model.module_deps(m))
    ns = m.namespace.replace("/", ".")
    out = [
        f'"""LMCP series {m.series} ({ns}, version {m.version}).',
        "",
        "Generated by tools/gen_lmcp.py from the MDM; do not edit by hand.",
        '"""',
        "",
        "from __future__ import annotations",
        "",
    ]
    if deps:
        out.append(f"from services.messages import {', '.join(d.lower() for d in deps)}")
    used = ["DEFAULT", "FieldSpec"] + (["LmcpEnum"] if m.enums else [])
    if any(s.extends is None for s in m.structs):
        used.append("LmcpObject")
    out.append(f"from services.messages.model import {', '.join(used)}")
    out += ["", f'SERIES = "{m.series}"', f'NAMESPACE = "{ns}"', f"VERSION = {m.version}", ""]
    for e in m.enums:
        out += ["", f"class {e.name}(LmcpEnum):"]
        out += [f"    {n} = {v}" for n, v in e.entries]
        out += ["", "", f'{e.name}.LMCP_FULL_NAME = "{ns}.{e.name}"', ""]
    aliases: set[str] = set()
    for s in _struct_order(m, model):
        base = _ref(model, s.extends, m.series) if s.extends else "LmcpObject"
        # a plain class with its __init__ written out: @dataclass would build the same one by
        # exec at every import (0.4 ms a class, ~70 ms for the model); equality and repr
        # come from LmcpObject
        out += ["", f"class {s.name}({base}):"]
        out += [
            f'    """LMCP {ns}.{s.name}, type {s.type_id}."""',
            "",
            f"    __slots__ = ({''.join(repr(f.name) + ', ' for f in s.fields)})",
            f'    LMCP_SERIES = "{m.series}"',
            f'    LMCP_NAME = "{s.name}"',
            f'    LMCP_FULL_NAME = "{ns}.{s.name}"',
            f"    LMCP_TYPE_ID = {s.type_id}",
            f"    LMCP_VERSION = {m.version}",
        ]
        out += [f"    {f.name}: {_annotation_and_default(model, f, m.series)[0]}" for f in s.fields]
        out += _render_init(model, model.all_fields(s), m.series, aliases)
        out += [""]
        own = [_field_spec(model, f) for f in s.fields]
        inherited = f"{base}.LMCP_FIELDS + " if s.extends else ""
        if own:
            out.append(f"{s.name}.LMCP_FIELDS = {inherited}(")
            out += [f"    {sp}," for sp in own]
            out.append(")")
        else:
            out.append(f"{s.name}.LMCP_FIELDS = {inherited}()")
        out.append("")
    if aliases:
        out += ["", "# for the __init__ of a struct with a field of the same name as a struct"]
        out += [f"_{name} = {name}" for name in sorted(aliases)]
    if not any(line.endswith(" = DEFAULT,") for line in out):
        out = [line.replace("DEFAULT, ", "") for line in out]
    names = [e.name for e in m.enums] + [s.name for s in m.structs]
    out += ["", "__all__ = ["] + [f'    "{n}",' for n in names] + ["]", ""]
    return "\n".join(out)


def _render_init(model: Model, fields: list[MdmField], here: str, aliases: set[str]) -> list[str]:
    """The keyword-only __init__ of a struct with all its fields, inherited ones first. A
    struct named like one of the fields is made through a module alias (added to
    ``aliases``), as the parameter hides its name."""
    if not fields:
        return []
    params, body = [], []
    names = {f.name for f in fields}
    for f in fields:
        ann, made, fresh = _annotation_and_default(model, f, here)
        if fresh:
            params.append(f"        {f.name}: {ann} = DEFAULT,")
            if made.endswith("()") and made[:-2] in names:
                aliases.add(made[:-2])
                made = f"_{made[:-2]}()"
            body.append(f"        self.{f.name} = {made} if {f.name} is DEFAULT else {f.name}")
        else:
            params.append(f"        {f.name}: {ann} = {made},")
            body.append(f"        self.{f.name} = {f.name}")
    head = ["", "    def __init__(", "        self,", "        *,"]
    return [*head, *params, "    ) -> None:", *body]


def render_series(order: list[Mdm]) -> str:
    out = [
        '"""The generated LMCP series modules, in dependency order.',
        "",
        "Generated by tools/gen_lmcp.py; do not edit by hand.",
        '"""',
        "",
        "from services.messages import " + ", ".join(sorted(m.module for m in order)),
        "",
        "SERIES_MODULES = (" + ", ".join(m.module for m in order) + ",)",
        "",
    ]
    return "\n".join(out)


def ruff_format(text: str, name: str) -> str:
    """Lay the code out as the project's formatter would, so `ruff format` leaves it alone."""
    try:
        done = subprocess.run(
            [sys.executable, "-m", "ruff", "format", "--stdin-filename", name, "-"],
            input=text,
            capture_output=True,
            text=True,
            cwd=ROOT,
            check=False,
        )
    except OSError as exc:
        raise GenError(f"cannot run ruff to format {name}: {exc}") from exc
    if done.returncode != 0:
        raise GenError(f"ruff could not format {name}: {done.stderr.strip()}")
    return done.stdout


def generate(mdm_dir: Path) -> dict[str, str]:
    """Return {file name: text} for every generated module."""
    files = sorted(mdm_dir.glob("*.xml"))
    if not files:
        raise GenError(f"{mdm_dir}: no MDM files (*.xml)")
    model = Model([parse_mdm(p) for p in files])
    order = model.module_order()
    out = {f"{m.module}.py": render_module(model, m) for m in order}
    out["series.py"] = render_series(order)
    return {name: ruff_format(text, f"services/messages/{name}") for name, text in out.items()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mdm-dir", type=Path, default=DEFAULT_MDM_DIR)
    ap.add_argument("--out-dir", type=Path, default=DEFAULT_OUT_DIR)
    ap.add_argument("--check", action="store_true", help="exit 1 if the files are out of date")
    args = ap.parse_args(argv)
    try:
        files = generate(args.mdm_dir)
    except (GenError, OSError) as exc:
        print(f"gen_lmcp: {exc}", file=sys.stderr)
        return 2
    stale = []
    for name, text in files.items():
        path = args.out_dir / name
        old = path.read_text() if path.exists() else None
        if old != text:
            stale.append(name)
            if not args.check:
                path.write_text(text)
    if args.check and stale:
        print("gen_lmcp: out of date: " + ", ".join(stale), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
