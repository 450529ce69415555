"""Where on-task geometry may go: the request's keep-in zones minus its keep-out zones.

Routes between task points are the route planner's job; the points a task lays out itself
(lawnmower lanes, line offsets, standoff points) are the task's, and this says where they may lie.
"""

from __future__ import annotations

from shapely.geometry import Point
from shapely.geometry.base import BaseGeometry
from shapely.ops import unary_union

from services.geometry.zones import ZoneError, zone_polygon

_MEMO_LIMIT = 32
# (frame, keep-in count, ids of the zone objects) -> (those objects, warnings, allowed area).
# Every task service of a request asks for the same region's area from the very zone messages
# the bus gave them all (it shares one object per message, and messages are values no service
# changes), and building it is most of an option's set-up: 72 line tasks spent 50 ms on it.
# The memo holds the zone objects, so an id cannot be reused while its entry is kept.
_memo: dict[tuple, tuple[tuple, list[str], BaseGeometry | None]] = {}


def allowed_area(task, region_id: int) -> BaseGeometry | None:
    """Allowed airspace of a region as a shapely geometry in (east, north), None = anywhere.

    Zones the task has not heard of are ignored (the validator rejects such requests)."""
    region = task.regions.get(region_id)
    if region is None:
        return None
    frame = task.context.frame
    ids = [*region.KeepInAreas, *region.KeepOutAreas]
    zones = tuple(task.zones.get(zid) for zid in ids)
    key = (frame, len(region.KeepInAreas), tuple(map(id, zones)))
    hit = _memo.get(key)
    if hit is None or any(a is not b for a, b in zip(hit[0], zones, strict=True)):
        warnings: list[str] = []
        area = _allowed(zones, ids, len(region.KeepInAreas), frame, warnings)
        if len(_memo) >= _MEMO_LIMIT:
            _memo.pop(next(iter(_memo)))
        hit = _memo[key] = (zones, warnings, area)
    for text in hit[1]:
        task.warn(text)
    return hit[2]


def _allowed(
    zones: tuple, ids: list[int], n_in: int, frame, warnings: list[str]
) -> BaseGeometry | None:
    """The area of the first ``n_in`` zones (keep-ins) minus the rest (keep-outs); a zone that
    cannot be read is left out with a line in ``warnings``."""
    polys: list = []
    for zid, zone in zip(ids, zones, strict=True):
        if zone is None:
            polys.append(None)
            continue
        try:
            polys.append(zone_polygon(zone, frame))
        except ZoneError as exc:
            polys.append(None)
            warnings.append(f"zone {zid} ignored: {exc}")
    keep_in = [g for g in polys[:n_in] if g is not None]
    keep_out = [g for g in polys[n_in:] if g is not None]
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
