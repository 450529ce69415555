"""Sharing the MAVLink vehicles with external LMCP planners (`--lmcp-server`): who commands which.

The rule. A vehicle that an external client has commanded (a MissionCommand, a
VehicleActionCommand, or either inside an AutomationResponse, through gcs.network.lmcp_server)
is the clients' from then on, for the rest of the flight:

- our own services' MissionCommands for it are no longer uploaded, nor their
  VehicleActionCommands flown (one event says so, once per vehicle); what the clients send for
  it is, the latest command winning whichever client sent it (as AMASE does);
- its AirVehicleStates still go on our bus, so our services keep seeing it (a task in progress
  may go on counting it) and every client keeps receiving them;
- it stays the clients' when they disconnect: it flies on what it was told last, since handing
  it back would restart one of our plans in mid-air;
- if it loses its mission (e.g. it restarted), the station resumes the client's command, as it
  resumes its own.

Vehicles no client has commanded stay ours: our services plan and fly them as without a server
(a vehicle no request names cruises as a target, gcs.targets, until a client commands it).

``ServedStation`` is the Station with the server in front: it keeps each vehicle's latest
state, runs the server during the flight, and ends the flight at ``--timeout`` (the normal end:
an INFO event "lmcp server: timeout reached, stopping") or at Ctrl-C, rather than when every
assigned task is complete: an external planner may send work at any time.
"""

from __future__ import annotations

import asyncio
import signal
import socket
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

from gcs.network.lmcp_server import LMCP_SERVER, LmcpServer
from gcs.station import GCS, Station
from gcs.vehicle_commands import VehicleCommands
from services.bus import Envelope
from services.messages import LmcpObject, cmasi

Event = Callable[..., None]


class ExternalPlanner:
    """Which vehicles the external clients command, and which of our commands may still fly."""

    def __init__(self, event: Event) -> None:
        self.event = event
        self.owner: dict[int, str] = {}  # vehicle -> the client that commanded it last
        self.command_ids: dict[int, set[int]] = {}  # vehicle -> CommandIDs of the clients'
        self.suppressed: dict[int, int] = {}  # vehicle -> our commands not flown for it
        self._said: set[int] = set()

    def take(self, vehicle_id: int, client: str, command_id: int | None = None) -> None:
        """A client commands the vehicle (``command_id``: the MissionCommand that will fly)."""
        if vehicle_id not in self.owner:
            self.event(
                f"vehicle {vehicle_id} is commanded by lmcp client {client} from now on: our "
                "own services' commands for it are no longer flown",
                "INFO",
                vehicle_id,
            )
        self.owner[vehicle_id] = client
        if command_id is not None:
            self.adopt(vehicle_id, command_id)

    def adopt(self, vehicle_id: int, command_id: int) -> None:
        """A MissionCommand made here for a client's command (a LoiterAction's mission)."""
        self.command_ids.setdefault(vehicle_id, set()).add(command_id)

    def ours(self, vehicle_id: int) -> bool:
        return vehicle_id not in self.owner

    def allows(self, command: cmasi.MissionCommand) -> bool:
        """Whether a MissionCommand may go up: any for our vehicles; for the clients' vehicles
        only theirs (and the station's resumption of theirs, which keeps the CommandID)."""
        vid = command.VehicleID
        if self.ours(vid) or command.CommandID in self.command_ids.get(vid, ()):
            return True
        self._suppress(vid, f"MissionCommand {command.CommandID}")
        return False

    def allows_action(self, command: cmasi.VehicleActionCommand) -> bool:
        """Whether one of our services' VehicleActionCommands may be flown."""
        if self.ours(command.VehicleID):
            return True
        self._suppress(command.VehicleID, f"VehicleActionCommand {command.CommandID}")
        return False

    def _suppress(self, vid: int, what: str) -> None:
        self.suppressed[vid] = self.suppressed.get(vid, 0) + 1
        if vid not in self._said:
            self._said.add(vid)
            self.event(
                f"our {what} for vehicle {vid} not flown: the vehicle is lmcp client "
                f"{self.owner[vid]}'s (no further such events for it)",
                "INFO",
                vid,
            )


@contextmanager
def _stop_on_sigint(stop: asyncio.Event) -> Iterator[None]:
    """Ctrl-C sets ``stop`` (the flight ends cleanly) while this holds; elsewhere, and off the
    main thread where signals cannot be caught, Ctrl-C is what it always was."""
    loop = asyncio.get_running_loop()
    before = signal.getsignal(signal.SIGINT)
    try:
        loop.add_signal_handler(signal.SIGINT, stop.set)
    except (ValueError, RuntimeError):  # not the main thread
        yield
        return
    try:
        yield
    finally:
        loop.remove_signal_handler(signal.SIGINT)
        signal.signal(signal.SIGINT, before)


class ServedStation(Station):
    """The Station with AMASE's TCP server in front of its fleet (module docstring)."""

    def __init__(self, scenario, *, server_socket: socket.socket, **kwargs) -> None:
        super().__init__(scenario, **kwargs)
        self.external = ExternalPlanner(self._event)
        self.client_commands = VehicleCommands(
            scenario.context.frame, self._link_of, self._fly_client, self._event, self._next_command
        )
        self.server = LmcpServer(server_socket, self)
        self.stop_reason = ""
        self._latest: dict[int, cmasi.AirVehicleState] = {}

    # -- what the server asks of the flight (gcs.network.lmcp_server.ServedFlight) ---------------
    @property
    def speedup(self) -> float:
        return self.clock.speedup

    def scenario_ms(self) -> int:
        return self.clock.now_ms()

    def initial_objects(self) -> list[LmcpObject]:
        """The configurations of the vehicles flown, the zones, regions and tasks, by id."""
        w = self.world
        out: list[LmcpObject] = [w.configs[v] for v in sorted(self.vehicles) if v in w.configs]
        for table in (w.keep_in, w.keep_out, w.regions, w.tasks):
            out += [table[k] for k in sorted(table)]
        return out

    def latest_states(self) -> list[cmasi.AirVehicleState]:
        return [self._latest[v] for v in sorted(self._latest)]

    def flown(self, vehicle_id: int) -> bool:
        return vehicle_id in self.vehicles

    def take_mission(self, command: cmasi.MissionCommand, client: str) -> None:
        vid = command.VehicleID
        if not command.WaypointList:
            self._event(
                f"lmcp client {client}: MissionCommand {command.CommandID} has no waypoints: "
                "not flown",
                "WARNING",
                vid,
            )
            return
        self.external.take(vid, client, command.CommandID)
        self._queue(command)

    def take_action(self, command: cmasi.VehicleActionCommand, client: str) -> None:
        self.external.take(command.VehicleID, client)
        self.client_commands.handle(command)

    def publish(self, obj: LmcpObject) -> None:
        self.bus.publish(obj, sender=LMCP_SERVER)

    def event(self, text: str, level: str = "INFO", vehicle: int | None = None) -> None:
        self._event(text, level, vehicle)

    # -- the station's hooks --------------------------------------------------------------------
    def _fly_client(self, command: cmasi.MissionCommand) -> None:
        """A mission made here for a client's VehicleActionCommand (its LoiterAction)."""
        self.external.adopt(command.VehicleID, command.CommandID)
        self._queue(command)

    def _queue(self, cmd: cmasi.MissionCommand) -> None:
        if self.external.allows(cmd):
            super()._queue(cmd)

    def _see(self, env: Envelope) -> None:
        """What the clients sent is the server's to fly (it is on the bus for the services and
        the log); our services' commands for the clients' vehicles are held back."""
        msg = env.msg
        if env.sender == LMCP_SERVER:
            return
        if isinstance(msg, cmasi.AirVehicleState) and env.sender == GCS:
            self._latest[msg.ID] = msg
        elif (
            isinstance(msg, cmasi.VehicleActionCommand)
            and not isinstance(msg, cmasi.MissionCommand)
            and env.sender != GCS
            and msg.VehicleID in self.vehicles
            and not self.external.allows_action(msg)
        ):
            return
        super()._see(env)

    async def _until_done(self, deadline: float, timeout_s: float) -> bool:
        """Serve until ``timeout_s`` wall seconds from now (the normal end) or Ctrl-C. True
        unless the scenario holds requests of its own whose tasks are not all done."""
        stop = asyncio.Event()
        end = time.monotonic() + timeout_s
        await self.server.start()
        self._event(f"lmcp server: serving on {self.server.address} (AMASE's TCP server role)")
        try:
            with _stop_on_sigint(stop):
                while not stop.is_set() and time.monotonic() < end:
                    self.bus.run_until(self.clock.wall_ms())
                    await asyncio.sleep(0.005)
                self.bus.run_until(self.clock.wall_ms())
            self.stop_reason = "interrupted" if stop.is_set() else "timeout reached"
            self._event(f"lmcp server: {self.stop_reason}, stopping")
        finally:
            await self.server.close()
            self.client_commands.report()
            await self.client_commands.close()
        self._event(f"lmcp server: {dict(sorted(self.server.stats.items()))}")
        return self.finished() if self.world.requests else True
