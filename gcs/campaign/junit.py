"""The campaign as JUnit XML, the format CI systems read: one testsuite per scenario, one
testcase per run (named by run id and variation), a <failure> with the reason of a failed run."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from gcs.campaign.variations import label


def junit_tree(records: list[dict], name: str = "gcs campaign") -> ET.ElementTree:
    """The <testsuites> of the records, scenarios in order of first appearance."""
    suites: dict[str, list[dict]] = {}
    for rec in records:
        suites.setdefault(rec["scenario_name"], []).append(rec)
    root = ET.Element("testsuites", name=name)
    _counts(root, records)
    for scenario, recs in suites.items():
        suite = ET.SubElement(root, "testsuite", name=scenario)
        _counts(suite, recs)
        props = ET.SubElement(suite, "properties")
        ET.SubElement(props, "property", name="scenario", value=recs[0]["scenario"])
        for rec in recs:
            case = ET.SubElement(
                suite,
                "testcase",
                classname=f"campaign.{scenario}",
                name=f"{rec['id']} {label(rec['variation'])}".strip(),
                time=_seconds(rec),
            )
            if not rec["passed"]:
                kinds = ",".join(dict.fromkeys(f["expect"] for f in rec["failures"]))
                failure = ET.SubElement(case, "failure", message=rec["reason"], type=kinds)
                failure.text = "\n".join(f["text"] for f in rec["failures"])
            stderr = rec["artifacts"].get("stderr")
            if stderr:
                ET.SubElement(case, "system-out").text = f"stderr: {stderr}"
    ET.indent(root)
    return ET.ElementTree(root)


def write_junit(path: Path, records: list[dict]) -> Path:
    """DIR/junit.xml."""
    junit_tree(records).write(path, encoding="utf-8", xml_declaration=True)
    return path


def _counts(elem: ET.Element, records: list[dict]) -> None:
    elem.set("tests", str(len(records)))
    elem.set("failures", str(sum(1 for r in records if not r["passed"])))
    elem.set("errors", "0")
    elem.set("time", f"{sum(float(_seconds(r)) for r in records):.2f}")


def _seconds(rec: dict) -> str:
    return f"{rec['metrics'].get('wall_s') or 0.0:.2f}"
