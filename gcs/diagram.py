"""Drawing an AutomationDiagram (services/automation_diagram.py) for a person to look at.

One map per planned request, in the scenario's local frame (east right, north up, metres, equal
aspect): keep-in zones as green outlines, keep-out zones filled red, each task in a marker and
colour of its type with its TaskID, each vehicle's route in its own colour (on-task legs solid
and thick, transit legs dashed, arrows along the way, loiter circles dotted) from a start marker.
matplotlib's object API with the Agg canvas is used, never pyplot, so nothing global changes.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib as mpl
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Polygon

from services.automation_diagram import AutomationDiagram, TaskFigure, VehicleRoute

KEEP_IN = "#2e8b57"
KEEP_OUT = "#d62728"
VEHICLE_COLOURS = ("#1f77b4", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22")
TASK_STYLES = {  # LMCP task type → (marker, colour)
    "PointSearchTask": ("o", "#000000"),
    "ImpactPointSearchTask": ("o", "#555555"),
    "LineSearchTask": ("s", "#6a3d9a"),
    "ImpactLineSearchTask": ("s", "#8e6bbf"),
    "AreaSearchTask": ("h", "#b15928"),
    "AngledAreaSearchTask": ("h", "#d08c4f"),
    "PatternSearchTask": ("*", "#b15928"),
    "LoiterTask": ("P", "#006d77"),
    "MustFlyTask": ("X", "#e31a1c"),
    "WatchTask": ("D", "#33a02c"),
    "MultiVehicleWatchTask": ("D", "#1b7a1b"),
    "EscortTask": ("v", "#1f78b4"),
    "CommRelayTask": ("p", "#a6761d"),
    "CordonTask": ("8", "#666666"),
    "BlockadeTask": ("d", "#7f0000"),
    "RendezvousTask": ("^", "#e7298a"),
}
OTHER_TASK = ("o", "#444444")
MAX_ARROWS = 24


def render(diagram: AutomationDiagram, path: str | Path) -> list[Path]:
    """Write the diagram as SVG at ``path`` (its suffix made .svg), and as PNG too when
    ``path`` ends in .png; returns the files written."""
    path = Path(path)
    fig = Figure(figsize=(11.0, 8.5), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    draw(ax, diagram)
    out = [path.with_suffix(".svg")]
    if path.suffix.lower() == ".png":
        out.append(path)
    # text stays text in the SVG (searchable, selectable); ids do not change between runs
    with mpl.rc_context({"svg.fonttype": "none", "svg.hashsalt": "automation-diagram"}):
        for target in out:
            kind = target.suffix.lstrip(".").lower()
            meta = {"Date": None} if kind == "svg" else {}
            fig.savefig(target, format=kind, bbox_inches="tight", metadata=meta)
    return out


# -- drawing --------------------------------------------------------------------------------------
def draw(ax, d: AutomationDiagram) -> None:
    """Draw the diagram on ``ax``; public so other pictures (the campaign report's flight maps)
    can draw on top of it."""
    for z in d.keep_in:
        ax.add_patch(
            Polygon(
                z.ring,
                closed=True,
                fill=False,
                edgecolor=KEEP_IN,
                lw=2.0,
                gid=f"keep-in-{z.zone_id}",
            )
        )
        _zone_label(ax, z.ring, f"keep-in {z.zone_id}", KEEP_IN)
    for z in d.keep_out:
        ax.add_patch(
            Polygon(
                z.ring,
                closed=True,
                facecolor=KEEP_OUT,
                alpha=0.3,
                edgecolor=KEEP_OUT,
                lw=1.5,
                gid=f"keep-out-{z.zone_id}",
            )
        )
        _zone_label(ax, z.ring, f"keep-out {z.zone_id}", "#8b0000")
    for t in d.tasks:
        _task(ax, t)
    for k, v in enumerate(d.vehicles):
        _route(ax, v, VEHICLE_COLOURS[k % len(VEHICLE_COLOURS)])
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.grid(True, alpha=0.3)
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    title = f"AutomationDiagram: request {d.request_id}"
    if d.scenario:
        title += f" of {d.scenario}"
    if d.sandbox:
        title += " (sandbox)"
    origin = f"local frame origin {d.frame.lat0:.6f}°, {d.frame.lon0:.6f}°"
    region = f"operating region {d.region_id}" if d.region_id else "no operating region"
    when = (
        f"requested at t = {d.requested_ms / 1000:.1f} s, planned by {d.answered_ms / 1000:.1f} s"
    )
    ax.set_title(f"{title}\n{region}; {when}; {origin}", fontsize=12, linespacing=1.6)
    if d.notes:
        shown = d.notes[:6] + ([f"… {len(d.notes) - 6} more"] if len(d.notes) > 6 else [])
        ax.text(
            0.01,
            0.01,
            "\n".join(shown),
            transform=ax.transAxes,
            fontsize=7,
            va="bottom",
            color="#8b0000",
            bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "#cccccc"},
        )
    ax.legend(handles=_legend(d), loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)


def _zone_label(ax, ring, text, colour) -> None:
    e = sum(p[0] for p in ring) / len(ring)
    n = sum(p[1] for p in ring) / len(ring)
    ax.text(e, n, text, fontsize=7, color=colour, ha="center", va="center")


def _task(ax, t: TaskFigure) -> None:
    marker, colour = TASK_STYLES.get(t.kind, OTHER_TASK)
    gid = f"task-{t.task_id}"
    for k, ring in enumerate(t.areas):
        ax.add_patch(
            Polygon(
                ring,
                closed=True,
                fill=False,
                edgecolor=colour,
                lw=1.2,
                ls="--",
                hatch="..",
                gid=f"{gid}-area-{k}",
            )
        )
    for k, line in enumerate(t.lines):
        xs, ys = [p[0] for p in line], [p[1] for p in line]
        ax.plot(xs, ys, color=colour, lw=2.0, ls="-.", zorder=4, gid=f"{gid}-line-{k}")
    spots = list(t.points) + [p for _, p in t.entities]
    if spots:
        ax.plot(
            [p[0] for p in spots],
            [p[1] for p in spots],
            ls="none",
            marker=marker,
            ms=9,
            color=colour,
            markeredgecolor="white",
            zorder=4,
            gid=f"{gid}-points",
        )
    for eid, p in t.entities:
        ax.annotate(f"entity {eid}", p, textcoords="offset points", xytext=(6, -10), fontsize=7)
    anchor = _anchor(t)
    if anchor is not None:
        ax.annotate(
            f"T{t.task_id}",
            anchor,
            textcoords="offset points",
            xytext=(7, 7),
            fontsize=9,
            fontweight="bold",
            color=colour,
        )


def _anchor(t: TaskFigure):
    if t.points:
        return t.points[0]
    if t.entities:
        return t.entities[0][1]
    if t.lines:
        return t.lines[0][0]
    if t.areas:
        ring = t.areas[0]
        return (sum(p[0] for p in ring) / len(ring), max(p[1] for p in ring))
    return None


def _route(ax, v: VehicleRoute, colour: str) -> None:
    gid = f"route-{v.vehicle_id}"
    pts = [(w.east, w.north) for w in v.waypoints]
    if v.start is not None:
        ax.plot(
            *v.start,
            marker="^",
            ms=12,
            color=colour,
            markeredgecolor="black",
            gid=f"start-{v.vehicle_id}",
        )
        h = math.radians(v.start_heading)
        ax.annotate(
            f"V{v.vehicle_id}",
            v.start,
            textcoords="offset points",
            xytext=(-14 - 10 * math.sin(h), -16 - 10 * math.cos(h)),
            fontsize=9,
            fontweight="bold",
            color=colour,
        )
    if not pts:
        return
    on_task, transit = [], []
    for a, b in zip(v.waypoints, v.waypoints[1:], strict=False):
        leg = [(a.east, a.north), (b.east, b.north)]
        (on_task if set(a.tasks) & set(b.tasks) else transit).append(leg)
    if transit:
        ax.add_collection(
            LineCollection(
                transit, colors=colour, linewidths=1.5, linestyles="--", gid=f"{gid}-transit"
            )
        )
    if on_task:
        ax.add_collection(
            LineCollection(on_task, colors=colour, linewidths=3.0, gid=f"{gid}-on-task")
        )
    ax.plot(
        [w.east for w in v.waypoints if w.tasks],
        [w.north for w in v.waypoints if w.tasks],
        ls="none",
        marker="o",
        ms=4,
        color=colour,
        gid=f"{gid}-waypoints",
    )
    for w in v.waypoints:
        if w.loiter_radius > 0:
            ax.add_patch(
                Circle(
                    (w.east, w.north), w.loiter_radius, fill=False, ls=":", lw=1.5, edgecolor=colour
                )
            )
    _arrows(ax, pts, colour)


def _arrows(ax, pts, colour) -> None:
    legs = [(a, b) for a, b in zip(pts, pts[1:], strict=False) if math.dist(a, b) > 1.0]
    if not legs:
        return
    span = max(math.dist(pts[0], p) for p in pts) or 1.0
    long_legs = [leg for leg in legs if math.dist(*leg) > span / 40.0] or legs
    step = max(1, math.ceil(len(long_legs) / MAX_ARROWS))
    for a, b in long_legs[::step]:
        mid = ((a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0)
        d = math.dist(a, b)
        tip = (mid[0] + (b[0] - a[0]) / d, mid[1] + (b[1] - a[1]) / d)
        ax.annotate(
            "",
            xy=tip,
            xytext=mid,
            arrowprops={"arrowstyle": "-|>", "color": colour, "lw": 1.2, "mutation_scale": 14},
        )


def _legend(d: AutomationDiagram) -> list:
    handles: list = []
    if d.keep_in:
        handles.append(
            Polygon([(0, 0)], fill=False, edgecolor=KEEP_IN, lw=2.0, label="keep-in zone")
        )
    if d.keep_out:
        handles.append(
            Polygon(
                [(0, 0)], facecolor=KEEP_OUT, alpha=0.3, edgecolor=KEEP_OUT, label="keep-out zone"
            )
        )
    for kind in dict.fromkeys(t.kind for t in d.tasks):
        marker, colour = TASK_STYLES.get(kind, OTHER_TASK)
        handles.append(Line2D([], [], ls="none", marker=marker, ms=8, color=colour, label=kind))
    for k, v in enumerate(d.vehicles):
        colour = VEHICLE_COLOURS[k % len(VEHICLE_COLOURS)]
        tasks = sorted({t for w in v.waypoints for t in w.tasks})
        what = f"tasks {', '.join(map(str, tasks))}" if tasks else "no tasks"
        handles.append(
            Line2D(
                [], [], color=colour, lw=2.0, marker="^", label=f"vehicle {v.vehicle_id} ({what})"
            )
        )
    if d.vehicles:
        handles.append(Line2D([], [], color="#333333", lw=3.0, label="on task"))
        handles.append(Line2D([], [], color="#333333", lw=1.5, ls="--", label="transit"))
    return handles
