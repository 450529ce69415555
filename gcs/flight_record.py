"""What a flight leaves behind: per vehicle its track, uploads, autopilot and flight mode (in the
autopilot's own words), the events the gcs reported (▶ flight JSON "Events"), and how close a
track came to the keep-out zones."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from gcs.autopilot_dialect import reads_as_px4
from gcs.vehicle_link import UploadReport
from services.messages import cmasi

LEVELS = ("INFO", "WARNING", "ERROR")
VIZ_LEVEL = {"WARNING": "WARN"}  # Rerun's name for it


@dataclass
class VehicleRecord:
    """What the station saw of one vehicle."""

    entity_id: int
    track: list[tuple[int, float, float, float]] = field(default_factory=list)
    uploads: list[UploadReport] = field(default_factory=list)
    latency_ms: list[int] = field(default_factory=list)
    autopilot: str = ""  # "ArduPilot", "PX4"... from its HEARTBEAT ("" before one)
    mode: str = ""  # its last flight mode, as the autopilot names it

    def dialect_json(self) -> dict:
        """The flight JSON's per-vehicle "Autopilot" and "Mode" (additive keys)."""
        return {"Autopilot": self.autopilot, "Mode": self.mode}

    @property
    def items_uploaded(self) -> int:
        return sum(u.items for u in self.uploads)

    @property
    def replacements(self) -> int:
        """Uploads to the vehicle while it was already flying a mission."""
        return sum(1 for u in self.uploads if u.replaced)


class EventLog:
    """The gcs's events: each said (stderr by default), shown in Rerun and kept for the JSON."""

    def __init__(self, now_ms: Callable[[], int], say: Callable[[str], None], viz=None) -> None:
        self.now_ms = now_ms
        self.say = say
        self.viz = viz
        self.events: list[dict] = []

    def __call__(self, text: str, level: str = "INFO", vehicle: int | None = None) -> None:
        if level not in LEVELS:
            raise ValueError(f"event level {level!r} is not one of {LEVELS}")
        t = self.now_ms()
        self.events.append({"t_ms": t, "vehicle": vehicle, "level": level, "text": text})
        if self.viz is not None:
            self.viz.set_time(t)
            self.viz.event(text, VIZ_LEVEL.get(level, level))
        self.say(f"[{t / 1000:8.1f} s] {text}")


def note_mode(rec: VehicleRecord, link, event: Callable[..., None]) -> None:
    """Keep the vehicle's autopilot and mode name from its link's last HEARTBEAT in ``rec`` and
    report each change of mode as an event (the first names the autopilot, and says when its
    modes are read with PX4's numbering because the gcs has no table of its own for it)."""
    assembler = getattr(link, "assembler", None)
    if assembler is None or not getattr(assembler, "heartbeat_seen", False):
        return
    mode = assembler.mode_name
    if mode == rec.mode:
        return
    vid = rec.entity_id
    if not rec.autopilot:
        rec.autopilot = assembler.autopilot_name
        note = ", modes read as PX4's" if reads_as_px4(assembler.autopilot) else ""
        event(f"vehicle {vid}: autopilot {rec.autopilot}{note}, mode {mode}", vehicle=vid)
    else:
        event(f"vehicle {vid}: mode {rec.mode} -> {mode}", vehicle=vid)
    rec.mode = mode


def report_differences(report: UploadReport, event: Callable[..., None]) -> None:
    """A mission downloaded back (--verify-upload) that differs from what went up: one WARNING
    event per differing item, so the operator sees what the vehicle will actually fly."""
    vid = report.entity_id
    for d in report.differences:
        event(f"mission {report.command_id} on vehicle {vid} reads back otherwise: {d}",
              "WARNING", vid)  # fmt: skip


def min_clearance_m(track, keep_out: list[cmasi.KeepOutZone], frame) -> float:
    """Least distance from a flown track to any keep-out zone (negative: inside one)."""
    from shapely.geometry import Point

    from services.geometry.zones import boundary_polygon, to_xy

    best = math.inf
    shapes = []
    for z in keep_out:
        b = z.Boundary
        if isinstance(b, cmasi.Circle):
            shapes.append(Point(to_xy(frame, b.CenterPoint)).buffer(b.Radius, quad_segs=32))
        else:
            shapes.append(boundary_polygon(b, frame))
    for _, lat, lon, _ in track:
        n, e = frame.to_ne(lat, lon)
        p = Point(e, n)
        for s in shapes:
            d = -s.exterior.distance(p) if s.contains(p) else s.distance(p)
            best = min(best, d)
    return best
