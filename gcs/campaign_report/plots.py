"""Metric distributions of a campaign: one small strip plot per metric, passed vs failed.

A strip plot rather than a histogram because campaigns are tens to hundreds of runs: every run
stays visible as its own dot, in a row for passed and a row for failed runs, and the limit an
expectation set on that metric (read from the runs' failures) is drawn as a line. matplotlib's
object API with the Agg canvas, never pyplot, as gcs/diagram.py does.
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass, field

import matplotlib as mpl
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from gcs.campaign.expect import METRICS

PASSED = "#2ca02c"
FAILED = "#d62728"
LIMIT = "#555555"
# the campaign's metrics (gcs.campaign.expect), completion first as people read them; any other
# metric the runs carry follows by name
KNOWN = ("tasks_completed", *(m for m in METRICS if m != "tasks_completed"))


@dataclass
class Distribution:
    """One metric's values over the runs, split by outcome, and the limits expected of it."""

    name: str
    passed: list[float] = field(default_factory=list)
    failed: list[float] = field(default_factory=list)
    limits: list[float] = field(default_factory=list)
    missing: int = 0  # runs where the metric was null or absent

    @property
    def count(self) -> int:
        return len(self.passed) + len(self.failed)


def distributions(records: list[dict]) -> list[Distribution]:
    """Every metric any run reports, known ones first; booleans and text are not plotted."""
    names = {k for r in records for k in (r.get("metrics") or {})}
    ordered = [k for k in KNOWN if k in names] + sorted(names - set(KNOWN))
    out = []
    for name in ordered:
        d = Distribution(name)
        for r in records:
            value = (r.get("metrics") or {}).get(name)
            if _number(value):
                (d.passed if r.get("passed") else d.failed).append(float(value))
            else:
                d.missing += 1
            for f in r.get("failures") or []:
                limit = f.get("limit") if isinstance(f, dict) else None
                if f.get("expect") == name and _number(limit) and limit not in d.limits:
                    d.limits.append(float(limit))
        if d.count:
            out.append(d)
    return out


def strip_plot_svg(d: Distribution) -> bytes:
    """The metric's runs as dots on its axis (passed row above, failed row below) as SVG."""
    fig = Figure(figsize=(3.8, 1.7), dpi=90)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    rows = ((1, d.passed, PASSED, "passed"), (0, d.failed, FAILED, "failed"))
    for row, values, colour, label in rows:
        if values:
            ys = [row + _jitter(k) for k in range(len(values))]
            ax.plot(values, ys, ls="none", marker="o", ms=5, alpha=0.7, color=colour, label=label)
    for limit in d.limits:
        ax.axvline(limit, color=LIMIT, ls="--", lw=1.0)
        ax.annotate(f"limit {limit:g}", (limit, 1.45), fontsize=7, color=LIMIT, ha="left", va="top")
    ax.set_yticks([0, 1], ["failed", "passed"], fontsize=8)
    ax.set_ylim(-0.5, 1.5)
    ax.tick_params(axis="x", labelsize=7)
    ax.grid(True, axis="x", alpha=0.3)
    values = d.passed + d.failed
    lo, hi = min(values + d.limits), max(values + d.limits)
    if lo == hi:  # one value: give the axis some width around it
        pad = abs(lo) * 0.1 or 1.0
        ax.set_xlim(lo - pad, hi + pad)
    ax.set_title(
        f"{d.name} (n={d.count}" + (f", {d.missing} null" if d.missing else "") + ")",
        fontsize=8,
    )
    fig.tight_layout(pad=0.4)
    out = io.BytesIO()
    with mpl.rc_context({"svg.fonttype": "none", "svg.hashsalt": f"metric-{d.name}"}):
        fig.savefig(out, format="svg", metadata={"Date": None})
    return out.getvalue()


def summary(values: list[float]) -> str:
    """min / median / max of the values, for the caption under a plot."""
    if not values:
        return "no values"
    s = sorted(values)
    mid = len(s) // 2
    median = s[mid] if len(s) % 2 else (s[mid - 1] + s[mid]) / 2.0
    return f"min {s[0]:g}, median {median:g}, max {s[-1]:g}"


def _number(value: object) -> bool:
    return (
        isinstance(value, int | float)
        and not isinstance(value, bool)
        and math.isfinite(float(value))
    )


def _jitter(k: int) -> float:
    """A spread in [-0.25, 0.25] that is the same every time (golden-ratio sequence)."""
    return ((k * 0.6180339887498949) % 1.0 - 0.5) * 0.5
