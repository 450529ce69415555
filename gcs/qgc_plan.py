"""QGroundControl ``.plan`` files (JSON, version 1): mission items plus keep-in/keep-out fence."""

from __future__ import annotations

import math

from gcs.mission_items import MissionMap
from services.geometry.frame import LocalFrame
from services.geometry.zones import boundary_polygon, grow
from services.messages import cmasi

MAV_AUTOPILOT_ARDUPILOTMEGA = 3
MAV_TYPE_FIXED_WING = 1
ALTITUDE_MODE = {6: 1, 3: 1, 5: 2, 0: 2}  # MAV_FRAME → QGC AltitudeMode (1 relative, 2 AMSL)


def _param(v: float) -> float | None:
    return None if math.isnan(v) else v


def plan_document(
    mission: MissionMap,
    home: tuple[float, float, float],
    keep_in: list[cmasi.KeepInZone],
    keep_out: list[cmasi.KeepOutZone],
    frame: LocalFrame,
    cruise_speed: float = 22.0,
) -> dict:
    """The .plan JSON object for one vehicle."""
    items = []
    for it in mission.items:
        is_nav = it.x != 0 or it.y != 0
        items.append(
            {
                "type": "SimpleItem",
                "autoContinue": bool(it.autocontinue),
                "command": it.command,
                "doJumpId": it.seq + 1,
                "frame": it.frame,
                "params": [
                    _param(it.param1),
                    _param(it.param2),
                    _param(it.param3),
                    _param(it.param4),
                    it.lat if is_nav else 0,
                    it.lon if is_nav else 0,
                    it.z,
                ],
                "Altitude": it.z,
                "AltitudeMode": ALTITUDE_MODE.get(it.frame, 1),
                "AMSLAltAboveTerrain": None,
            }
        )
    polygons, circles = [], []
    for zones, inclusion in ((keep_in, True), (keep_out, False)):
        for z in zones:
            pad = 0.0 if inclusion else float(z.Padding)
            if isinstance(z.Boundary, cmasi.Circle):
                c = z.Boundary.CenterPoint
                circles.append(
                    {
                        "circle": {
                            "center": [c.Latitude, c.Longitude],
                            "radius": z.Boundary.Radius + pad,
                        },
                        "inclusion": inclusion,
                        "version": 1,
                    }
                )
                continue
            poly = grow(boundary_polygon(z.Boundary, frame), pad)
            ring = list(poly.exterior.coords)[:-1][::-1]  # QGC lists vertices clockwise
            pts = [list(frame.to_latlon(n, e)) for e, n in ring]
            polygons.append({"polygon": pts, "inclusion": inclusion, "version": 1})
    return {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "uxas-gcs",
        "mission": {
            "version": 2,
            "firmwareType": MAV_AUTOPILOT_ARDUPILOTMEGA,
            "vehicleType": MAV_TYPE_FIXED_WING,
            "cruiseSpeed": cruise_speed,
            "hoverSpeed": 0,
            "globalPlanAltitudeMode": 1,
            "plannedHomePosition": list(home),
            "items": items,
        },
        "geoFence": {"version": 2, "polygons": polygons, "circles": circles},
        "rallyPoints": {"version": 2, "points": []},
    }
