"""One simulated aircraft: flight model, autopilot, fence and parameters behind a MAVLink link.
step() advances sim time by one control period; service() handles the link (wall-clock protocol
timers, sim-clock telemetry)."""

from __future__ import annotations

import math
import time
from struct import error as struct_error

from sim import commands, failsafes
from sim import items as it
from sim import takeoff_landing as tl
from sim import telemetry as tm
from sim.autopilot import Autopilot, Orbit
from sim.control import Controller, Gains
from sim.dialects import Dialect, dialect_for
from sim.fdm import FlightModel
from sim.fence import Fence, check_list
from sim.geo import LocalFrame, turn_radius
from sim.link import Link
from sim.mission_server import MissionServer
from sim.params import Airframe
from sim.wind import Wind
from vehicles import VehicleSpec

JSBSIM_RATE_HZ = 60.0
CONTROL_DIVIDER = 2  # JSBSim steps per autopilot step (30 Hz control)
FENCE_DIVIDER = 3  # control steps per fence check (10 Hz)
PARAM_TYPE_REAL32 = 9
SEVERITY_WARNING, SEVERITY_INFO = 4, 6
MAV_TYPE_GCS = 6


class SimVehicle:
    """A MAVLink system (sysid from the spec, component 1) flying a JSBSim airframe."""

    def __init__(
        self,
        spec: VehicleSpec,
        gcs_port: int = 14550,
        gcs_host: str = "127.0.0.1",
        speedup: float = 0.0,
        rate_hz: float = JSBSIM_RATE_HZ,
        control_divider: int = CONTROL_DIVIDER,
        signing_key: bytes | None = None,
        dialect: Dialect | None = None,
    ) -> None:
        """dialect: the autopilot conventions; None = dialect_for(spec.autopilot)."""
        init = spec.initial
        if init is None:
            raise ValueError(f"vehicle {spec.id}: no initial position ([initial] table)")
        self.spec = spec
        self.sysid = spec.mavlink_sysid
        airspeed = init.airspeed_mps or spec.cruise_speed_mps
        self.fdm = FlightModel(
            spec.jsbsim_model,
            init.lat_deg,
            init.lon_deg,
            init.alt_m,
            init.heading_deg,
            airspeed,
            root_dir=spec.jsbsim_root,
            rate_hz=rate_hz,
            ground_alt_m=init.ground_alt_m,
            on_ground=spec.on_ground,
        )
        self.fdm.set_wind(Wind(spec.wind_from_deg, spec.wind_speed_mps, spec.turbulence))
        self.divider = control_divider
        self.dt = self.fdm.dt * control_divider
        self.home_latlon = (init.lat_deg, init.lon_deg)
        # Home is on the ground, where a real autopilot armed: an aircraft started in the air
        # stands for one that took off from the ground under it, so relative (AGL) altitudes
        # count from that ground, not from the altitude it was started at.
        self.home_alt = init.alt_m if spec.on_ground else init.ground_alt_m
        self.frame = LocalFrame(init.lat_deg, init.lon_deg)
        radius = math.ceil(1.25 * turn_radius(spec.cruise_speed_mps, spec.max_bank_deg))
        self.dialect = dialect or dialect_for(spec.autopilot)
        self.params = self.dialect.params(
            Airframe(
                self.sysid,
                spec.cruise_speed_mps,
                spec.min_speed_mps,
                spec.max_speed_mps,
                spec.max_bank_deg,
                float(radius),
                speedup,
            )
        )
        ctl = Controller(
            self.fdm.trim_elevator, self.fdm.trim_throttle, spec.max_climb_mps, Gains()
        )
        self.autopilot = Autopilot(
            self.frame,
            self.home_alt,
            ctl,
            self.params,
            spec.min_speed_mps,
            spec.max_speed_mps,
            self.dialect,
        )
        if spec.on_ground:
            # Stopped on the runway, disarmed (sim.takeoff_landing parks it: idle, brakes on)
            # until armed and flown off by a NAV_TAKEOFF.
            self.autopilot.armed = False
            self.autopilot.landed_state = tl.ON_GROUND
        else:
            # Start circling clockwise through the launch point, tangent to the initial heading.
            hdg = math.radians(init.heading_deg)
            r = self.autopilot.loiter_radius()
            self.autopilot.orbit = Orbit(
                (r * -math.sin(hdg), r * math.cos(hdg)), r, True, init.alt_m
            )
        self.fence = Fence(self.frame)
        failsafes.attach(self)  # the JSBSim fuel as the energy, and its failsafe
        self.telemetry = tm.Telemetry()
        self.link = Link(self.sysid, gcs_port, spec.port, gcs_host, signing_key)
        self.mission = MissionServer(
            self.send,
            self._commit,
            self._validate_list,
            store=self._stored_list,
        )
        if self.dialect.home_at_zero:  # ArduPilot: a mission always holds home at 0
            self.mission.lists[it.MISSION] = self._stored_list(it.MISSION, [])
            self.autopilot.set_mission(self.mission.lists[it.MISSION])
        self.sim_time = 0.0
        self.epoch_s = time.time()
        self.unhandled = 0
        self._steps = 0
        self._heartbeat_now = False
        self.gcs_heard: float | None = None  # wall time of the last GCS HEARTBEAT
        self.gcs_failsafe = False  # True while the GCS-loss failsafe is on

    @property
    def port(self) -> int:
        """The vehicle's own UDP port on 127.0.0.1."""
        return self.link.port

    # ---- dynamics -----------------------------------------------------------------------------
    def step(self) -> None:
        """Advance by one autopilot period (dt): guidance, control, JSBSim, fence."""
        controls = self.autopilot.update(self.fdm.state, self.dt)
        self.fdm.command(*controls)
        self.fdm.step(self.divider)
        self.sim_time += self.dt
        self._steps += 1
        if self.fence.zones and self._steps % FENCE_DIVIDER == 0:
            self._check_fence()
        failsafes.check(self)

    def _check_fence(self) -> None:
        """A new breach: STATUSTEXT, then the dialect's action (ArduPlane FENCE_ACTION, PX4
        GF_ACTION); GUIDED heads for the fence return point where the autopilot uses it."""
        if not self.dialect.fence_enabled(self.params):
            return
        s = self.fdm.state
        was = self.fence.breached
        started = self.fence.update(
            self.frame.to_ne(s.lat_deg, s.lon_deg), int(self.sim_time * 1e3)
        )
        if started:
            self.statustext("Fence breach", SEVERITY_WARNING)
            response = self.dialect.fence_action(self.params)
            if response is not None and response.to_return_point:
                lat, lon = self.fence.return_point or self.home_latlon
                self.autopilot.reposition(lat, lon, None, 0.0)
            elif response is not None:
                self.autopilot.set_mode(response.mode)
            self._heartbeat_now = True
        if was != self.fence.breached:
            self.send_now(tm.FENCE_STATUS)

    # ---- battery: the JSBSim fuel, reported as a fuel monitor does (sim.energy) ----------------
    def battery_remaining(self) -> float:
        """Usable fuel left, percent of the full tanks."""
        return self.energy.remaining_pct()

    def battery_voltage(self) -> float:
        """The fuel monitor's fixed voltage."""
        return self.energy.voltage()

    def battery_current(self) -> float:
        """The fuel monitor's current: litres per hour."""
        return self.energy.current()

    # ---- the link -------------------------------------------------------------------------------
    def send(self, msg) -> None:
        """Send one message to the ground station(s)."""
        self.link.send(msg)

    def send_now(self, msg_id: int) -> bool:
        """Send telemetry message msg_id once (REQUEST_MESSAGE); False if we cannot build it."""
        msg = tm.build(self, msg_id)
        if msg is None:
            return False
        self.send(msg)
        return True

    def statustext(self, text: str, severity: int = SEVERITY_INFO) -> None:
        """A STATUSTEXT line for the operator."""
        self.send(self.link.mav.statustext_encode(severity, text.encode()[:50]))

    def after_command(self, command: int) -> None:
        """Report a changed mode or arm state at once rather than at the next heartbeat."""
        self._heartbeat_now = True

    def service(self, wall_now: float | None = None) -> None:
        """Handle received messages, protocol timers, mission events and due telemetry."""
        now = time.monotonic() if wall_now is None else wall_now
        for msg, _addr in self.link.receive():
            try:
                self._dispatch(msg, now)
            except (ValueError, TypeError, AttributeError, OverflowError, struct_error):
                self.link.stats.rx_bad += 1  # a well-framed message with nonsense in it
        self.mission.poll(now)
        ap = self.autopilot
        for seq in ap.reached:
            self.send(self.link.mav.mission_item_reached_encode(seq))
        ap.reached.clear()
        if ap.current_changed:
            ap.current_changed = False
            self.send_now(tm.MISSION_CURRENT)
        for text in ap.events:
            self.statustext(text)
        ap.events.clear()
        self._check_gcs_loss(now)
        if self._heartbeat_now:
            self._heartbeat_now = False
            self.send_now(tm.HEARTBEAT)
        for mid in self.telemetry.due(self.sim_time):
            self.send_now(mid)

    def _check_gcs_loss(self, now: float) -> None:
        """The GCS-loss failsafe as the dialect reads its parameters (ArduPlane FS_GCS_ENABL /
        FS_LONG_TIMEOUT / FS_LONG_ACTN; PX4 NAV_DLL_ACT / COM_DL_LOSS_T): once a GCS has been
        heard and then stays silent that many wall seconds (the GCS heartbeats by the wall
        clock, whatever the speed-up), the mode changes or the flight goes on. Hearing the GCS
        again clears it (the mode stays)."""
        timeout = self.dialect.gcs_loss(self.params)
        if self.gcs_heard is None or timeout is None:
            return
        silent = now - self.gcs_heard
        if not self.gcs_failsafe and silent > timeout:
            self.gcs_failsafe = True
            ap = self.autopilot
            action = self.dialect.gcs_loss_action(self.params, ap.mode)
            what = self.dialect.mode_name(action) if action is not None else "continuing"
            self.statustext(f"GCS failsafe: {what} after {silent:.0f} s", SEVERITY_WARNING)
            if action is not None:
                ap.set_mode(action)
                self._heartbeat_now = True

    def _gcs_heartbeat(self, msg, now: float) -> None:
        if int(getattr(msg, "type", -1)) != MAV_TYPE_GCS:
            return
        self.gcs_heard = now
        if self.gcs_failsafe:
            self.gcs_failsafe = False
            self.statustext("GCS failsafe cleared")

    def _for_us(self, msg) -> bool:
        ts = getattr(msg, "target_system", 0)
        tc = getattr(msg, "target_component", 0)
        return ts in (0, self.sysid) and tc in (0, 1)

    def _dispatch(self, msg, now: float) -> None:
        kind = msg.get_type()
        if kind == "HEARTBEAT":
            self._gcs_heartbeat(msg, now)
            return
        if not self._for_us(msg):
            return
        if self.mission.handle(msg, now):
            return
        if kind in ("COMMAND_LONG", "COMMAND_INT"):
            commands.handle(self, msg)
        elif kind == "MISSION_SET_CURRENT":
            self.autopilot.set_current(int(msg.seq))
            self.send_now(tm.MISSION_CURRENT)
        elif kind == "SET_MODE":
            result = commands.set_mode_message(self, msg.base_mode, msg.custom_mode)
            self.send(self.link.mav.command_ack_encode(11, result))
            self._heartbeat_now = True
        elif kind == "PARAM_REQUEST_LIST":
            for name in self.params.names():
                self._param_value(name)
        elif kind == "PARAM_REQUEST_READ":
            name = (
                _param_name(msg.param_id)
                if msg.param_index < 0
                else self.params.name_at(msg.param_index)
            )
            if name in self.params:
                self._param_value(name)
        elif kind == "PARAM_SET":
            name = _param_name(msg.param_id)
            if name in self.params:
                self.params.set(name, float(msg.param_value))
                self._param_value(name)
        elif kind != "REQUEST_DATA_STREAM":
            self.unhandled += 1

    def _param_value(self, name: str) -> None:
        self.send(
            self.link.mav.param_value_encode(
                name.encode(),
                self.params[name],
                PARAM_TYPE_REAL32,
                len(self.params),
                self.params.index(name),
            )
        )

    def home_item(self) -> it.Item:
        """Home as ArduPilot's mission item 0."""
        return self.dialect.home_item(*self.home_latlon, self.home_alt)

    def _stored_list(self, mission_type: int, items: list[it.Item]) -> list[it.Item]:
        if mission_type != it.MISSION:
            return list(items)
        return self.dialect.stored_mission(items, self.home_item())

    def _commit(self, mission_type: int, items: list[it.Item]) -> None:
        if mission_type == it.MISSION:
            self.autopilot.set_mission(items)
            self.statustext(f"Mission accepted: {len(items)} items")
            self._heartbeat_now = True
        elif mission_type == it.FENCE:
            self.fence.load(items)

    def _validate_list(self, mission_type: int, items: list[it.Item]) -> str | None:
        return check_list(items) if mission_type == it.FENCE else None

    def close(self) -> None:
        """Release the socket."""
        self.link.close()


def _param_name(raw: str | bytes) -> str:
    if isinstance(raw, bytes):
        raw = raw.decode("ascii", "replace")
    return raw.split("\x00", 1)[0]
