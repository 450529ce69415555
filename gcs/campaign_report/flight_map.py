"""The map picture of one campaign run: what was planned (gcs/diagram.py) and what was flown.

The planned part is the scenario's AutomationDiagram, gathered by the real
AutomationDiagramDataService from the scenario's messages and the run's AutomationResponses,
so a report map shows zones, tasks and routes exactly as `--diagram-dir` draws them. On top go
each vehicle's flown track (from the run's flight JSON, in the scenario's local frame), where it
ended, and where it came closest to a keep-out zone or first left the keep-in zones, since
those are where clearance and fence expectations fail.
"""

from __future__ import annotations

import io
import json
import math
from dataclasses import dataclass
from pathlib import Path

import matplotlib as mpl
import numpy as np
import shapely
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from gcs.diagram import KEEP_OUT, VEHICLE_COLOURS, draw
from services.automation_diagram import AutomationDiagram, AutomationDiagramDataService
from services.bus import Bus
from services.clock import Clock
from services.messages import LmcpError, cmasi, from_json, impact, uxtask
from services.scenario import Scenario, load_scenario

MAX_TRACK_POINTS = 1500  # per vehicle drawn; clearance is measured on every point
REQUESTS = (cmasi.AutomationRequest, impact.ImpactAutomationRequest, uxtask.TaskAutomationRequest)
BREACH = "#ff00ff"


class MapError(ValueError):
    """A run whose map cannot be drawn (scenario or flight JSON unreadable); says why."""


@dataclass
class Marked:
    """A point of interest on the flown tracks: where, which vehicle, and the text to show."""

    east: float
    north: float
    vehicle: int
    text: str


def flight_map_svg(
    record: dict, base_dir: Path, scenarios: dict[str, Scenario] | None = None
) -> bytes:
    """The run's map as SVG bytes. ``base_dir`` is where the record's relative artifact paths
    start; ``scenarios`` caches loaded scenarios by path across the runs of one report."""
    scenario = _scenario(record, scenarios if scenarios is not None else {})
    flight = _flight(record, base_dir)
    responses = (flight.get("AutomationResponses") or []) if flight else []
    diagram = scenario_diagram(scenario, responses)
    try:
        tracks = _tracks(flight, scenario) if flight else {}
    except (TypeError, AttributeError, ValueError) as exc:
        raise MapError(f"flight JSON Vehicles unreadable: {exc}") from None
    fig = Figure(figsize=(8.5, 6.2), dpi=90)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    draw(ax, diagram)
    extra = _draw_tracks(ax, diagram, tracks)
    ax.autoscale_view()
    title = f"{record.get('id', '?')}: {'passed' if record.get('passed') else 'FAILED'}"
    reason = str(record.get("reason") or "")
    if reason:
        title += f" - {_short(reason, 110)}"
    note = "" if flight else "no flight JSON: planned picture only"
    ax.set_title(_plain(title) + (f"\n{note}" if note else ""), fontsize=10)
    legend = ax.get_legend()
    handles = list(legend.legend_handles) if legend is not None else []
    ax.legend(handles=handles + extra, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    out = io.BytesIO()
    with mpl.rc_context({"svg.fonttype": "none", "svg.hashsalt": "campaign-report"}):
        fig.savefig(out, format="svg", bbox_inches="tight", metadata={"Date": None})
    return out.getvalue()


def scenario_diagram(scenario: Scenario, responses: list[dict]) -> AutomationDiagram:
    """One diagram of the whole scenario: every zone and task, and each vehicle's planned
    waypoints across all the scenario's requests (paired in order with ``responses``)."""
    got: list[AutomationDiagram] = []
    scenario.context.diagram_sink = got.append
    try:
        _gather(scenario, responses)
    except (LmcpError, TypeError, AttributeError, KeyError) as exc:  # a run's broken JSON
        raise MapError(f"flight JSON AutomationResponses unreadable: {exc}") from None
    finally:
        scenario.context.diagram_sink = None
    if not got:
        raise MapError("the diagram service drew nothing")
    return _merge(got, scenario.path.stem)


def _gather(scenario: Scenario, responses: list[dict]) -> None:
    """Feed the scenario's world and each (request, response) pair to the diagram service."""
    bus = Bus(Clock())
    service = bus.add(AutomationDiagramDataService(scenario.context))
    requests = []
    for msg in scenario.objects():
        if isinstance(msg, REQUESTS):
            requests.append(_original(msg))
        else:
            bus.publish(msg)
    bus.run_until_idle()
    if not requests or not responses:  # nothing planned known: draw the whole world
        everything = cmasi.AutomationRequest(
            EntityList=sorted(service.states), TaskList=sorted(service.tasks)
        )
        requests, responses = [everything], [{}]
    for n, (request, answer) in enumerate(zip(requests, responses, strict=False), start=1):
        response = from_json(answer) if answer else cmasi.AutomationResponse()
        bus.publish(uxtask.UniqueAutomationRequest(RequestID=n, OriginalRequest=request))
        bus.publish(uxtask.UniqueAutomationResponse(ResponseID=n, OriginalResponse=response))
        bus.run_until_idle()


def least_clearance(track: np.ndarray, keep_out: list[np.ndarray]) -> tuple[float, int] | None:
    """(metres, index of the track point) where the track comes closest to a keep-out zone;
    0 inside one. ``track`` is an (n, 2) array of (east, north); None with no zone or point."""
    if not len(track) or not keep_out:
        return None
    points = shapely.points(track)
    best = np.min([shapely.distance(shapely.Polygon(ring), points) for ring in keep_out], axis=0)
    k = int(np.argmin(best))
    return float(best[k]), k


def first_breach(track: np.ndarray, keep_in: list[np.ndarray]) -> int | None:
    """Index of the first track point outside every keep-in zone (None: never, or no zone)."""
    if not len(track) or not keep_in:
        return None
    allowed = shapely.union_all([shapely.Polygon(ring) for ring in keep_in])
    outside = np.flatnonzero(~shapely.covers(allowed, shapely.points(track)))
    return int(outside[0]) if len(outside) else None


# -- inputs ---------------------------------------------------------------------------------------
def _scenario(record: dict, cache: dict[str, Scenario]) -> Scenario:
    path = record.get("scenario")
    if not isinstance(path, str) or not path:
        raise MapError("the run names no scenario")
    if path not in cache:
        try:
            cache[path] = load_scenario(path)
        except (OSError, ValueError) as exc:
            raise MapError(f"scenario {path}: {exc}") from None
    return cache[path]


def _flight(record: dict, base_dir: Path) -> dict | None:
    rel = (record.get("artifacts") or {}).get("flight_json")
    if not isinstance(rel, str) or not rel:
        return None
    path = base_dir / rel
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise MapError(f"{rel}: {exc}") from None
    return data if isinstance(data, dict) else None


def _tracks(flight: dict, scenario: Scenario) -> dict[int, np.ndarray]:
    frame = scenario.context.frame
    out: dict[int, np.ndarray] = {}
    for v in flight.get("Vehicles") or []:
        pts = []
        for row in v.get("Track") or []:
            if len(row) >= 3 and all(isinstance(x, int | float) for x in row[1:3]):
                n, e = frame.to_ne(row[1], row[2])
                if math.isfinite(n) and math.isfinite(e):
                    pts.append((e, n))
        if pts:
            out[int(v.get("ID", 0))] = np.asarray(pts, dtype=float)
    return out


def _original(msg) -> cmasi.AutomationRequest:
    if isinstance(msg, impact.ImpactAutomationRequest):
        return msg.TrialRequest
    if isinstance(msg, uxtask.TaskAutomationRequest):
        return msg.OriginalRequest
    return msg


def _merge(diagrams: list[AutomationDiagram], name: str) -> AutomationDiagram:
    first = diagrams[0]
    zones_in = {z.zone_id: z for d in diagrams for z in d.keep_in}
    zones_out = {z.zone_id: z for d in diagrams for z in d.keep_out}
    tasks = {t.task_id: t for d in diagrams for t in d.tasks}
    vehicles: dict = {}
    for d in diagrams:
        for v in d.vehicles:
            if v.vehicle_id in vehicles:
                vehicles[v.vehicle_id].waypoints.extend(v.waypoints)
            else:
                vehicles[v.vehicle_id] = v
    notes = list(dict.fromkeys(n for d in diagrams for n in d.notes))
    first.keep_in, first.keep_out = list(zones_in.values()), list(zones_out.values())
    first.tasks, first.vehicles, first.notes = list(tasks.values()), list(vehicles.values()), notes
    first.scenario = name
    return first


# -- drawing --------------------------------------------------------------------------------------
def _draw_tracks(ax, d: AutomationDiagram, tracks: dict[int, np.ndarray]) -> list:
    """Tracks in their vehicle's route colour, with start, end and the marked points;
    returns the legend entries they add."""
    order = [v.vehicle_id for v in d.vehicles]
    order += [vid for vid in sorted(tracks) if vid not in order]
    keep_out = [np.asarray(z.ring, dtype=float) for z in d.keep_out]
    keep_in = [np.asarray(z.ring, dtype=float) for z in d.keep_in]
    marked: list[tuple[Marked, str]] = []
    closest: Marked | None = None
    closest_m = math.inf
    for vid, track in sorted(tracks.items()):
        colour = VEHICLE_COLOURS[order.index(vid) % len(VEHICLE_COLOURS)]
        step = max(1, math.ceil(len(track) / MAX_TRACK_POINTS))
        shown = np.vstack([track[::step], track[-1:]])
        dark = tuple(0.55 * c for c in to_rgb(colour))  # apart from the planned route under it
        ax.plot(shown[:, 0], shown[:, 1], color=dark, lw=1.1, zorder=5, gid=f"track-{vid}")
        ax.plot(*track[-1], marker="s", ms=6, color=dark, markeredgecolor="black", zorder=5)
        gap = least_clearance(track, keep_out)
        if gap is not None and gap[0] < closest_m:
            closest_m = gap[0]
            e, n = track[gap[1]]
            closest = Marked(e, n, vid, f"V{vid} least keep-out clearance {gap[0]:.1f} m")
        out = first_breach(track, keep_in)
        if out is not None:
            e, n = track[out]
            marked.append((Marked(e, n, vid, f"V{vid} leaves keep-in"), BREACH))
    if closest is not None:
        marked.append((closest, KEEP_OUT))
    for m, colour in marked:
        ax.plot(m.east, m.north, marker="*", ms=16, color=colour, markeredgecolor="black", zorder=6)
        ax.annotate(
            m.text,
            (m.east, m.north),
            textcoords="offset points",
            xytext=(8, -12),
            fontsize=8,
            color=colour,
            bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": colour},
            zorder=7,
        )
    if not tracks:
        return []
    handles = [
        Line2D([], [], color="#333333", lw=1.1, label="flown track (darker)"),
        Line2D([], [], ls="none", marker="s", ms=6, color="#333333", label="track end"),
    ]
    if closest is not None:
        handles.append(
            Line2D([], [], ls="none", marker="*", ms=10, color=KEEP_OUT, label="least clearance")
        )
    if any(colour == BREACH for _, colour in marked):
        handles.append(
            Line2D([], [], ls="none", marker="*", ms=10, color=BREACH, label="keep-in breach")
        )
    return handles


def _short(text: str, limit: int) -> str:
    text = " ".join(text.split())
    return text if len(text) <= limit else text[: limit - 1] + "…"


def _plain(text: str) -> str:
    """Text matplotlib shows as written: a '$' would otherwise start mathtext."""
    return text.replace("$", r"\$")
