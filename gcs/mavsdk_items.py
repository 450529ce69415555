"""Mission items across the mavsdk boundary: our MISSION_ITEM_INT dataclass
(gcs.mission_items.MissionItem) to and from mavsdk's MissionRaw item, field for field, so the
link (gcs.vehicle_link) uploads and downloads exactly what the plan holds."""

from __future__ import annotations

from collections.abc import Sequence

from mavsdk.asyncio.plugins.mission_raw import MissionItem as MavsdkItem

from gcs.mission_items import MissionItem


def from_mavsdk(item) -> MissionItem:
    """A mavsdk MissionRaw item as our MISSION_ITEM_INT dataclass."""
    return MissionItem(
        seq=int(item.seq),
        command=int(item.command),
        frame=int(item.frame),
        param1=float(item.param1),
        param2=float(item.param2),
        param3=float(item.param3),
        param4=float(item.param4),
        x=int(item.x),
        y=int(item.y),
        z=float(item.z),
        current=int(item.current),
        autocontinue=int(item.autocontinue),
        mission_type=int(item.mission_type),
    )


def mavsdk_items(items: Sequence[MissionItem]) -> list[MavsdkItem]:
    """Our MISSION_ITEM_INT dataclasses as mavsdk MissionRaw items."""
    return [
        MavsdkItem(
            seq=i.seq,
            frame=i.frame,
            command=i.command,
            current=i.current,
            autocontinue=i.autocontinue,
            param1=float(i.param1),
            param2=float(i.param2),
            param3=float(i.param3),
            param4=float(i.param4),
            x=int(i.x),
            y=int(i.y),
            z=float(i.z),
            mission_type=i.mission_type,
        )
        for i in items
    ]
