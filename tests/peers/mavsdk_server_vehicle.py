"""An independent vehicle for the gcs to fly: mavsdk 4.1's server components (autopilot side,
MissionRawServer + ActionServer + TelemetryServer) with a few lines of flying logic on top.

    python tests/peers/mavsdk_server_vehicle.py GCS_PORT SYSID

Sends to udpout 127.0.0.1:GCS_PORT, prints "VEHICLE READY" once up and runs until SIGTERM. In
mission mode it flies to each NAV_WAYPOINT in turn (other items are done at once) (a straight line at 25 m/s, sped up STEP_S per tick)
and calls set_current_item_complete() there, which sends MISSION_ITEM_REACHED and MISSION_CURRENT.
Shares no code with the gcs or the sim.
"""

from __future__ import annotations

import ctypes
import math
import signal
import sys
import threading
import time

from mavsdk import ComponentType, Configuration, Mavsdk, log_subscribe
from mavsdk.cmavsdk_loader import _cmavsdk_lib
from mavsdk.plugins.action_server import ActionServer, AllowableFlightModes, FlightMode
from mavsdk.plugins.mission_raw_server import MissionRawServer
from mavsdk.plugins.telemetry_server import (
    AngularVelocityBody,
    Battery,
    EulerAngle,
    Heading,
    Position,
    TelemetryServer,
    VelocityNed,
)

MAV_TYPE_FIXED_WING = 1
NAV_WAYPOINT = 16
TICK_S = 0.02  # wall
STEP_S = 2.0  # vehicle seconds flown per tick: 100x faster than real time
SPEED = 25.0
START = (45.3, -121.0, 700.0)


def main(argv: list[str]) -> int:
    port, sysid = int(argv[0]), int(argv[1])
    log_subscribe(lambda level, msg, f, line: level < 3)
    cfg = Configuration.create_with_component_type(ComponentType.AUTOPILOT)
    cfg.system_id = sysid
    _cmavsdk_lib.mavsdk_configuration_set_mav_type.argtypes = [ctypes.c_void_p, ctypes.c_uint8]
    _cmavsdk_lib.mavsdk_configuration_set_mav_type(cfg._handle, MAV_TYPE_FIXED_WING)
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    with Mavsdk(cfg) as m:
        m.add_any_connection(f"udpout://127.0.0.1:{port}")
        sc = m.server_component()
        mission, action, telemetry = MissionRawServer(sc), ActionServer(sc), TelemetryServer(sc)
        action.set_armable(True, True)
        action.set_disarmable(True, True)
        action.set_allowable_flight_modes(
            AllowableFlightModes(True, True, True, True, True, True, True)
        )
        state = {"items": [], "mode": FlightMode.HOLD, "current": 0}
        lock = threading.Lock()

        def on_mission(result, plan, _ud=None) -> None:
            with lock:
                state["items"] = list(plan.mission_items)
                state["current"] = 0

        def on_mode(result, mode, _ud=None) -> None:
            with lock:
                state["mode"] = mode

        mission.subscribe_incoming_mission(on_mission)
        action.subscribe_flight_mode_change(on_mode)
        lat, lon, alt = START
        heading = 0.0
        print("VEHICLE READY", flush=True)
        while not stop.is_set():
            with lock:
                flying = state["mode"] == FlightMode.MISSION and state["current"] < len(
                    state["items"]
                )
                target = state["items"][state["current"]] if flying else None
            vn = ve = 0.0
            if target is not None and target.command != NAV_WAYPOINT:
                with lock:
                    state["current"] += 1  # DO_ items take no flying: done at once
                mission.set_current_item_complete()
            elif target is not None:
                tlat, tlon = target.x / 1e7, target.y / 1e7
                dn = (tlat - lat) * 111_320.0
                de = (tlon - lon) * 111_320.0 * math.cos(math.radians(lat))
                dist = math.hypot(dn, de)
                step = SPEED * STEP_S
                if dist <= step:
                    lat, lon = tlat, tlon
                    with lock:
                        state["current"] += 1
                    mission.set_current_item_complete()
                else:
                    vn, ve = SPEED * dn / dist, SPEED * de / dist
                    lat += vn * STEP_S / 111_320.0
                    lon += ve * STEP_S / (111_320.0 * math.cos(math.radians(lat)))
                    heading = math.degrees(math.atan2(ve, vn)) % 360.0
            telemetry.publish_position(
                Position(lat, lon, alt, alt - START[2]), VelocityNed(vn, ve, 0.0), Heading(heading)
            )
            telemetry.publish_attitude(
                EulerAngle(0.0, 0.0, heading, int(time.monotonic() * 1e6)),
                AngularVelocityBody(0, 0, 0),
            )
            telemetry.publish_battery(Battery(12.3, 0.88))  # a fraction: mavsdk sends 88 %
            time.sleep(TICK_S)
        for plugin in (mission, action, telemetry):
            plugin.destroy()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
