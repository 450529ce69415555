"""WatchTask (uxas-tasks-extended §6), served by OverwatchTaskService: keep a vehicle over a
moving entity, re-planning towards where that entity is predicted to be.

The prediction dead-reckons the watched entity's last state with the mean velocity of its last
four states. Differences from the original: the east component is east (the original subtracts
north from it, which bends every course), a missing watched state gives no option instead of a
crash, and nothing is written to CSV files (services do no file I/O).
"""

from __future__ import annotations

import math
from collections import deque

from services.geometry.frame import LocalFrame
from services.messages import cmasi, impact
from services.tasks.dynamic_task import DynamicTaskService
from services.tasks.task_service import register_task

WINDOW = 4  # watched states used for the velocity
STALE_MS = 15000  # a watched state older than this (UxAS time) says nothing about now
MIN_STEP_S = 0.01  # pairs closer in time are the same sample
MAX_STEP_S = 4.0  # pairs further apart span a gap: not one straight leg
DEAD_RECKON_MS = 100  # below this the last position is used as it is
NO_FIX_DEG = 0.01  # |lat| and |lon| below this: a state without a position fix


def velocity(window: list[cmasi.EntityState]) -> tuple[float, float]:
    """(speed m/s, course deg) as the mean over consecutive pairs of states; (0, 0) if none."""
    speeds: list[float] = []
    sin_sum = cos_sum = 0.0
    prev = window[0] if window else None
    for cur in window[1:]:
        dt = (cur.Time - prev.Time) / 1000.0
        if dt < MIN_STEP_S:
            continue
        if dt > MAX_STEP_S:
            prev = cur
            continue
        frame = LocalFrame(prev.Location.Latitude, prev.Location.Longitude)
        dn, de = frame.to_ne(cur.Location.Latitude, cur.Location.Longitude)
        course = math.atan2(de, dn)
        speeds.append(math.hypot(dn, de) / dt)
        sin_sum += math.sin(course)
        cos_sum += math.cos(course)
        prev = cur
    if not speeds:
        return 0.0, 0.0
    return sum(speeds) / len(speeds), math.degrees(math.atan2(sin_sum, cos_sum)) % 360.0


def predicted_location(window: list[cmasi.EntityState], at_ms: int) -> cmasi.Location3D | None:
    """Where the watched entity is at ``at_ms``: its last position moved along its mean velocity;
    None without states or when the last one is more than 15 s old."""
    if not window:
        return None
    last = window[-1]
    dt_ms = at_ms - last.Time
    if dt_ms > STALE_MS:
        return None
    lat, lon = last.Location.Latitude, last.Location.Longitude
    speed, course = velocity(window)
    if dt_ms > DEAD_RECKON_MS and speed > 0.0:
        run = speed * dt_ms / 1000.0
        c = math.radians(course)
        lat, lon = LocalFrame(lat, lon).to_latlon(run * math.cos(c), run * math.sin(c))
    return cmasi.Location3D(
        Latitude=lat,
        Longitude=lon,
        Altitude=last.Location.Altitude,
        AltitudeType=last.Location.AltitudeType,
    )


@register_task
class OverwatchTaskService(DynamicTaskService):
    """Options and re-plans at the watched entity's predicted position."""

    TYPE_NAME = "OverwatchTaskService"
    TASK_TYPE = impact.WatchTask

    def __init__(self, context=None, name: str | None = None, task: cmasi.Task | None = None):
        super().__init__(context, name, task)
        self.watched: deque[cmasi.EntityState] = deque(maxlen=WINDOW)

    @property
    def watched_id(self) -> int:
        return self.task.WatchedEntityID

    def non_participants(self) -> set[int]:
        return {self.watched_id}  # an entity does not watch itself

    def start(self) -> None:
        super().start()
        if not self.watched:
            self.warn(f"no state of watched entity {self.watched_id} yet; no options until one")

    def _remember_state(self, msg: cmasi.EntityState) -> None:
        super()._remember_state(msg)
        if msg.ID != self.watched_id:
            return
        where = msg.Location
        if abs(where.Latitude) < NO_FIX_DEG and abs(where.Longitude) < NO_FIX_DEG:
            return
        self.watched.append(msg)

    def target(self, state: cmasi.EntityState) -> cmasi.Location3D | None:
        """The watched entity's position predicted to the time of the vehicle's state."""
        return predicted_location(list(self.watched), state.Time)
