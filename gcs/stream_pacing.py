"""Telemetry pacing at a speed-up: a sim streams at its own rates in *sim* time, so at 150x each
aircraft would send some 2,400 messages per wall second, more than the gcs's loop (and a signing
bridge) can read without falling behind until command ACKs come after their timeouts. So the
station asks each vehicle for its streams at wall rates (SET_MESSAGE_INTERVAL)."""

from __future__ import annotations

import os

from gcs.vehicle_link import LinkError, VehicleLink

os.environ.setdefault("MAVLINK20", "1")
from pymavlink.dialects.v20 import ardupilotmega  # noqa: E402
from pymavlink.dialects.v20 import common as mav  # noqa: E402

#: message id -> (the vehicle's own default interval in its seconds, the wall rate asked for).
#: Position and attitude drive the tasks and the display, so they keep 40 per wall second; status
#: messages need a few (MISSION_CURRENT and HEARTBEAT are also sent at once on a change). Ordered
#: by volume: the biggest streams go first.
PACED_STREAMS = {
    mav.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: (0.25, 40.0),
    mav.MAVLINK_MSG_ID_ATTITUDE: (0.25, 40.0),
    mav.MAVLINK_MSG_ID_VFR_HUD: (0.5, 40.0),
    mav.MAVLINK_MSG_ID_HEARTBEAT: (1.0, 4.0),
    mav.MAVLINK_MSG_ID_SYS_STATUS: (1.0, 4.0),
    mav.MAVLINK_MSG_ID_SYSTEM_TIME: (1.0, 4.0),
    mav.MAVLINK_MSG_ID_MISSION_CURRENT: (1.0, 4.0),
    mav.MAVLINK_MSG_ID_BATTERY_STATUS: (1.0, 4.0),
    mav.MAVLINK_MSG_ID_FENCE_STATUS: (1.0, 4.0),
    mav.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: (1.0, 4.0),  # mavsdk asks for it at 1 Hz
    mav.MAVLINK_MSG_ID_HOME_POSITION: (5.0, 1.0),
    ardupilotmega.MAVLINK_MSG_ID_WIND: (1.0, 4.0),  # the sim sends it at 1 Hz, as ArduPilot
}


async def pace_streams(link: VehicleLink, speedup: float) -> LinkError | None:
    """Ask ``link`` for every paced stream at its wall rate where that is slower than the
    default; the first unanswered request ends it (the vehicle keeps its own rates), returned."""
    for msg_id, (default_s, wall_hz) in PACED_STREAMS.items():
        interval_s = speedup / wall_hz
        if interval_s <= default_s:
            continue
        try:
            await link.command_long(
                mav.MAV_CMD_SET_MESSAGE_INTERVAL,
                msg_id,
                interval_s * 1e6,
                timeout_s=3.0,
                attempts=2,
            )
        except LinkError as exc:
            return exc
    return None
