"""Lenient XML reading: the first root element of a text, strictly where it is well-formed, else
what lxml's recovering parser reads of it, as OpenUxAS's own lenient reader would.

Real OpenUxAS files are cut off before their closing tags, or hold a comment with ``--`` in
it; :func:`parse_lenient` reads them and says, in a :class:`Recovery`, where the strict parse
failed and what of the cut-off end was taken or left out, for the one warning line the readers
(services.messages.lmcp_xml, services.scenario) record.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import TYPE_CHECKING
from xml.parsers import expat

if TYPE_CHECKING:  # lxml is imported where a text needs recovering: most never do
    from lxml import etree as lxml_etree

from services.messages.model import LmcpError

# expat's errors for a text that ends before its elements do
_CUT_OFF = {
    expat.errors.codes[m]
    for m in (
        expat.errors.XML_ERROR_NO_ELEMENTS,
        expat.errors.XML_ERROR_UNCLOSED_TOKEN,
        expat.errors.XML_ERROR_PARTIAL_CHAR,
        expat.errors.XML_ERROR_UNCLOSED_CDATA_SECTION,
    )
}


def strip_hash_lines(text: str) -> str:
    """Drop the ``#`` lines OpenUxAS files may carry before the XML starts.

    Only lines ahead of the first element go: inside the XML a line may well begin with ``#``
    (a string value written across lines), and it must survive a round trip."""
    lines = text.lstrip("\ufeff").split("\n")
    i = 0
    while i < len(lines) and (not lines[i].strip() or lines[i].lstrip().startswith("#")):
        i += 1
    return "\n".join(lines[i:]).lstrip()


@dataclass
class Recovery:
    """How a text that is not well-formed XML was read: where and why the strict parse failed,
    and what of its cut-off end was taken or left out."""

    line: int
    problem: str
    cut: ET.Element | None = None  # the childless element the text ends in: its value may be cut
    cut_parent: ET.Element | None = None
    left_out: str = ""

    def drop_cut_value(self) -> bool:
        """Leave out the element the text ends in (its cut value does not read); False if none."""
        if self.cut is None or self.cut_parent is None:
            return False
        self.cut_parent.remove(self.cut)
        self.left_out = (
            f"its last element <{self.cut.tag}> is cut off and left out"
            f" ('{_shown(self.cut.text)}' does not read)"
        )
        self.cut = None
        return True

    def note(self, label: str, what: str) -> str:
        """The one warning line: the file, the line of the error, the problem, what was read."""
        tail = f"; {self.left_out}" if self.left_out else ""
        if self.cut is not None and (self.cut.text or "").strip():
            tail += (
                f"; its last element <{self.cut.tag}> is cut off: took '{_shown(self.cut.text)}'"
            )
        return f"{label}: line {self.line}: {self.problem}; read what was there: {what}{tail}"

    def find_cut(self, root: ET.Element, opened: list[ET.Element]) -> None:
        """Find, in the recovered tree, the element the text ends inside (``opened``: the strict
        parser's open elements at the end). A start tag the text ends inside is left out: lxml
        makes an empty element of it, which would read as a default object or value."""
        el, parent = root, None
        for depth, seen in enumerate(opened):
            if el.tag != seen.tag:
                return
            if depth + 1 < len(opened):
                if not len(el):
                    return
                parent, el = el, el[-1]
        if len(el) > len(opened[-1]):
            self.left_out = f"its last element <{el[-1].tag}> is cut off inside its tag, left out"
            el.remove(el[-1])
        elif not len(el):
            self.cut, self.cut_parent = el, parent


def parse_lenient(text: str, label: str) -> tuple[ET.Element, Recovery | None]:
    """The first root element of an XML text, and how it was recovered (None: well-formed).

    Where the strict parse fails, lxml's recovering parser reads what it can; a text from which
    no root element can be read raises LmcpError naming ``label``."""
    kept = strip_hash_lines(text)
    if not kept:
        raise LmcpError(f"{label}: no XML element found")
    root, error, opened = _strict(kept)
    if error is None:
        return root, None
    line, column = error.position
    line += text.count("\n") - kept.count("\n")  # the file's line: '#' lines count too
    nothing = LmcpError(
        f"{label}: not well-formed XML: {expat.ErrorString(error.code)}: line {line}, "
        f"column {column}; nothing in it can be read"
    )
    problem = _problem(kept, error)
    data, recovered = _recover(kept)
    if recovered is None:
        raise nothing
    if data != kept:  # a misread comment was ended: the rest may well be well-formed now
        repaired, error, opened = _strict(data)
        if error is None:
            return repaired, Recovery(line, problem)
    root, recovery = _to_etree(recovered), Recovery(line, problem)
    if error.code in _CUT_OFF:
        if not opened:
            raise nothing  # the text ends inside its root's start tag
        recovery.find_cut(root, opened)
    return root, recovery


def _strict(text: str) -> tuple[ET.Element | None, ET.ParseError | None, list[ET.Element]]:
    """The first root element, read strictly; or the error and the elements open at it."""
    parser = ET.XMLPullParser(events=("start", "end"))
    opened: list[ET.Element] = []
    try:
        parser.feed(text)
        for event, el in parser.read_events():
            if event == "start":
                opened.append(el)
            else:
                opened.pop()
                if not opened:
                    return el, None, []
        parser.close()
    except ET.ParseError as exc:
        return None, exc, opened
    exc = ET.ParseError("no element found")  # expat always raises first; kept for the types
    exc.code, exc.position = expat.errors.codes[expat.errors.XML_ERROR_NO_ELEMENTS], (1, 0)
    return None, exc, opened


def _problem(text: str, error: ET.ParseError) -> str:
    what = expat.ErrorString(error.code)
    if error.code in _CUT_OFF:
        return f"XML cut off ({what})"
    at = _offset(text, error.position)
    if at >= 2 and text[at - 2 : at] == "--":
        return f"'--' inside a comment ({what})"
    return f"malformed XML ({what})"


def _offset(text: str, position: tuple[int, int]) -> int:
    """The index in ``text`` of an expat (line, column)."""
    line, column = position
    start = 0
    for _ in range(line - 1):
        start = text.find("\n", start) + 1
        if start == 0:
            return -1
    return start + column


def _recover(text: str) -> tuple[str, lxml_etree._Element | None]:
    """lxml's recovering parse of ``text`` (its root element or None), and the text parsed.

    libxml2 (2.14) misses the end of a comment written ``--->``: it reads on to the next
    ``-->``, swallowing the elements between, or to the end. Where the parse shows that (a
    comment holding ``-->``, or no root where the strict parser stopped at a ``--->``), that
    comment is ended where XML and OpenUxAS's pugixml end it, by blanking its extra ``-``
    (which keeps every line and column), and the text parsed again."""
    root = None
    for _ in range(text.count("--->") + 1):
        root = _lxml_root(text)
        at = _misread_comment(text, root)
        if at is None:
            break
        text = text[:at] + " " + text[at + 1 :]
    return text, root


def _lxml_root(text: str) -> lxml_etree._Element | None:
    from lxml import etree as lxml_etree

    parser = lxml_etree.XMLParser(recover=True, no_network=True, remove_pis=True, encoding="utf-8")
    try:
        return lxml_etree.fromstring(text.encode("utf-8", errors="replace"), parser)
    except (lxml_etree.XMLSyntaxError, ValueError):
        return None


def _misread_comment(text: str, root: lxml_etree._Element | None) -> int | None:
    """The index of the extra ``-`` of a ``--->`` comment end libxml2 read past, or None."""
    if "--->" not in text:
        return None
    _, error, _ = _strict(text)
    at = -1 if error is None else _offset(text, error.position) - 2
    if at >= 0 and text.startswith("--->", at):
        return at
    if root is None:
        return None
    from lxml import etree as lxml_etree

    for node in (*root.itersiblings(preceding=True), *root.iter(lxml_etree.Comment)):
        if node.tag is not lxml_etree.Comment:
            continue
        body = node.text or ""
        end = body.find("-->")
        if end > 0 and body[end - 1] == "-":
            start = text.find(f"<!--{body}-->")
            if start >= 0:
                return start + 4 + end - 1
    return None


def _to_etree(el: lxml_etree._Element) -> ET.Element:
    """An lxml element as an ElementTree one: elements only, as the strict parser gives them."""
    out = ET.Element(el.tag, dict(el.attrib))
    out.text, last = el.text, None
    for child in el:
        if isinstance(child.tag, str):
            last = _to_etree(child)
            last.tail = child.tail
            out.append(last)
        elif child.tail:  # the text after a comment or an entity it did not know
            if last is None:
                out.text = (out.text or "") + child.tail
            else:
                last.tail = (last.tail or "") + child.tail
    return out


def summary(root: ET.Element, name: str | None = None) -> str:
    """What was read, for a warning: "an AirVehicleState with 4 elements" (default name: <tag>)."""
    name = name or f"<{root.tag}>"
    n = sum(1 for _ in root.iter()) - 1
    article = "an " if name[0] in "AEIOU" else "a " if name[0].isalpha() else ""
    return f"{article}{name} with {n} element{'' if n == 1 else 's'}"


def _shown(text: str | None) -> str:
    words = " ".join((text or "").split())
    return words if len(words) <= 40 else words[:37] + "..."
