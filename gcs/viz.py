"""Rerun logging: zones, task geometry, planned routes, tracks and telemetry on a map and a
``sim_time`` timeline. One :class:`Viz` per run; it writes an ``.rrd`` file, a live viewer, or
both."""

from __future__ import annotations

import math
from collections.abc import Iterable

import rerun as rr
import rerun.blueprint as rrb

from services.geometry.frame import LocalFrame
from services.geometry.zones import ZoneError, boundary_polygon
from services.messages import cmasi

TRACK_PIECE = 200  # track points per logged piece
KEEP_IN = [40, 200, 60]
KEEP_OUT = [220, 40, 40]
TASK = [250, 190, 30]
PALETTE = [[31, 119, 180], [255, 127, 14], [148, 103, 189], [23, 190, 207], [227, 119, 194],
           [140, 86, 75], [188, 189, 34], [127, 127, 127]]  # fmt: skip


def vehicle_color(index: int) -> list[int]:
    return PALETTE[index % len(PALETTE)]


class Viz:
    """A Rerun recording of one planning or flying run."""

    def __init__(self, rrd: str | None = None, spawn: bool = False, serve: bool = False):
        self.rec = rr.RecordingStream("uxas-gcs")
        sinks = []
        if rrd:
            sinks.append(rr.FileSink(rrd))
        if serve:
            sinks.append(rr.GrpcServerSink(port=9876))
        if sinks:
            self.rec.set_sinks(*sinks)
        if spawn:
            self.rec.spawn(connect=not sinks)
        self.rec.send_blueprint(
            rrb.Blueprint(
                rrb.Horizontal(
                    rrb.MapView(
                        origin="world", name="Map", background=rrb.MapProvider.OpenStreetMap
                    ),
                    rrb.Vertical(
                        rrb.TimeSeriesView(origin="telemetry", name="Telemetry"),
                        rrb.TextLogView(origin="events", name="Events"),
                    ),
                    column_shares=[3, 2],
                )
            )
        )
        self.colors: dict[int, list[int]] = {}
        self._track: dict[int, list[list[float]]] = {}
        self._pieces: dict[int, int] = {}

    def color(self, vehicle_id: int) -> list[int]:
        if vehicle_id not in self.colors:
            self.colors[vehicle_id] = vehicle_color(len(self.colors))
        return self.colors[vehicle_id]

    def set_time(self, t_ms: int) -> None:
        self.rec.set_time("sim_time", duration=t_ms / 1000.0)

    def event(self, text: str, level: str = "INFO") -> None:
        self.rec.log("events", rr.TextLog(text, level=level))

    # -- static scenario --------------------------------------------------------------------
    def zones(self, keep_in: Iterable, keep_out: Iterable, frame: LocalFrame) -> None:
        for zones, name, color in ((keep_in, "keep_in", KEEP_IN), (keep_out, "keep_out", KEEP_OUT)):
            for z in zones:
                ring = _outline(z.Boundary, frame)
                if ring:
                    self.rec.log(
                        f"world/zones/{name}/{z.ZoneID}",
                        rr.GeoLineStrings(
                            lat_lon=[ring], radii=rr.Radius.ui_points(2.0), colors=color
                        ),
                        static=True,
                    )

    def tasks(self, tasks: Iterable[cmasi.Task], frame: LocalFrame) -> None:
        for t in tasks:
            path = f"world/tasks/{t.TaskID}"
            if isinstance(t, cmasi.PointSearchTask) and t.SearchLocation is not None:
                p = t.SearchLocation
                self.rec.log(
                    path,
                    rr.GeoPoints(
                        lat_lon=[[p.Latitude, p.Longitude]],
                        radii=rr.Radius.ui_points(6.0),
                        colors=TASK,
                    ),
                    static=True,
                )
            elif isinstance(t, cmasi.LineSearchTask) and len(t.PointList) >= 2:
                line = [[p.Latitude, p.Longitude] for p in t.PointList]
                self.rec.log(
                    path,
                    rr.GeoLineStrings(lat_lon=[line], radii=rr.Radius.ui_points(3.0), colors=TASK),
                    static=True,
                )
            elif isinstance(t, cmasi.AreaSearchTask):
                ring = _outline(t.SearchArea, frame)
                if ring:
                    self.rec.log(
                        path,
                        rr.GeoLineStrings(
                            lat_lon=[ring], radii=rr.Radius.ui_points(2.0), colors=TASK
                        ),
                        static=True,
                    )

    def plan(self, missions: Iterable[cmasi.MissionCommand]) -> None:
        for m in missions:
            route = [[w.Latitude, w.Longitude] for w in m.WaypointList]
            if len(route) >= 2:
                self.rec.log(
                    f"world/vehicles/{m.VehicleID}/route",
                    rr.GeoLineStrings(
                        lat_lon=[route],
                        radii=rr.Radius.ui_points(1.5),
                        colors=self.color(m.VehicleID),
                    ),
                )

    # -- live -------------------------------------------------------------------------------
    def position(self, vehicle_id: int, lat: float, lon: float) -> None:
        self.rec.log(
            f"world/vehicles/{vehicle_id}/position",
            rr.GeoPoints(
                lat_lon=[[lat, lon]], radii=rr.Radius.ui_points(7.0), colors=self.color(vehicle_id)
            ),
        )

    def track_point(self, vehicle_id: int, lat: float, lon: float) -> None:
        """Extend a vehicle's flown track. The track is logged in pieces of ``TRACK_PIECE``
        points, each its own entity, so a long flight costs linear, not quadratic, logging."""
        pending = self._track.setdefault(vehicle_id, [])
        pending.append([lat, lon])
        if len(pending) >= TRACK_PIECE:
            self._flush_track(vehicle_id)

    def _flush_track(self, vehicle_id: int) -> None:
        pending = self._track.get(vehicle_id, [])
        if len(pending) >= 2:
            k = self._pieces.get(vehicle_id, 0)
            self._pieces[vehicle_id] = k + 1
            self.rec.log(
                f"world/vehicles/{vehicle_id}/track/{k}",
                rr.GeoLineStrings(
                    lat_lon=[pending], radii=rr.Radius.ui_points(1.0), colors=self.color(vehicle_id)
                ),
            )
            self._track[vehicle_id] = [pending[-1]]

    def scalar(self, vehicle_id: int, name: str, value: float) -> None:
        self.rec.log(f"telemetry/{name}/{vehicle_id}", rr.Scalars(value))

    def vehicle_state(self, t_ms: int, state: cmasi.AirVehicleState) -> None:
        """One telemetry sample at scenario time ``t_ms``: position, track and the plotted
        scalars."""
        vid, loc = state.ID, state.Location
        self.set_time(t_ms)
        self.position(vid, loc.Latitude, loc.Longitude)
        self.scalar(vid, "altitude_m", loc.Altitude)
        self.scalar(vid, "airspeed_mps", state.Airspeed)
        self.scalar(vid, "roll_deg", state.Roll)
        self.scalar(vid, "energy_pct", state.EnergyAvailable)
        self.track_point(vid, loc.Latitude, loc.Longitude)

    def close(self) -> None:
        for vehicle_id in list(self._track):
            self._flush_track(vehicle_id)
        self.rec.flush()
        self.rec.disconnect()


def _outline(geom: cmasi.AbstractGeometry | None, frame: LocalFrame) -> list[list[float]]:
    """A closed lat/lon ring for display (a true circle, not the planner's polygon)."""
    if isinstance(geom, cmasi.Circle):
        c = geom.CenterPoint
        n0, e0 = frame.to_ne(c.Latitude, c.Longitude)
        pts = [
            list(frame.to_latlon(n0 + geom.Radius * math.cos(a), e0 + geom.Radius * math.sin(a)))
            for a in (2 * math.pi * k / 48 for k in range(49))
        ]
        return pts
    try:
        poly = boundary_polygon(geom, frame)
    except ZoneError:
        return []
    return [list(frame.to_latlon(n, e)) for e, n in poly.exterior.coords]
