"""VehicleActionCommands from the services → MAVLink, as an autopilot can fly them.

- SpeedOverrideAction (Rendezvous): MAV_CMD_DO_CHANGE_SPEED. Per vehicle only the latest wanted
  speed counts; it is sent when it differs from the last one sent by more than
  ``SPEED_TOLERANCE_MPS``, with one command in flight per vehicle.
- LoiterAction (MultiVehicleWatch): a one-waypoint MissionCommand at the loiter location,
  uploaded as any mission, when the loiter moved more than ``LOITER_MOVE_M``, its radius
  changed, or it serves other tasks than the last one sent to that vehicle.
- Gimbal actions: the aircraft have no gimbal; they are counted and reported once per vehicle.
- Anything else: one warning per action type.
"""

from __future__ import annotations

import asyncio
import copy
import math
from collections import Counter
from collections.abc import Callable
from typing import Protocol

from pymavlink.dialects.v20 import common as mav

from gcs.vehicle_link import LinkError
from services.geometry.frame import LocalFrame
from services.messages import cmasi, uxnative

SPEED_TOLERANCE_MPS = 0.3
LOITER_MOVE_M = 50.0
RADIUS_TOLERANCE_M = 0.5
# The loiter mission's waypoint Number: far from any plan's numbers, so that a vehicle's
# WaypointPlanManager, seeing it as CurrentWaypoint, finds no segment of its own to serve.
LOITER_WAYPOINT = 2_000_000_001
AIRSPEED = 0.0  # DO_CHANGE_SPEED param1: airspeed
GIMBAL_ACTIONS = (cmasi.GimbalAngleAction, cmasi.GimbalStareAction, cmasi.GimbalScanAction)


class CommandLink(Protocol):
    """What the translation needs of a vehicle's link (gcs.vehicle_link.VehicleLink)."""

    async def command_long(self, command: int, *params: float) -> None: ...


def speed_command(speed_mps: float) -> tuple[int, tuple[float, float, float]]:
    """The COMMAND_LONG of a speed override: DO_CHANGE_SPEED, airspeed, speed, throttle as is."""
    return mav.MAV_CMD_DO_CHANGE_SPEED, (AIRSPEED, float(speed_mps), -1.0)


def loiter_mission(
    vehicle_id: int, action: cmasi.LoiterAction, command_id: int
) -> cmasi.MissionCommand:
    """A one-waypoint MissionCommand that flies the loiter.

    The LoiterAction goes in the command's own VehicleActionList, which gcs.mission_items puts
    before the waypoint: the vehicle flies straight onto the circle (not over its centre
    first) and an unlimited loiter never ends. The waypoint carries the action's tasks, so
    MISSION_CURRENT maps back to them and the vehicle stays on task while it circles."""
    loc = action.Location
    waypoint = cmasi.Waypoint(
        Latitude=loc.Latitude,
        Longitude=loc.Longitude,
        Altitude=loc.Altitude,
        AltitudeType=loc.AltitudeType,
        Number=LOITER_WAYPOINT,
        NextWaypoint=LOITER_WAYPOINT,
        Speed=action.Airspeed if action.Airspeed > 0 else 0.0,
        SpeedType=cmasi.SpeedType.Airspeed,
        AssociatedTasks=list(action.AssociatedTaskList),
    )
    return cmasi.MissionCommand(
        CommandID=command_id,
        VehicleID=vehicle_id,
        Status=cmasi.CommandStatusType.Approved,
        VehicleActionList=[copy.deepcopy(action)],
        WaypointList=[waypoint],
        FirstWaypoint=LOITER_WAYPOINT,
    )


class VehicleCommands:
    """Flies the services' VehicleActionCommands on the fleet.

    ``link_of(vehicle)`` gives a vehicle's link (None if not discovered), ``upload(command)``
    queues a MissionCommand on the station's upload path, ``event(text, level, vehicle)``
    reports, ``next_command_id()`` numbers the missions made here."""

    def __init__(
        self,
        frame: LocalFrame,
        link_of: Callable[[int], CommandLink | None],
        upload: Callable[[cmasi.MissionCommand], None],
        event: Callable[[str, str, int | None], None],
        next_command_id: Callable[[], int],
    ) -> None:
        self.frame = frame
        self.link_of = link_of
        self.upload = upload
        self.event = event
        self.next_command_id = next_command_id
        self.speeds_sent: dict[int, list[float]] = {}
        self.loiters_sent: dict[int, list[cmasi.MissionCommand]] = {}
        self.gimbal: Counter[int] = Counter()
        self._wanted: dict[int, float] = {}
        self._speed_tasks: dict[int, asyncio.Task] = {}
        self._warned: set[str] = set()

    def handle(self, command: cmasi.VehicleActionCommand) -> None:
        """Translate each action of one command addressed to ``command.VehicleID``."""
        for action in command.VehicleActionList:
            if isinstance(action, uxnative.SpeedOverrideAction):
                self.want_speed(action.VehicleID or command.VehicleID, action.Speed)
            elif isinstance(action, cmasi.LoiterAction):
                self.loiter(command.VehicleID, action)
            elif isinstance(action, GIMBAL_ACTIONS):
                self.gimbal[command.VehicleID] += 1
            elif action is not None and action.LMCP_NAME not in self._warned:
                self._warned.add(action.LMCP_NAME)
                self.event(
                    f"{action.LMCP_NAME} in a VehicleActionCommand for vehicle "
                    f"{command.VehicleID}: not flown (no MAVLink translation)",
                    "WARNING",
                    command.VehicleID,
                )

    # -- speed --------------------------------------------------------------------------------
    def want_speed(self, vehicle_id: int, speed_mps: float) -> None:
        """Take the latest wanted speed; start the vehicle's sender unless one is running."""
        if not speed_mps > 0:
            return
        self._wanted[vehicle_id] = float(speed_mps)
        task = self._speed_tasks.get(vehicle_id)
        if task is None or task.done():
            self._speed_tasks[vehicle_id] = asyncio.get_running_loop().create_task(
                self._send_speeds(vehicle_id), name=f"gcs-speed-{vehicle_id}"
            )

    def _due(self, vehicle_id: int) -> float | None:
        want = self._wanted.get(vehicle_id)
        sent = self.speeds_sent.get(vehicle_id)
        if want is None or (sent and abs(want - sent[-1]) <= SPEED_TOLERANCE_MPS):
            return None
        return want

    async def _send_speeds(self, vehicle_id: int) -> None:
        while (speed := self._due(vehicle_id)) is not None:
            link = self.link_of(vehicle_id)
            if link is None:
                self.event(
                    f"speed {speed:.1f} m/s for vehicle {vehicle_id}: no link",
                    "WARNING",
                    vehicle_id,
                )
                return
            command, params = speed_command(speed)
            try:
                await link.command_long(command, *params)
            except (LinkError, ValueError) as exc:
                self._wanted.pop(vehicle_id, None)  # the next override tries again
                self.event(
                    f"speed {speed:.1f} m/s for vehicle {vehicle_id} not set: {exc}",
                    "WARNING",
                    vehicle_id,
                )
                return
            self.speeds_sent.setdefault(vehicle_id, []).append(speed)
            self.event(f"vehicle {vehicle_id} speed set to {speed:.1f} m/s", "INFO", vehicle_id)

    # -- loiter -------------------------------------------------------------------------------
    def loiter(self, vehicle_id: int, action: cmasi.LoiterAction) -> None:
        """Upload the loiter as a mission unless the last one sent is the same loiter."""
        last = self.loiters_sent.get(vehicle_id)
        if last and not self._moved(last[-1], action):
            return
        mission = loiter_mission(vehicle_id, action, self.next_command_id())
        self.loiters_sent.setdefault(vehicle_id, []).append(mission)
        self.upload(mission)

    def _moved(self, sent: cmasi.MissionCommand, action: cmasi.LoiterAction) -> bool:
        before = sent.VehicleActionList[0]
        a, b = before.Location, action.Location
        distance = math.dist(
            self.frame.to_ne(a.Latitude, a.Longitude), self.frame.to_ne(b.Latitude, b.Longitude)
        )
        return (
            distance > LOITER_MOVE_M
            or abs(before.Radius - action.Radius) > RADIUS_TOLERANCE_M
            or sorted(before.AssociatedTaskList) != sorted(action.AssociatedTaskList)
        )

    # -- end of flight ------------------------------------------------------------------------
    def report(self) -> None:
        """One event per vehicle whose gimbal actions were not flown."""
        for vid, n in sorted(self.gimbal.items()):
            self.event(f"{n} gimbal actions not flown on vehicle {vid}", "INFO", vid)

    async def close(self) -> None:
        """Stop the speed senders still waiting for an answer."""
        for task in self._speed_tasks.values():
            task.cancel()
        await asyncio.gather(*self._speed_tasks.values(), return_exceptions=True)
