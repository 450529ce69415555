"""``gcs run CFG``: a cfg run as a UxAS node, the drop-in for running OpenUxAS with that cfg.

Its services run on the wall clock, its ``<Bridge>``s carry the bus to AMASE, to other UxAS
nodes and to viewers, and what happens is said as one-line events on stderr, as ``gcs fly``
does. It runs until ``--duration`` wall seconds have passed or it is interrupted (Ctrl-C or
SIGTERM: exit 0, a "stopped" event), then stops the bridges and prints one line per bridge.
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import importlib
import signal
import sys
import time
from collections.abc import Callable

from gcs.bus_log_file import open_log_writer
from gcs.cli import CliError, load_and_warn
from gcs.flight_record import EventLog
from gcs.network.bridge import BRIDGE_TYPES, Bridge, BridgeOptions
from gcs.network.envelope import WireMessage
from gcs.network.node import UxasNode
from services.bus import BROADCAST, Bus, Envelope
from services.clock import WallClock
from services.messages import LmcpObject, cmasi, uxtask
from services.runner import ScenarioRun, build
from services.scenario import Scenario

# The modules that register bridge types, in one place.
BRIDGE_MODULES = (
    "gcs.network.tcp_bridge",
    "gcs.network.zyre_bridge",
    "gcs.network.publish_pull_bridge",
)
TICK_S = 0.005  # how often the loop advances the bus, as the station's fly loop does


def bridge_types() -> dict[str, type[Bridge]]:
    """Every bridge type, registered by importing its module."""
    for module in BRIDGE_MODULES:
        importlib.import_module(module)
    return BRIDGE_TYPES


def _sent_how(bridge: Bridge) -> str:
    """What became of an export: a TcpBridge client queues while its peer is away; a server
    with no client has nobody to send to (as OpenUxAS's ZMQ_STREAM)."""
    if getattr(bridge, "connected", True):
        return f"exported via {bridge.name}"
    if getattr(bridge, "server", False):
        return f"not sent: no client on {bridge.name}"
    return f"queued for {bridge.name} (not connected yet)"


class RunEvents:
    """The run's progress as events: requests, plans, exported missions, tasks, errors."""

    def __init__(self, event: EventLog) -> None:
        self.event = event
        self.first_mission_ms: int | None = None

    def see(self, env: Envelope) -> None:
        msg = env.msg
        if isinstance(msg, uxtask.UniqueAutomationRequest):
            self.event(f"request {msg.RequestID} validated and sent for planning")
        elif isinstance(msg, cmasi.AutomationResponse) and env.to == BROADCAST:
            cmds = [m for m in msg.MissionCommandList if m is not None]
            if msg.Info:
                problems = "; ".join(kv.Value.strip() for kv in msg.Info)
                self.event(f"plan failed: {problems}", "WARNING")
            self.event(
                f"AutomationResponse ready: missions for vehicles {[m.VehicleID for m in cmds]}"
            )
        elif isinstance(msg, uxtask.TaskActive):
            self.event(f"task {msg.TaskID} active on vehicle {msg.EntityID}", vehicle=msg.EntityID)
        elif isinstance(msg, uxtask.TaskComplete):
            self.event(f"task {msg.TaskID} complete")
        elif (
            isinstance(msg, cmasi.ServiceStatus) and msg.StatusType == cmasi.ServiceStatusType.Error
        ):
            for kv in msg.Info:
                self.event(f"ServiceStatus error: {kv.Key}: {kv.Value}".strip(), "ERROR")

    def exported(self, bridge: Bridge, wm: WireMessage, obj: LmcpObject) -> None:
        if isinstance(obj, cmasi.MissionCommand):
            if self.first_mission_ms is None:
                self.first_mission_ms = self.event.now_ms()
            self.event(
                f"MissionCommand {obj.CommandID} for vehicle {obj.VehicleID} "
                f"({len(obj.WaypointList)} waypoints) " + _sent_how(bridge),
                vehicle=obj.VehicleID,
            )


def build_bridges(
    scenario: Scenario, node: UxasNode, options: BridgeOptions, warn: Callable[[str], None]
) -> list[Bridge]:
    """Every ``<Bridge>`` of the cfg, in order; an unknown type is a warning, not an error."""
    types = bridge_types()
    bridges = []
    for element in scenario.bridges:
        type_name = element.get("Type", "")
        cls = types.get(type_name)
        if cls is None:
            warn(f"gcs run: warning: bridge type {type_name} not implemented (skipped)")
            continue
        bridge = cls(node, element, options)
        node.add_bridge(bridge)
        bridges.append(bridge)
    return bridges


class UxasRun:
    """A cfg's services and bridges on one bus and one wall clock."""

    def __init__(
        self,
        scenario: Scenario,
        options: BridgeOptions,
        *,
        log=None,
        say: Callable[[str], None] | None = None,
    ) -> None:
        self.say = say or (lambda text: print(text, file=sys.stderr))
        self.clock = WallClock(1.0)
        self.bus = Bus(self.clock, log=log)
        self.event = EventLog(self.clock.now_ms, self.say)
        self.scenario_run: ScenarioRun = build(scenario, self.bus)
        if self.scenario_run.unimplemented:
            self.say(
                "gcs run: warning: services not implemented yet (skipped): "
                + ", ".join(self.scenario_run.unimplemented)
            )
        ctx = scenario.context
        self.node = UxasNode(self.bus, ctx.entity_id, ctx.entity_type, self.event)
        self.events = RunEvents(self.event)
        self.bus.observers.append(self.events.see)
        self.node.on_export = self.events.exported
        self.bridges = build_bridges(scenario, self.node, options, self.say)

    async def run(self, duration_s: float | None, stop: asyncio.Event | None = None) -> None:
        """Start the bridges, advance the bus with the wall clock until the duration is up or
        ``stop`` is set, then stop the bridges. A BridgeError from a start propagates."""
        stop = stop or asyncio.Event()
        try:
            for bridge in self.bridges:
                await bridge.start()
            self.clock.resync()  # scenario time 0 is when the node is up
            deadline = None if duration_s is None else time.monotonic() + duration_s
            while not stop.is_set() and (deadline is None or time.monotonic() < deadline):
                self.bus.run_until(self.clock.wall_ms())
                await asyncio.sleep(TICK_S)
            self.bus.run_until(self.clock.wall_ms())
            self.event("stopped")
        finally:
            await self.node.stop()
            for bridge in self.bridges:
                await bridge.stop()

    def summary(self) -> list[str]:
        return [bridge.summary() for bridge in self.bridges]


async def _main(uxas: UxasRun, duration_s: float | None) -> None:
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGINT, signal.SIGTERM):
        with contextlib.suppress(NotImplementedError, RuntimeError):  # asyncio: not on Windows
            loop.add_signal_handler(sig, stop.set)
    await uxas.run(duration_s, stop)


def run_cfg(args: argparse.Namespace) -> int:
    """The ``gcs run`` command."""
    if args.duration is not None and args.duration <= 0:
        raise CliError(f"--duration {args.duration:g} must be > 0")
    scenario = load_and_warn(args.cfg)
    if scenario.kind != "cfg":
        raise CliError(f"{args.cfg}: gcs run needs an OpenUxAS cfg file (a <UxAS> root element)")
    try:
        log = open_log_writer(args.log) if args.log else None
    except OSError as exc:
        raise CliError(f"--log {args.log}: cannot write: {exc.strerror or exc}") from None
    options = BridgeOptions(bind_address=args.bind_address, network_device=args.network_device)
    try:
        uxas = UxasRun(scenario, options, log=log)
        asyncio.run(_main(uxas, args.duration))
    finally:
        if log is not None:
            log.close()
    for line in uxas.summary():
        print(line)
    return 0
