"""MissionCommand → MAVLink mission items, and keep-in/keep-out zones → MAVLink fence items.

The translation keeps a map from item seq to waypoint Number (and so to AssociatedTasks), which
is how MISSION_CURRENT / MISSION_ITEM_REACHED become the EntityState's CurrentWaypoint.
"""

from __future__ import annotations

import math
import os
import struct
from dataclasses import dataclass, field, replace

os.environ.setdefault("MAVLINK20", "1")
from pymavlink.dialects.v20 import common as mav  # noqa: E402

from services.geometry.frame import LocalFrame  # noqa: E402
from services.geometry.zones import boundary_polygon, grow  # noqa: E402
from services.messages import cmasi  # noqa: E402

# What every mission-capable autopilot flies; a vehicle refusing the rest (gimbal, ROI, camera)
# still gets the route.
CORE_COMMANDS = frozenset({16, 17, 18, 19, 20, 21, 22, 177, 178, 189})
FRAME_FOR_ALTITUDE = {
    cmasi.AltitudeType.AGL: mav.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
    cmasi.AltitudeType.MSL: mav.MAV_FRAME_GLOBAL_INT,
}


@dataclass
class MissionItem:
    """The fields of MISSION_ITEM_INT (x, y in degE7)."""

    seq: int
    command: int
    frame: int = mav.MAV_FRAME_MISSION
    param1: float = 0.0
    param2: float = 0.0
    param3: float = 0.0
    param4: float = 0.0
    x: int = 0
    y: int = 0
    z: float = 0.0
    current: int = 0
    autocontinue: int = 1
    mission_type: int = mav.MAV_MISSION_TYPE_MISSION

    @property
    def lat(self) -> float:
        return self.x / 1e7

    @property
    def lon(self) -> float:
        return self.y / 1e7


@dataclass
class MissionMap:
    """Items to upload, and what each item seq means in the MissionCommand: the one place that
    knows seq → waypoint Number (and so AssociatedTasks), home item or not."""

    vehicle_id: int
    command_id: int
    items: list[MissionItem] = field(default_factory=list)
    waypoint_of_seq: dict[int, int] = field(default_factory=dict)
    tasks_of_waypoint: dict[int, list[int]] = field(default_factory=dict)
    untranslated: list[str] = field(default_factory=list)
    home: bool = False  # items[0] is the vehicle's home (ArduPilot), not a plan item

    @property
    def first_seq(self) -> int:
        """The seq of the first item the vehicle flies (1 after a home item, else 0)."""
        return 1 if self.home else 0

    def tasks_at(self, seq: int) -> list[int]:
        if self.home and seq == 0:
            return []  # home is never a task leg
        return self.tasks_of_waypoint.get(self.waypoint_of_seq.get(seq, -1), [])

    def with_home(self, home: MissionItem) -> MissionMap:
        """This mission with ``home`` at seq 0 and every plan item one seq on, as ArduPilot keeps
        it (item 0 is home, overwritten on upload, never flown; AUTO starts at 1:
        ardupilot.org/plane/docs/common-mavlink-mission-command-messages-mav_cmd.html). Seq 0
        maps to the first plan item's waypoint, so MISSION_CURRENT 0 before the start shows
        the waypoint the vehicle is about to fly to (with no tasks)."""
        if self.home:
            raise ValueError(f"mission {self.command_id} already has a home item")
        items = [replace(home, seq=0, current=0)]
        items += [replace(i, seq=i.seq + 1, current=int(i.seq == 0)) for i in self.items]
        of_seq = {seq + 1: number for seq, number in self.waypoint_of_seq.items()}
        if self.items:
            of_seq[0] = self.waypoint_of_seq[self.items[0].seq]
        return replace(self, items=items, waypoint_of_seq=of_seq, home=True)

    @property
    def plan_items(self) -> list[MissionItem]:
        """The items that come from the MissionCommand (without the home item)."""
        return self.items[self.first_seq :]


def home_item(lat_e7: int, lon_e7: int, alt_msl_m: float) -> MissionItem:
    """ArduPilot's mission item 0: NAV_WAYPOINT at home, absolute (MSL) altitude in
    MAV_FRAME_GLOBAL_INT, as ArduPilot writes it back on download."""
    return MissionItem(
        0, mav.MAV_CMD_NAV_WAYPOINT, mav.MAV_FRAME_GLOBAL_INT, x=lat_e7, y=lon_e7, z=alt_msl_m
    )


def _f32(value: float) -> float:
    return struct.unpack("<f", struct.pack("<f", float(value)))[0]


def _same(a: float, b: float) -> bool:
    """Equal as MAVLink carries them (float32), NaN equal to NaN."""
    fa, fb = _f32(a), _f32(b)
    return (math.isnan(fa) and math.isnan(fb)) or fa == fb


def mission_differences(uploaded: MissionMap, downloaded: list[MissionItem]) -> list[str]:
    """What a mission downloaded back from the vehicle has that differs from what was uploaded,
    item by item (command, frame, params 1-4, x, y, z), one line each; [] when the same. A home
    item (ArduPilot's item 0) is left out of the comparison: the vehicle overwrites it."""
    out: list[str] = []
    if len(downloaded) != len(uploaded.items):
        out.append(f"{len(downloaded)} items on the vehicle, {len(uploaded.items)} uploaded")
    for up, down in zip(uploaded.items, downloaded, strict=False):
        if uploaded.home and up.seq == 0:
            continue
        diffs = [
            f"{name} {getattr(down, name)!r} (uploaded {getattr(up, name)!r})"
            for name in ("command", "frame", "x", "y")
            if getattr(up, name) != getattr(down, name)
        ]
        diffs += [
            f"{name} {getattr(down, name)!r} (uploaded {getattr(up, name)!r})"
            for name in ("param1", "param2", "param3", "param4", "z")
            if not _same(getattr(up, name), getattr(down, name))
        ]
        if diffs:
            out.append(f"item {up.seq}: " + ", ".join(diffs))
    return out


def flight_order(cmd: cmasi.MissionCommand) -> list[cmasi.Waypoint]:
    """Waypoints from FirstWaypoint along NextWaypoint links (a self-link or a revisit ends it);
    list order if the links do not start anywhere."""
    by_number = {w.Number: w for w in cmd.WaypointList}
    if cmd.FirstWaypoint not in by_number:
        return list(cmd.WaypointList)
    order, seen, n = [], set(), cmd.FirstWaypoint
    while n in by_number and n not in seen:
        seen.add(n)
        w = by_number[n]
        order.append(w)
        n = w.NextWaypoint
    return order


def _deg_e7(value: float) -> int:
    return int(round(value * 1e7))


def mission_items(cmd: cmasi.MissionCommand) -> MissionMap:
    """Translate one MissionCommand: NAV_WAYPOINT per waypoint in the frame its AltitudeType
    asks for, DO_CHANGE_SPEED where the speed changes, loiters and gimbal actions as MAVLink has
    them."""
    out = MissionMap(cmd.VehicleID, cmd.CommandID)
    speed = None
    pending_actions = list(cmd.VehicleActionList)  # mission-level actions go at the start

    def add(number: int, item: MissionItem) -> None:
        item.seq = len(out.items)
        item.current = int(item.seq == 0)
        out.items.append(item)
        out.waypoint_of_seq[item.seq] = number

    for w in flight_order(cmd):
        out.tasks_of_waypoint[w.Number] = list(w.AssociatedTasks)
        if w.Speed > 0 and w.Speed != speed:
            kind = 1.0 if w.SpeedType == cmasi.SpeedType.Groundspeed else 0.0
            add(
                w.Number,
                MissionItem(0, mav.MAV_CMD_DO_CHANGE_SPEED, param1=kind, param2=w.Speed, param3=-1),
            )
            speed = w.Speed
        for action in pending_actions:
            _action(out, add, w.Number, action, w)
        pending_actions = []
        add(
            w.Number,
            MissionItem(
                0,
                mav.MAV_CMD_NAV_WAYPOINT,
                FRAME_FOR_ALTITUDE[w.AltitudeType],
                param4=math.nan,
                x=_deg_e7(w.Latitude),
                y=_deg_e7(w.Longitude),
                z=w.Altitude,
            ),
        )
        for action in w.VehicleActionList:
            _action(out, add, w.Number, action, w)
    return out


def _action(out: MissionMap, add, number: int, action: cmasi.VehicleAction, w) -> None:
    if isinstance(action, cmasi.LoiterAction):
        loc = action.Location or w
        radius = action.Radius if action.Radius > 0 else 0.0
        if action.Direction == cmasi.LoiterDirection.CounterClockwise:
            radius = -radius
        common = dict(
            frame=FRAME_FOR_ALTITUDE[loc.AltitudeType],
            param3=radius,
            x=_deg_e7(loc.Latitude),
            y=_deg_e7(loc.Longitude),
            z=loc.Altitude,
        )
        if action.Duration is not None and action.Duration > 0:
            add(
                number,
                MissionItem(
                    0, mav.MAV_CMD_NAV_LOITER_TIME, param1=action.Duration / 1000.0, **common
                ),
            )
        else:
            add(number, MissionItem(0, mav.MAV_CMD_NAV_LOITER_UNLIM, **common))
    elif isinstance(action, cmasi.GimbalAngleAction):
        add(
            number,
            MissionItem(
                0,
                mav.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW,
                param1=action.Elevation,
                param2=action.Azimuth,
                param3=math.nan,
                param4=math.nan,
            ),
        )
    elif isinstance(action, cmasi.GimbalStareAction) and action.Starepoint is not None:
        p = action.Starepoint
        add(
            number,
            MissionItem(
                0,
                mav.MAV_CMD_DO_SET_ROI_LOCATION,
                FRAME_FOR_ALTITUDE[p.AltitudeType],
                x=_deg_e7(p.Latitude),
                y=_deg_e7(p.Longitude),
                z=p.Altitude,
            ),
        )
    else:
        out.untranslated.append(type(action).__name__)


def route_only(mission: MissionMap) -> tuple[MissionMap, list[int]]:
    """The mission without its payload items (anything outside CORE_COMMANDS), renumbered, with
    the seq map kept (a home item, a NAV_WAYPOINT, stays at 0); and the commands left out.
    mission_items() emits no DO_JUMP, so no jump target needs renumbering."""
    out = MissionMap(mission.vehicle_id, mission.command_id, home=mission.home)
    out.tasks_of_waypoint = dict(mission.tasks_of_waypoint)
    out.untranslated = list(mission.untranslated)
    dropped: list[int] = []
    for item in mission.items:
        if item.command not in CORE_COMMANDS:
            dropped.append(item.command)
            continue
        seq = len(out.items)
        out.items.append(replace(item, seq=seq, current=int(seq == out.first_seq)))
        out.waypoint_of_seq[seq] = mission.waypoint_of_seq[item.seq]
    return out, dropped


def fence_items(
    keep_in: list[cmasi.KeepInZone], keep_out: list[cmasi.KeepOutZone], frame: LocalFrame
) -> list[MissionItem]:
    """Inclusion/exclusion polygons and circles (keep-out Padding included) for the FENCE list."""
    items: list[MissionItem] = []

    def add(item: MissionItem) -> None:
        item.seq = len(items)
        item.mission_type = mav.MAV_MISSION_TYPE_FENCE
        item.frame = mav.MAV_FRAME_GLOBAL
        items.append(item)

    for zones, inclusion in ((keep_in, True), (keep_out, False)):
        for z in zones:
            b = z.Boundary
            pad = z.Padding if not inclusion else 0.0
            if isinstance(b, cmasi.Circle):
                cmd = (
                    mav.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION
                    if inclusion
                    else mav.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION
                )
                c = b.CenterPoint
                add(
                    MissionItem(
                        0, cmd, param1=b.Radius + pad, x=_deg_e7(c.Latitude), y=_deg_e7(c.Longitude)
                    )
                )
                continue
            poly = grow(boundary_polygon(b, frame), pad)
            ring = list(poly.exterior.coords)[:-1]
            cmd = (
                mav.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION
                if inclusion
                else mav.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION
            )
            for east, north in ring:
                lat, lon = frame.to_latlon(north, east)
                add(MissionItem(0, cmd, param1=len(ring), x=_deg_e7(lat), y=_deg_e7(lon)))
    return items


def region_zones(
    region: cmasi.OperatingRegion | None,
    keep_in: dict[int, cmasi.KeepInZone],
    keep_out: dict[int, cmasi.KeepOutZone],
    vehicle_id: int | None = None,
) -> tuple[list[cmasi.KeepInZone], list[cmasi.KeepOutZone]]:
    """The keep-in and keep-out zones (by ZoneID) of a region that affect ``vehicle_id``."""
    if region is None:
        return [], []

    def affects(z: cmasi.AbstractZone) -> bool:
        return vehicle_id is None or not z.AffectedAircraft or vehicle_id in z.AffectedAircraft

    ins = [keep_in[i] for i in region.KeepInAreas if i in keep_in and affects(keep_in[i])]
    outs = [keep_out[i] for i in region.KeepOutAreas if i in keep_out and affects(keep_out[i])]
    return ins, outs
