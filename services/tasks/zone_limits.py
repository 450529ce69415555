"""Where on-task geometry may go: the request's keep-in zones minus its keep-out zones.

Routes between task points are the route planner's job; the points a task lays out itself
(lawnmower lanes, line offsets, standoff points) are the task's, and this says where they may lie.
"""

from __future__ import annotations

from shapely.geometry import Point
from shapely.geometry.base import BaseGeometry
from shapely.ops import unary_union

from services.geometry.zones import ZoneError, zone_polygon


def allowed_area(task, region_id: int) -> BaseGeometry | None:
    """Allowed airspace of a region as a shapely geometry in (east, north), None = anywhere.

    Zones the task has not heard of are ignored (the validator rejects such requests)."""
    region = task.regions.get(region_id)
    if region is None:
        return None
    frame = task.context.frame

    def polys(ids: list[int]) -> list:
        out = []
        for zid in ids:
            zone = task.zones.get(zid)
            if zone is None:
                continue
            try:
                out.append(zone_polygon(zone, frame))
            except ZoneError as exc:
                task.warn(f"zone {zid} ignored: {exc}")
        return out

    keep_in, keep_out = polys(region.KeepInAreas), polys(region.KeepOutAreas)
    if not keep_in and not keep_out:
        return None
    allowed = unary_union(keep_in) if keep_in else None
    if keep_out:
        blocked = unary_union(keep_out)
        if allowed is None:
            minx, miny, maxx, maxy = blocked.bounds
            allowed = Point((minx + maxx) / 2, (miny + maxy) / 2).buffer(1e7)
        allowed = allowed.difference(blocked)
    return allowed


def inside(allowed: BaseGeometry | None, north: float, east: float) -> bool:
    return allowed is None or allowed.covers(Point(east, north))
