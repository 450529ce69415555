"""A vehicle that restarts mid-flight (its process, or the autopilot rebooting): its clock starts
again at 0 and it forgets its mission. The station keeps the vehicle's AirVehicleState times going
on from where they were and, once the vehicle reports no mission (or another one) after flying
ours, uploads the rest of its MissionCommand again (gcs.station holds one RestartTracker)."""

from __future__ import annotations

import copy

from services.messages import cmasi


class RestartTracker:
    """Per vehicle: the clock offset of a restart, the last waypoint it reported, and the
    missions resumed (``resumed``: (vehicle, CommandID, from waypoint), the flight's record)."""

    def __init__(self) -> None:
        self._time_offset: dict[int, int] = {}  # ms added to a restarted vehicle's clock
        self._last_time: dict[int, int] = {}
        self._last_wp: dict[int, int] = {}  # the last CurrentWaypoint each vehicle reported
        self.resumed: list[tuple[int, int, int]] = []

    def vehicle_time(self, state: cmasi.AirVehicleState) -> None:
        """A restarted vehicle's clock starts again at 0: keep its states' Time going on from
        where they were (the tasks compare the times of a vehicle's states)."""
        vid = state.ID
        last = self._last_time.get(vid)
        raw = state.Time
        if last is not None and raw + self._time_offset.get(vid, 0) < last - 1000:
            self._time_offset[vid] = last - raw
        state.Time = raw + self._time_offset.get(vid, 0)
        self._last_time[vid] = state.Time

    def resumption(
        self, state: cmasi.AirVehicleState, link, cmd: cmasi.MissionCommand | None, busy: bool
    ) -> cmasi.MissionCommand | None:
        """The rest of ``cmd`` (the command the vehicle flew) from the last waypoint it was
        flying to, when its ``link`` reports the mission lost and no upload to it is pending or
        running (``busy``); else None. Notes the vehicle's current waypoint either way."""
        vid = state.ID
        if state.CurrentWaypoint:
            self._last_wp[vid] = state.CurrentWaypoint
        if link is None or cmd is None or not link.assembler.mission_lost:
            return None
        if busy:
            return None
        link.assembler.mission_lost = False
        return self.rest(vid, cmd)

    def rest(self, vid: int, cmd: cmasi.MissionCommand) -> cmasi.MissionCommand:
        """``cmd`` from the last waypoint the vehicle reported flying to (its first if that is
        not one of ``cmd``'s), noted in ``resumed``."""
        numbers = {w.Number for w in cmd.WaypointList}
        first = self._last_wp.get(vid, cmd.FirstWaypoint)
        first = first if first in numbers else cmd.FirstWaypoint
        rest = copy.copy(cmd)
        rest.FirstWaypoint = first
        self.resumed.append((vid, cmd.CommandID, first))
        return rest
