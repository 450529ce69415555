"""Scenario loading: an OpenUxAS cfg XML, an AMASE scenario file, or a folder of LMCP messages.

Loading reads and checks everything up front (every message file, every send time), so a bad
scenario fails before anything runs, with one line naming the file and the problem. What could
only be read leniently (XML cut off or with a bad comment, a struct without its field element)
is kept in ``Scenario.warnings``, one line each, for the caller to show.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

from services.context import ScenarioContext
from services.geometry.frame import LocalFrame
from services.messages import LmcpError, LmcpObject, cmasi, impact, read_xml, uxtask
from services.messages.xml_recovery import Recovery, parse_lenient, summary


class ScenarioError(ValueError):
    """A scenario that cannot be loaded; the message names the file and the problem."""


@dataclass
class ScheduledMessage:
    """One message the scenario sends: first at ``t_ms``, then every ``period_ms``, ``times``."""

    t_ms: int
    msg: LmcpObject
    source: str
    period_ms: int = 0
    times: int = 1


@dataclass
class Scenario:
    path: Path
    kind: str  # "cfg", "amase" or "folder"
    context: ScenarioContext
    services: list[ET.Element] = field(default_factory=list)
    messages: list[ScheduledMessage] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)  # read leniently: file, line and what
    bridges: list[ET.Element] = field(default_factory=list)  # the cfg's <Bridge>s, in order

    @property
    def last_send_ms(self) -> int:
        return max((m.t_ms + m.period_ms * (m.times - 1) for m in self.messages), default=0)

    def objects(self, cls: type[LmcpObject] | None = None) -> list[LmcpObject]:
        """Every scenario message (of ``cls``), in send order."""
        return [m.msg for m in self.messages if cls is None or isinstance(m.msg, cls)]


# Send order for a folder of messages: what the services must know before what refers to it.
_RANKS: tuple[tuple[type, ...], ...] = (
    (cmasi.EntityConfiguration,),
    (cmasi.EntityState,),
    (cmasi.AbstractZone,),
    (cmasi.OperatingRegion,),
    (),  # anything else
    (cmasi.Task,),
    (cmasi.AutomationRequest, impact.ImpactAutomationRequest, uxtask.TaskAutomationRequest),
)
_STEP_MS = 100
_REQUEST_GAP_MS = 2000


def _rank(msg: LmcpObject) -> int:
    for i, kinds in enumerate(_RANKS):
        if kinds and isinstance(msg, kinds):
            return i
    return 4


def schedule_in_order(items: list[tuple[LmcpObject, str]]) -> list[ScheduledMessage]:
    """Give messages send times in a sensible order: configurations, states, zones, regions,
    others, tasks, then requests (after a pause so the tasks are initialised)."""
    ordered = sorted(enumerate(items), key=lambda p: (_rank(p[1][0]), p[0]))
    out, t = [], 0
    for _, (msg, source) in ordered:
        t += _REQUEST_GAP_MS if _rank(msg) == 6 and (not out or _rank(out[-1].msg) != 6) else 0
        t += _STEP_MS
        out.append(ScheduledMessage(t, msg, source))
    return out


def _locations(obj: object):
    """Every Location3D inside an LMCP object, depth first."""
    if isinstance(obj, cmasi.Location3D):
        yield obj
    if isinstance(obj, LmcpObject):
        for spec in obj.LMCP_FIELDS:
            if spec.kind == "struct":
                value = getattr(obj, spec.name)
                for item in value if spec.array else (value,):
                    yield from _locations(item)


def load_scenario(path: str | Path) -> Scenario:
    """Load a cfg file, an AMASE scenario file or a message folder (see DESIGN.md ▶ CLI).

    The scenario's local frame is centred on everything its messages locate; ``warnings`` says
    what had to be read leniently."""
    warnings: list[str] = []
    scenario = _load_any(Path(path), warnings)
    scenario.warnings = warnings
    points = [(loc.Latitude, loc.Longitude) for m in scenario.messages for loc in _locations(m.msg)]
    scenario.context.frame = LocalFrame.around(points)
    return scenario


def _load_any(p: Path, warnings: list[str]) -> Scenario:
    if not p.exists():
        raise ScenarioError(f"{p}: no such file or folder")
    if p.is_dir():
        cfgs = [f for f in sorted(p.glob("*.xml")) if _root_tag(f) == "UxAS"]
        if len(cfgs) == 1:
            return _load_cfg(cfgs[0], warnings)
        return _load_folder(p, warnings)
    tag = _root_tag(p)
    if tag == "UxAS":
        return _load_cfg(p, warnings)
    if tag == "AMASE":
        return _load_amase(p, warnings)
    try:
        msg = read_xml(p, warnings=warnings)
    except LmcpError as exc:
        raise ScenarioError(str(exc)) from None
    return Scenario(
        p, "folder", ScenarioContext(base_dir=p.parent), [], [ScheduledMessage(0, msg, str(p))]
    )


def _parse(path: Path) -> tuple[ET.Element, Recovery | None]:
    """The root element of a cfg or AMASE file, read leniently where it is malformed."""
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read: {exc.strerror or exc}") from None
    try:
        return parse_lenient(text, str(path))
    except LmcpError as exc:
        raise ScenarioError(str(exc)) from None


def _root_tag(path: Path) -> str | None:
    try:
        for _, el in ET.iterparse(path, events=("start",)):
            return el.tag
    except OSError:
        return None
    except (ET.ParseError, LookupError, ValueError):
        # e.g. an unknown or wrong declared encoding: read it as the loaders do, as UTF-8 text
        try:
            return _parse(path)[0].tag
        except ScenarioError:
            return None
    return None


def _int_attr(el: ET.Element, key: str, default: int, where: str) -> int:
    raw = el.get(key)
    if raw is None or not raw.strip():
        return default
    try:
        return int(float(raw))
    except ValueError:
        raise ScenarioError(f"{where}: {key}='{raw}' is not a number") from None


def _load_cfg(path: Path, warnings: list[str]) -> Scenario:
    root, recovery = _parse(path)
    if root.tag != "UxAS":
        raise ScenarioError(f"{path}: root element is <{root.tag}>, expected <UxAS>")
    if recovery is not None:
        warnings.append(recovery.note(str(path), summary(root)))
    ctx = ScenarioContext(
        entity_id=_int_attr(root, "EntityID", 100, str(path)),
        entity_type=root.get("EntityType", "Aircraft"),
        base_dir=path.parent,
    )
    scenario = Scenario(path, "cfg", ctx)
    for el in root.iter("Service"):
        if not el.get("Type"):
            raise ScenarioError(f"{path}: a <Service> element has no Type attribute")
        if el.get("Type") == "SendMessagesService":
            scenario.messages.extend(_send_messages(el, path, warnings))
        scenario.services.append(el)
    for el in root.iter("Bridge"):
        if not el.get("Type"):
            raise ScenarioError(f"{path}: a <Bridge> element has no Type attribute")
        scenario.bridges.append(el)
    scenario.messages.sort(key=lambda m: m.t_ms)  # stable: file order breaks ties
    return scenario


def _message_dir(el: ET.Element, cfg: Path) -> Path:
    rel = el.get("PathToMessageFiles", "")
    direct = (cfg.parent / rel).resolve()
    from_run_dir = (cfg.parent / "RUNDIR" / rel).resolve()  # OpenUxAS runs one level below
    for candidate in (direct, from_run_dir):
        if candidate.is_dir():
            return candidate
    raise ScenarioError(
        f"{cfg}: PathToMessageFiles='{rel}' is not a folder (tried {direct} and {from_run_dir})"
    )


def _send_messages(el: ET.Element, cfg: Path, warnings: list[str]) -> list[ScheduledMessage]:
    folder = _message_dir(el, cfg)
    out = []
    for m in el.iter("Message"):
        name = m.get("MessageFileName")
        if not name:
            raise ScenarioError(f"{cfg}: a <Message> element has no MessageFileName")
        where = f"{cfg}: Message {name}"
        t = _int_attr(m, "SendTime_ms", 0, where)
        period = _int_attr(m, "SendPeriod_ms", 0, where)
        times = _int_attr(m, "NumberTimesToSend", 1, where) if period > 0 else 1
        try:
            msg = read_xml(folder / name, warnings=warnings)
        except LmcpError as exc:
            raise ScenarioError(str(exc)) from None
        out.append(ScheduledMessage(t, msg, str(folder / name), period, max(times, 1)))
    return out


def _load_folder(folder: Path, warnings: list[str]) -> Scenario:
    items = []
    for f in sorted(folder.rglob("*.xml")):
        if _root_tag(f) in ("UxAS", "AMASE"):
            continue
        try:
            items.append((read_xml(f, warnings=warnings), str(f)))
        except LmcpError as exc:
            raise ScenarioError(str(exc)) from None
    if not items:
        raise ScenarioError(f"{folder}: no LMCP message files (*.xml) in this folder")
    return Scenario(
        folder, "folder", ScenarioContext(base_dir=folder), [], schedule_in_order(items)
    )


def _load_amase(path: Path, warnings: list[str]) -> Scenario:
    root, recovery = _parse(path)
    own = len(warnings)  # the file's own warning goes ahead of its events'
    events = root.find("ScenarioEventList")
    if events is None or len(events) == 0:
        raise ScenarioError(f"{path}: AMASE scenario has no ScenarioEventList events")
    items = []
    for i, el in enumerate(events):
        name = f"{path}: event {i + 1}"
        try:
            msg = _read_event(el, name, warnings)
        except ScenarioError:
            # the value a cut-off file ends in may be cut so that it no longer reads: leave it out
            if recovery is None or not any(x is recovery.cut for x in el.iter()):
                raise
            recovery.drop_cut_value()
            msg = _read_event(el, name, warnings)
        items.append((msg, f"{path}#{i + 1}"))
    if recovery is not None:
        warnings.insert(own, recovery.note(str(path), summary(root)))
    return Scenario(
        path, "amase", ScenarioContext(base_dir=path.parent), [], schedule_in_order(items)
    )


def _read_event(el: ET.Element, name: str, warnings: list[str]) -> LmcpObject:
    try:
        return read_xml(ET.tostring(el, encoding="unicode"), name=name, warnings=warnings)
    except LmcpError as exc:
        raise ScenarioError(str(exc)) from None
