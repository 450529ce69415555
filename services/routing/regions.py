"""Zones and OperatingRegions as a planner knows them, with one visibility map per region.

Unlike the original, a zone that arrives (or changes) after its region is applied to it: the
region's map is rebuilt, so a planner never plans against stale airspace.
"""

from __future__ import annotations

from dataclasses import dataclass

from shapely.geometry import Polygon

from services.geometry.frame import LocalFrame
from services.geometry.visibility import VisibilityMap
from services.geometry.zones import ZoneError, zone_polygon
from services.messages import cmasi


@dataclass
class Zone:
    zone_id: int
    keep_in: bool
    polygon: Polygon | None
    error: str = ""


class RegionBook:
    """Zones by ZoneID, OperatingRegions by ID and their visibility maps (built eagerly)."""

    def __init__(self, frame: LocalFrame, clearance: float = 1.0):
        self.frame = frame
        self.clearance = clearance
        self.zones: dict[int, Zone] = {}
        self.regions: dict[int, cmasi.OperatingRegion] = {}
        self._maps: dict[int, VisibilityMap] = {}
        self._unconstrained: VisibilityMap | None = None

    def add_zone(self, zone: cmasi.AbstractZone) -> str:
        """Store a zone and rebuild the regions that use it; returns an error text or ""."""
        keep_in = isinstance(zone, cmasi.KeepInZone)
        try:
            poly, error = zone_polygon(zone, self.frame), ""
        except ZoneError as exc:
            poly, error = None, f"zone {zone.ZoneID}: {exc}"
        self.zones[zone.ZoneID] = Zone(zone.ZoneID, keep_in, poly, error)
        for rid in sorted(self.regions):
            region = self.regions[rid]
            if zone.ZoneID in region.KeepInAreas or zone.ZoneID in region.KeepOutAreas:
                self._maps.pop(rid, None)
                self.lookup(rid)
        return error

    def add_region(self, region: cmasi.OperatingRegion) -> str:
        """Store a region and build its map now; returns why it cannot be built yet, or ""."""
        self.regions[region.ID] = region
        self._maps.pop(region.ID, None)
        _, why = self.lookup(region.ID)
        return why

    def lookup(self, region_id: int) -> tuple[VisibilityMap | None, str]:
        """The region's map, or None and the reason (unknown region, missing or bad zone)."""
        vmap = self._maps.get(region_id)
        if vmap is not None:
            return vmap, ""
        region = self.regions.get(region_id)
        if region is None:
            if region_id == 0:
                if self._unconstrained is None:
                    self._unconstrained = VisibilityMap(clearance=self.clearance)
                return self._unconstrained, ""
            return None, f"unknown operating region {region_id}"
        keep_ins, keep_outs = [], []
        for want_in, ids in ((True, region.KeepInAreas), (False, region.KeepOutAreas)):
            for zid in ids:
                zone = self.zones.get(zid)
                kind = "keep-in" if want_in else "keep-out"
                if zone is None:
                    return None, f"operating region {region_id}: {kind} zone {zid} not received"
                if zone.polygon is None:
                    return None, f"operating region {region_id}: {zone.error}"
                (keep_ins if want_in else keep_outs).append(zone.polygon)
        vmap = VisibilityMap(keep_ins, keep_outs, clearance=self.clearance)
        self._maps[region_id] = vmap
        return vmap, ""
