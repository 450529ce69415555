"""OperatingRegionStateService: keeps OperatingRegion 0 equal to every zone currently in force.

Zones are added as they arrive (a zone with StartTime and EndTime both -1 withdraws its id),
RemoveZones withdraws ids, and after every change region 0 is broadcast. With AdditionalPadding
set, each keep-out zone is re-broadcast with its Padding increased.
"""

from __future__ import annotations

import copy

from services.messages import cmasi
from services.service import Service, register

REGION_ID = 0


@register
class OperatingRegionStateService(Service):
    TYPE_NAME = "OperatingRegionStateService"

    def configure(self, element=None, **attrs: str) -> None:
        super().configure(element, **attrs)
        self.padding = float(self.param("AdditionalPadding", 0.0, float))

    def start(self) -> None:
        if not hasattr(self, "padding"):
            self.configure()
        self.keep_in: list[int] = []
        self.keep_out: list[int] = []
        self.on(cmasi.KeepInZone, self._on_zone)
        self.on(cmasi.KeepOutZone, self._on_zone)
        self.on(cmasi.RemoveZones, self._on_remove)

    def _on_zone(self, zone: cmasi.AbstractZone) -> None:
        ids = self.keep_in if isinstance(zone, cmasi.KeepInZone) else self.keep_out
        if zone.StartTime == -1 and zone.EndTime == -1:
            if zone.ZoneID not in ids:
                return
            ids.remove(zone.ZoneID)
        else:
            if isinstance(zone, cmasi.KeepOutZone) and self.padding > 1e-4:
                padded = copy.deepcopy(zone)  # the bus never hands it back to us
                padded.Padding = zone.Padding + self.padding
                self.publish(padded)
            if zone.ZoneID in ids:
                return
            ids.append(zone.ZoneID)
        self._broadcast()

    def _on_remove(self, msg: cmasi.RemoveZones) -> None:
        changed = False
        for zid in msg.ZoneList:
            for ids in (self.keep_in, self.keep_out):
                if zid in ids:
                    ids.remove(zid)
                    changed = True
        if changed:
            self._broadcast()

    def _broadcast(self) -> None:
        self.publish(
            cmasi.OperatingRegion(
                ID=REGION_ID, KeepInAreas=list(self.keep_in), KeepOutAreas=list(self.keep_out)
            )
        )
