"""Helpers for the IMPACT search task tests: zones, statuses and waypoint geometry."""

from __future__ import annotations

from shapely.geometry import LineString, Point, Polygon

from services.messages import cmasi
from tests.unit.tasks_support import loc, ne


def square_keep_out(zid: int, north: float, east: float, half: float) -> cmasi.KeepOutZone:
    corners = [
        (north - half, east - half),
        (north - half, east + half),
        (north + half, east + half),
        (north + half, east - half),
    ]
    return cmasi.KeepOutZone(
        ZoneID=zid, Boundary=cmasi.Polygon(BoundaryPoints=[loc(n, e) for n, e in corners])
    )


def square_keep_in(zid: int, north: float, east: float, half: float) -> cmasi.KeepInZone:
    out = square_keep_out(zid, north, east, half)
    return cmasi.KeepInZone(ZoneID=zid, Boundary=out.Boundary)


def square_polygon(north: float, east: float, half: float) -> Polygon:
    """The square as a shapely polygon in (east, north)."""
    return Point(east, north).buffer(half, cap_style="square")


def errors(rec) -> list[str]:
    return [
        s.Info[0].Value
        for s in rec.of(cmasi.ServiceStatus)
        if s.StatusType == cmasi.ServiceStatusType.Error
    ]


def route_points(req) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """(start, end) of each leg of a RoutePlanRequest, in local metres."""
    return [(ne(c.StartLocation), ne(c.EndLocation)) for c in req.RouteRequests]


def segment(a: tuple[float, float], b: tuple[float, float]) -> LineString:
    return LineString([(a[1], a[0]), (b[1], b[0])])


def composed_ids(composition: str) -> list[int]:
    """Option ids a process-algebra string names, in order."""
    return [
        int(tok[1:])
        for tok in composition.replace("(", " ").replace(")", " ").split()
        if tok.startswith("p")
    ]
