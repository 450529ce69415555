"""The campaign report page: DIR/report.html from the campaign's run records (DIR/runs.jsonl).

One self-contained HTML file a person opens from the results folder or a CI artifact: CSS
inline, every picture an SVG in a data: URI (one document each, so ids inside the pictures
never collide), links only to the run's own files relative to DIR. Sections: summary,
pass/fail matrix (scenario x draw), metric distributions, a map of every failed flight, and a
table of all runs. Every piece of text from the records is escaped.
"""

from __future__ import annotations

import base64
import html
import json
import os
import re
from collections import Counter
from pathlib import Path
from urllib.parse import quote

from gcs.campaign_report.flight_map import MapError, flight_map_svg
from gcs.campaign_report.plots import distributions, strip_plot_svg, summary
from services.scenario import Scenario

REPORT = "report.html"
KEY_METRICS = (  # (metric, column heading) in the table of all runs
    ("scenario_s", "sim s"),
    ("wall_s", "wall s"),
    ("min_keepout_clearance_m", "keep-out clearance m"),
    ("fence_breaches", "fence breaches"),
    ("energy_left_pct", "energy left %"),
    ("max_telemetry_latency_ms", "max latency ms"),
)
FILES = (  # (artifact key, link text), in this order; other artifacts follow by name
    ("flight_json", "flight.json"),
    ("rrd", "rrd"),
    ("bus_log", "bus log"),
    ("stderr", "stderr"),
)
CSS = """
body { font-family: system-ui, sans-serif; margin: 1.5em; color: #222; }
h1 { font-size: 1.5em; } h2 { margin-top: 1.8em; border-bottom: 1px solid #ccc; }
nav a { margin-right: 1em; }
table { border-collapse: collapse; font-size: 0.85em; }
th, td { border: 1px solid #ccc; padding: 3px 6px; vertical-align: top; text-align: left; }
th { background: #f3f3f3; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
.pass { background: #e3f4e3; } .fail { background: #f9d6d5; }
.matrix td { min-width: 5em; max-width: 16em; }
.matrix a { font-weight: bold; text-decoration: none; color: inherit; }
.var { color: #555; font-size: 0.85em; } .reason { color: #8b0000; font-size: 0.85em; }
.plots { display: flex; flex-wrap: wrap; gap: 0.8em; }
figure { margin: 0; } figcaption { font-size: 0.8em; color: #444; max-width: 60em; }
.plots figcaption { max-width: 24em; }
.maps figure { margin-bottom: 1.5em; } .maps img { max-width: 100%; border: 1px solid #ddd; }
.missing { color: #999; text-decoration: line-through; }
.note { color: #8b0000; }
"""


def write_report(out_dir: Path, records: list[dict], spec_title: str = "") -> Path:
    """Write DIR/report.html for the runs and return its path; runs whose map cannot be drawn
    get a note saying why instead of a picture, never a failed report."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    anchors = _anchors(records)
    title = f"Campaign report: {spec_title}" if spec_title else "Campaign report"
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{_e(title)}</title><style>{CSS}</style></head><body>",
        f"<h1>{_e(title)}</h1>",
        '<nav><a href="#summary">summary</a><a href="#matrix">pass/fail matrix</a>'
        '<a href="#metrics">metric distributions</a><a href="#maps">failed flights</a>'
        '<a href="#runs">all runs</a></nav>',
        _summary(records),
        _matrix(records, anchors),
        _metrics(records),
        _maps(records, anchors, out_dir),
        _runs_table(records, anchors, out_dir),
        "</body></html>",
    ]
    path = out_dir / REPORT
    path.write_text("\n".join(parts) + "\n", encoding="utf-8")
    return path


def read_runs(path: Path) -> list[dict]:
    """The run records of a runs.jsonl file (blank lines skipped)."""
    text = Path(path).read_text(encoding="utf-8")
    return [json.loads(line) for line in text.splitlines() if line.strip()]


# -- sections -------------------------------------------------------------------------------------
def _summary(records: list[dict]) -> str:
    passed = sum(1 for r in records if r.get("passed"))
    failed = len(records) - passed
    rate = f"{100.0 * passed / len(records):.1f} %" if records else "-"
    walls = [w for r in records if _is_number(w := _metric(r, "wall_s"))]
    sims = [s for r in records if _is_number(s := _metric(r, "scenario_s"))]
    rows = [
        ("runs", len(records)),
        ("passed", passed),
        ("failed", failed),
        ("pass rate", rate),
        ("total wall (sum over runs)", f"{sum(walls):.1f} s" if walls else "-"),
        ("total simulated", f"{sum(sims):.1f} s" if sims else "-"),
    ]
    out = ['<section id="summary"><h2>Summary</h2><table>']
    out += [f"<tr><th>{_e(k)}</th><td class='num'>{_e(v)}</td></tr>" for k, v in rows]
    out.append("</table><h3>Per scenario</h3><table>")
    out.append(
        "<tr><th>scenario</th><th>runs</th><th>passed</th><th>failed</th>"
        "<th>pass rate</th><th>failure reasons</th></tr>"
    )
    for key, runs in _by_scenario(records).items():
        ok = sum(1 for r in runs if r.get("passed"))
        reasons = Counter(_reason_kind(r) for r in runs if not r.get("passed"))
        why = "; ".join(f"{k} ({n})" for k, n in reasons.most_common())
        cls = "pass" if ok == len(runs) else "fail"
        out.append(
            f"<tr class='{cls}'><td title='{_e(key)}'>{_e(_scenario_name(runs[0]))}</td>"
            f"<td class='num'>{len(runs)}</td><td class='num'>{ok}</td>"
            f"<td class='num'>{len(runs) - ok}</td>"
            f"<td class='num'>{100.0 * ok / len(runs):.1f} %</td><td>{_e(why)}</td></tr>"
        )
    out.append("</table></section>")
    return "\n".join(out)


def _matrix(records: list[dict], anchors: list[str]) -> str:
    index = {id(r): k for k, r in enumerate(records)}
    groups = _by_scenario(records)
    draws = sorted({_draw(r, groups) for r in records})
    out = ['<section id="matrix"><h2>Pass/fail per scenario and variation</h2>']
    out.append(
        "<p>One column per draw; a cell's tooltip and text give the variation values; "
        "failed cells are red with the reason. Click a cell for its row below.</p>"
    )
    out.append("<table class='matrix'><tr><th>scenario</th>")
    out += [f"<th>draw {_e(d)}</th>" for d in draws]
    out.append("</tr>")
    for key, runs in groups.items():
        cells = {d: [r for r in runs if _draw(r, groups) == d] for d in draws}
        out.append(f"<tr><th title='{_e(key)}'>{_e(_scenario_name(runs[0]))}</th>")
        for d in draws:
            here = cells[d]
            if not here:
                out.append("<td></td>")
                continue
            cls = "pass" if all(r.get("passed") for r in here) else "fail"
            tip = " | ".join(_variation_text(r) for r in here)
            body = []
            for r in here:
                mark = "&#10003;" if r.get("passed") else "&#10007;"
                body.append(f"<a href='#{anchors[index[id(r)]]}'>{mark} {_e(r.get('id', ''))}</a>")
                body.append(f"<div class='var'>{_e(_variation_text(r))}</div>")
                if not r.get("passed"):
                    body.append(f"<div class='reason'>{_e(r.get('reason') or 'failed')}</div>")
            out.append(f"<td class='{cls}' title='{_e(tip)}'>{''.join(body)}</td>")
        out.append("</tr>")
    out.append("</table></section>")
    return "\n".join(out)


def _metrics(records: list[dict]) -> str:
    out = ['<section id="metrics"><h2>Metric distributions</h2>']
    out.append(
        "<p>Each dot is one run (green: passed, red: failed); a dashed line is the "
        "limit an expectation set on the metric.</p><div class='plots'>"
    )
    found = distributions(records)
    for d in found:
        caption = f"passed: {summary(d.passed)}; failed: {summary(d.failed)}"
        out.append(
            f"<figure>{_img(strip_plot_svg(d), f'distribution of {d.name}')}"
            f"<figcaption>{_e(caption)}</figcaption></figure>"
        )
    if not found:
        out.append("<p class='note'>No run reported a numeric metric.</p>")
    out.append("</div></section>")
    return "\n".join(out)


def _maps(records: list[dict], anchors: list[str], out_dir: Path) -> str:
    out = ['<section id="maps" class="maps"><h2>Failed flights</h2>']
    failed = [(k, r) for k, r in enumerate(records) if not r.get("passed")]
    if not failed:
        out.append("<p>Every run passed.</p>")
    else:
        out.append(
            "<p>Zones (keep-in green, keep-out red), tasks, planned routes (thick on "
            "task, dashed in transit) and flown tracks (thin, ending in a square); a star "
            "marks the least keep-out clearance and where a track left the keep-in "
            "zones.</p>"
        )
    cache: dict[str, Scenario] = {}
    for k, r in failed:
        rid = str(r.get("id", ""))
        caption = f"<a href='#{anchors[k]}'>{_e(rid)}</a>: {_e(r.get('reason') or 'failed')}"
        try:
            picture = _img(flight_map_svg(r, out_dir, cache), f"map of run {rid}")
        except MapError as exc:
            picture = f"<p class='note'>No map: {_e(exc)}</p>"
        out.append(
            f"<figure id='map-{anchors[k]}'>{picture}<figcaption>{caption}</figcaption></figure>"
        )
    out.append("</section>")
    return "\n".join(out)


def _runs_table(records: list[dict], anchors: list[str], out_dir: Path) -> str:
    out = ['<section id="runs"><h2>All runs</h2><table>']
    heads = ["id", "scenario", "variation", "passed", "reason", "tasks done"]
    heads += [h for _, h in KEY_METRICS] + ["files"]
    out.append("<tr>" + "".join(f"<th>{_e(h)}</th>" for h in heads) + "</tr>")
    for k, r in enumerate(records):
        ok = bool(r.get("passed"))
        done, assigned = _metric(r, "tasks_completed"), _metric(r, "tasks_assigned")
        cells = [
            f"<td>{_e(r.get('id', ''))}</td>",
            f"<td title='{_e(r.get('scenario', ''))}'>{_e(_scenario_name(r))}</td>",
            f"<td>{_e(_variation_text(r))}</td>",
            f"<td>{'yes' if ok else 'no'}</td>",
            f"<td>{_e(r.get('reason') or '')}</td>",
            f"<td class='num'>{_e(_fmt(done))}/{_e(_fmt(assigned))}</td>",
        ]
        cells += [f"<td class='num'>{_e(_fmt(_metric(r, m)))}</td>" for m, _ in KEY_METRICS]
        cells.append(f"<td>{_files(r, out_dir)}</td>")
        cls = "pass" if ok else "fail"
        out.append(f"<tr id='{anchors[k]}' class='{cls}'>{''.join(cells)}</tr>")
    out.append("</table></section>")
    return "\n".join(out)


# -- pieces ---------------------------------------------------------------------------------------
def _files(record: dict, out_dir: Path) -> str:
    artifacts = record.get("artifacts") or {}
    names = dict(FILES)
    links = []
    for key in [k for k, _ in FILES] + sorted(set(artifacts) - set(names)):
        rel = artifacts.get(key)
        if not isinstance(rel, str) or not rel:
            continue
        label = names.get(key, key)
        if os.path.isabs(rel):
            rel = os.path.relpath(rel, out_dir)
        if (out_dir / rel).exists():
            links.append(f"<a href='{_e(quote(Path(rel).as_posix()))}'>{_e(label)}</a>")
        else:
            links.append(f"<span class='missing' title='not found: {_e(rel)}'>{_e(label)}</span>")
    return " ".join(links)


def _img(svg: bytes, alt: str) -> str:
    data = base64.b64encode(svg).decode("ascii")
    return f"<img src='data:image/svg+xml;base64,{data}' alt='{_e(alt)}'>"


def _anchors(records: list[dict]) -> list[str]:
    """A unique HTML id per run, from its id."""
    seen: set[str] = set()
    out = []
    for k, r in enumerate(records):
        base = "run-" + re.sub(r"[^A-Za-z0-9_.-]", "_", str(r.get("id", k)))
        name = base if base not in seen else f"{base}-{k}"
        seen.add(name)
        out.append(name)
    return out


def _by_scenario(records: list[dict]) -> dict[str, list[dict]]:
    groups: dict[str, list[dict]] = {}
    for r in records:
        groups.setdefault(str(r.get("scenario") or _scenario_name(r)), []).append(r)
    return groups


def _draw(record: dict, groups: dict[str, list[dict]]) -> int:
    draw = record.get("draw")
    if isinstance(draw, int) and not isinstance(draw, bool):
        return draw
    runs = groups[str(record.get("scenario") or _scenario_name(record))]
    return next(k for k, r in enumerate(runs) if r is record)  # no draw: its place in the list


def _scenario_name(record: dict) -> str:
    name = record.get("scenario_name")
    if name:
        return str(name)
    return Path(str(record.get("scenario") or "?")).stem


def _variation_text(record: dict) -> str:
    variation = record.get("variation") or {}
    text = ", ".join(f"{k}={_fmt(v)}" for k, v in variation.items())
    seed = record.get("seed")
    return f"{text} (seed {seed})" if seed is not None and text else text or "no variation"


def _reason_kind(record: dict) -> str:
    """What a failure was about: the first failed expectation, else the reason's start."""
    for f in record.get("failures") or []:
        if isinstance(f, dict) and f.get("expect"):
            return str(f["expect"])
    return str(record.get("reason") or "failed").split(":")[0][:60]


def _metric(record: dict, name: str) -> object:
    return (record.get("metrics") or {}).get(name)


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _fmt(value: object) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.4g}" if abs(value) < 1e6 else f"{value:.0f}"
    return str(value)


def _e(value: object) -> str:
    return html.escape(str(value), quote=True)
