"""Mission items as the vehicle stores them, and the MAVLink numbers they use."""

from __future__ import annotations

import math
from dataclasses import dataclass

# MAV_MISSION_TYPE
MISSION, FENCE, RALLY, ALL = 0, 1, 2, 255
# MAV_FRAME
FRAME_GLOBAL, FRAME_GLOBAL_RELATIVE_ALT = 0, 3
FRAME_GLOBAL_INT, FRAME_GLOBAL_RELATIVE_ALT_INT = 5, 6
FRAME_MISSION = 2
GLOBAL_FRAMES = {FRAME_GLOBAL, FRAME_GLOBAL_INT}
RELATIVE_FRAMES = {FRAME_GLOBAL_RELATIVE_ALT, FRAME_GLOBAL_RELATIVE_ALT_INT}
# MAV_CMD
NAV_WAYPOINT, NAV_LOITER_UNLIM, NAV_LOITER_TURNS, NAV_LOITER_TIME = 16, 17, 18, 19
NAV_RETURN_TO_LAUNCH, NAV_LAND, NAV_TAKEOFF = 20, 21, 22
DO_JUMP, DO_CHANGE_SPEED = 177, 178
# DO_LAND_START: a marker, passed over in AUTO, where a landing sequence begins (ArduPlane's
# Land failsafe action and MAV_CMD_DO_LAND_START jump to it; PX4's mission landing starts there).
DO_LAND_START = 189
# Payload commands: accepted and passed over at once (the simulated aircraft has no camera).
DO_SET_ROI_LOCATION, DO_MOUNT_CONTROL, DO_SET_CAM_TRIGG_DIST = 195, 205, 206
DO_GIMBAL_MANAGER_PITCHYAW, IMAGE_START_CAPTURE, IMAGE_STOP_CAPTURE = 1000, 2000, 2001
PAYLOAD_COMMANDS = {
    DO_SET_ROI_LOCATION,
    DO_MOUNT_CONTROL,
    DO_SET_CAM_TRIGG_DIST,
    DO_GIMBAL_MANAGER_PITCHYAW,
    IMAGE_START_CAPTURE,
    IMAGE_STOP_CAPTURE,
}
FENCE_RETURN_POINT = 5000
FENCE_POLYGON_INCLUSION, FENCE_POLYGON_EXCLUSION = 5001, 5002
FENCE_CIRCLE_INCLUSION, FENCE_CIRCLE_EXCLUSION = 5003, 5004
RALLY_POINT = 5100

NAV_COMMANDS = {NAV_WAYPOINT, NAV_LOITER_UNLIM, NAV_LOITER_TURNS, NAV_LOITER_TIME}
#: Items AUTO flies (stays on until done); every other item is run at once and passed over.
FLOWN_COMMANDS = NAV_COMMANDS | {NAV_RETURN_TO_LAUNCH, NAV_LAND, NAV_TAKEOFF}
MISSION_COMMANDS = FLOWN_COMMANDS | {DO_JUMP, DO_CHANGE_SPEED, DO_LAND_START} | PAYLOAD_COMMANDS
FENCE_COMMANDS = {
    FENCE_RETURN_POINT,
    FENCE_POLYGON_INCLUSION,
    FENCE_POLYGON_EXCLUSION,
    FENCE_CIRCLE_INCLUSION,
    FENCE_CIRCLE_EXCLUSION,
}
COMMANDS_BY_TYPE = {MISSION: MISSION_COMMANDS, FENCE: FENCE_COMMANDS, RALLY: {RALLY_POINT}}
# Commands whose position fields are used (and must be in a global frame).
POSITIONAL = NAV_COMMANDS | {NAV_LAND, NAV_TAKEOFF} | FENCE_COMMANDS | {RALLY_POINT}


@dataclass(frozen=True)
class Item:
    """One MISSION_ITEM_INT as stored: x/y in degE7, z in metres per frame."""

    seq: int
    frame: int
    command: int
    current: int
    autocontinue: int
    param1: float
    param2: float
    param3: float
    param4: float
    x: int
    y: int
    z: float
    mission_type: int

    @property
    def lat(self) -> float:
        return self.x * 1e-7

    @property
    def lon(self) -> float:
        return self.y * 1e-7

    @classmethod
    def from_msg(cls, m, is_int: bool) -> Item:
        """From a MISSION_ITEM_INT (is_int) or a legacy MISSION_ITEM message."""
        if is_int:
            x, y = int(m.x), int(m.y)
        else:
            x = int(round(m.x * 1e7)) if math.isfinite(m.x) else 0
            y = int(round(m.y * 1e7)) if math.isfinite(m.y) else 0
        return cls(
            seq=int(m.seq),
            frame=int(m.frame),
            command=int(m.command),
            current=int(m.current),
            autocontinue=int(m.autocontinue),
            param1=float(m.param1),
            param2=float(m.param2),
            param3=float(m.param3),
            param4=float(m.param4),
            x=x,
            y=y,
            z=float(m.z),
            mission_type=int(getattr(m, "mission_type", 0)),
        )


def validate(item: Item, mission_type: int) -> str | None:
    """Why this item cannot be stored in a mission of this type (a MAV_MISSION_RESULT name), or
    None when it is fine."""
    if item.command not in COMMANDS_BY_TYPE.get(mission_type, set()):
        return "MAV_MISSION_UNSUPPORTED"
    if item.command in POSITIONAL:
        if item.frame not in GLOBAL_FRAMES | RELATIVE_FRAMES:
            return "MAV_MISSION_UNSUPPORTED_FRAME"
        if not (
            -900_000_000 <= item.x <= 900_000_000 and -1_800_000_000 <= item.y <= 1_800_000_000
        ):
            return "MAV_MISSION_INVALID_PARAM5_X"
        if not math.isfinite(item.z):
            return "MAV_MISSION_INVALID_PARAM7"
    return None
