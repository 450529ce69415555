"""JSBSim flight model wrapper: an aircraft started in the air, stepped in fixed increments, with
its state read back in SI units. No output files, no banner, no JSBSim autopilot."""

from __future__ import annotations

import math
from dataclasses import dataclass

import jsbsim

from sim.geo import FT, KT
from sim.wind import Wind, apply

jsbsim.FGJSBBase().debug_lvl = 0


@dataclass
class FdmState:
    """Aircraft state in SI units; updated in place each step."""

    lat_deg: float = 0.0
    lon_deg: float = 0.0
    alt_m: float = 0.0  # MSL
    v_north: float = 0.0
    v_east: float = 0.0
    v_down: float = 0.0
    airspeed: float = 0.0  # calibrated, m/s
    true_airspeed: float = 0.0
    roll: float = 0.0  # rad
    pitch: float = 0.0
    yaw: float = 0.0  # true heading, rad
    p: float = 0.0  # body rates, rad/s
    q: float = 0.0
    r: float = 0.0
    beta: float = 0.0  # sideslip, rad
    throttle: float = 0.0
    wind_north: float = 0.0  # air velocity incl. turbulence, m/s NED (see sim.wind)
    wind_east: float = 0.0
    wind_down: float = 0.0


class FlightModel:
    """One JSBSim FGFDMExec: load the model, set the initial state in the air, step, read state."""

    def __init__(
        self,
        model: str,
        lat_deg: float,
        lon_deg: float,
        alt_m: float,
        heading_deg: float,
        airspeed_mps: float,
        root_dir: str = "",
        rate_hz: float = 120.0,
        ground_alt_m: float = 0.0,
    ) -> None:
        fdm = jsbsim.FGFDMExec(root_dir or None)
        fdm.set_debug_level(0)
        if not fdm.load_model(model):
            raise ValueError(f"JSBSim could not load aircraft model {model!r}")
        fdm.disable_output()
        fdm.set_dt(1.0 / rate_hz)
        fdm["ic/lat-geod-deg"] = lat_deg
        fdm["ic/long-gc-deg"] = lon_deg
        fdm["ic/terrain-elevation-ft"] = ground_alt_m / FT
        fdm["ic/h-sl-ft"] = alt_m / FT
        fdm["ic/psi-true-deg"] = heading_deg
        fdm["ic/vc-kts"] = airspeed_mps / KT
        fdm["ic/gamma-deg"] = 0.0
        if not fdm.run_ic():
            raise ValueError(f"JSBSim rejected the initial conditions of {model!r}")
        fdm["propulsion/set-running"] = -1
        fdm["fcs/mixture-cmd-norm"] = 1.0
        fdm["fcs/throttle-cmd-norm"] = 0.5
        try:
            fdm["simulation/do_simple_trim"] = 1
        except RuntimeError:
            pass  # an untrimmable start still flies; the autopilot's integrators take over
        self.fdm = fdm
        self.dt = fdm.get_delta_t()
        self.state = FdmState()
        self.trim_throttle = float(fdm["fcs/throttle-cmd-norm"])
        self.trim_elevator = float(fdm["fcs/elevator-cmd-norm"]) + float(
            fdm["fcs/pitch-trim-cmd-norm"]
        )
        fdm["fcs/pitch-trim-cmd-norm"] = 0.0
        self.wind = Wind()
        self.read()

    def set_wind(self, wind: Wind) -> None:
        """Steady wind and turbulence from now on (after the trim, which is in still air, so
        the aircraft starts at its airspeed and the wind then carries it)."""
        self.wind = wind
        apply(self.fdm, wind)

    def command(self, aileron: float, elevator: float, rudder: float, throttle: float) -> None:
        """Set the normalised control inputs (-1..1, throttle 0..1)."""
        fdm = self.fdm
        fdm["fcs/aileron-cmd-norm"] = aileron
        fdm["fcs/elevator-cmd-norm"] = elevator
        fdm["fcs/rudder-cmd-norm"] = rudder
        fdm["fcs/throttle-cmd-norm"] = throttle
        self.state.throttle = throttle

    def step(self, n: int = 1) -> None:
        """Advance the dynamics by n JSBSim time steps and refresh the state."""
        run = self.fdm.run
        for _ in range(n):
            run()
        self.read()

    def read(self) -> FdmState:
        """Copy the JSBSim properties the autopilot and telemetry need into self.state."""
        fdm, s = self.fdm, self.state
        s.lat_deg = fdm["position/lat-geod-deg"]
        s.lon_deg = fdm["position/long-gc-deg"]
        s.alt_m = fdm["position/h-sl-ft"] * FT
        s.v_north = fdm["velocities/v-north-fps"] * FT
        s.v_east = fdm["velocities/v-east-fps"] * FT
        s.v_down = fdm["velocities/v-down-fps"] * FT
        s.airspeed = fdm["velocities/vc-kts"] * KT
        s.true_airspeed = fdm["velocities/vtrue-kts"] * KT
        s.roll = fdm["attitude/phi-rad"]
        s.pitch = fdm["attitude/theta-rad"]
        s.yaw = fdm["attitude/psi-rad"]
        s.p = fdm["velocities/p-rad_sec"]
        s.q = fdm["velocities/q-rad_sec"]
        s.r = fdm["velocities/r-rad_sec"]
        s.beta = fdm["aero/beta-rad"]
        s.wind_north = fdm["atmosphere/total-wind-north-fps"] * FT
        s.wind_east = fdm["atmosphere/total-wind-east-fps"] * FT
        s.wind_down = fdm["atmosphere/total-wind-down-fps"] * FT
        return s

    @property
    def sim_time(self) -> float:
        """JSBSim's own clock in seconds since the start."""
        return float(self.fdm.get_sim_time())

    @property
    def ground_speed(self) -> float:
        """Horizontal speed over ground, m/s."""
        return math.hypot(self.state.v_north, self.state.v_east)
