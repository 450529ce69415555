"""JSBSim flight model wrapper: an aircraft started in the air (trimmed at cruise) or standing on
its landing gear on the runway, stepped in fixed increments, with its state read back in SI
units. No output files, no banner, no JSBSim autopilot."""

from __future__ import annotations

import math
from dataclasses import dataclass

import jsbsim

from sim.geo import FT, KT
from sim.wind import Wind, apply

jsbsim.FGJSBBase().debug_lvl = 0

#: Height above the runway at which the cruise trim of a ground start is computed, m.
GROUND_TRIM_HEIGHT_M = 150.0
#: JSBSim seconds a ground start is left to settle on its gear (brakes on, engine idling) before
#: the run begins: the tail of a taildragger drops onto its wheel and the struts compress.
GROUND_SETTLE_S = 3.0
#: Ground speeds (m/s) over which the steady wind fades in on the wheels (see _ground_wind).
GROUND_WIND_FADE_MPS = (3.0, 15.0)
BRAKE_PROPERTIES = (
    "fcs/left-brake-cmd-norm",
    "fcs/right-brake-cmd-norm",
    "fcs/center-brake-cmd-norm",
)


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
    weight_on_wheels: bool = False  # any gear unit in contact with the ground
    wheel_height: float = 0.0  # lowest wheel above the terrain, m (0 on the ground)
    brake: float = 0.0  # commanded wheel brake 0..1


class FlightModel:
    """One JSBSim FGFDMExec: load the model, set the initial state (in the air, or on the ground
    when on_ground), step, read state.

    A ground start stands on the runway at (lat, lon) facing heading_deg. The runway is at alt_m
    MSL: for a vehicle on the ground its launch (home) altitude and the terrain are one and the
    same, so alt_m (the home altitude the autopilot uses for relative frames) is taken as the
    ground elevation and ground_alt_m is not used. It starts stopped, engine idling, brakes on;
    the cruise trim (trim_throttle, trim_elevator) is computed GROUND_TRIM_HEIGHT_M above the
    runway first, so the autopilot's inner loops have it once airborne."""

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
        on_ground: bool = False,
    ) -> None:
        fdm = jsbsim.FGFDMExec(root_dir or None)
        fdm.set_debug_level(0)
        if not fdm.load_model(model):
            raise ValueError(f"JSBSim could not load aircraft model {model!r}")
        fdm.disable_output()
        fdm.set_dt(1.0 / rate_hz)
        if on_ground:
            ground_alt_m = alt_m
            alt_m = ground_alt_m + GROUND_TRIM_HEIGHT_M
        self.ground_alt_m = ground_alt_m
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
        self._wind_scale = 1.0
        # The wheels (BOGEY contacts) publish gear/unit[i]/AGL-ft; STRUCTURE contacts do not.
        self._wheels = [
            line.split(" ")[0]
            for line in fdm.query_property_catalog("AGL-ft").splitlines()
            if line.startswith("gear/unit")
        ]
        if on_ground:
            self._start_on_ground(heading_deg)
        self.read()

    def _start_on_ground(self, heading_deg: float) -> None:
        """Re-initialise stopped on the runway with the lowest wheel touching, then let the
        gear settle with the engine idling and the brakes on."""
        fdm = self.fdm
        if not self._wheels:
            raise ValueError("an on-ground start needs a JSBSim model with landing gear")
        for name in ("u-fps", "v-fps", "w-fps", "p-rad_sec", "q-rad_sec", "r-rad_sec"):
            fdm[f"ic/{name}"] = 0.0
        fdm["ic/phi-deg"] = 0.0
        fdm["ic/theta-deg"] = 0.0
        fdm["ic/psi-true-deg"] = heading_deg
        fdm["ic/terrain-elevation-ft"] = self.ground_alt_m / FT
        probe_ft = 20.0
        fdm["ic/h-agl-ft"] = probe_ft
        if not fdm.run_ic():
            raise ValueError("JSBSim rejected the on-ground initial conditions")
        lowest = min(float(fdm[name]) for name in self._wheels)
        fdm["ic/h-agl-ft"] = probe_ft - lowest
        fdm.run_ic()
        fdm["propulsion/set-running"] = -1
        self.command(0.0, 0.0, 0.0, 0.0, brake=1.0)
        for _ in range(round(GROUND_SETTLE_S / self.dt)):
            fdm.run()

    def set_wind(self, wind: Wind) -> None:
        """Steady wind and turbulence from now on (after the trim, which is in still air, so
        the aircraft starts at its airspeed and the wind then carries it)."""
        self.wind = wind
        self._wind_scale = 1.0
        apply(self.fdm, wind)
        self._ground_wind()

    def _ground_wind(self) -> None:
        """Fade the steady wind out on the ground at walking pace. JSBSim's packaged aircraft
        (the J3Cub among them) have aerodynamics linear in sideslip, fitted for flight; a
        stopped aircraft in a crosswind sees a sideslip near 90 degrees, where they give
        rolling and yawing moments that flip it over (a 5 m/s crosswind does). On the wheels the
        wind grows from nothing at GROUND_WIND_FADE_MPS[0] of ground speed to all of it at
        GROUND_WIND_FADE_MPS[1]; in the air it is always all of it. Turbulence is unchanged."""
        s = self.state
        scale = 1.0
        if self.wind.speed_mps > 0.0 and (s.weight_on_wheels or s.wheel_height < 0.3):
            lo, hi = GROUND_WIND_FADE_MPS
            scale = min(max((self.ground_speed - lo) / (hi - lo), 0.0), 1.0)
        if scale != self._wind_scale:
            self._wind_scale = scale
            north, east = self.wind.air_velocity()
            self.fdm["atmosphere/wind-north-fps"] = scale * north / FT
            self.fdm["atmosphere/wind-east-fps"] = scale * east / FT

    def command(
        self, aileron: float, elevator: float, rudder: float, throttle: float, brake: float = 0.0
    ) -> None:
        """Set the normalised control inputs (-1..1, throttle and brake 0..1). The steerable
        wheel follows the rudder pedals (a Cub's tailwheel is chained to its rudder): JSBSim's
        positive rudder yaws the nose left and its positive steering turns right, hence the
        sign. Brakes act on every braked wheel alike and are off unless asked for."""
        fdm = self.fdm
        fdm["fcs/aileron-cmd-norm"] = aileron
        fdm["fcs/elevator-cmd-norm"] = elevator
        fdm["fcs/rudder-cmd-norm"] = rudder
        fdm["fcs/steer-cmd-norm"] = -rudder
        fdm["fcs/throttle-cmd-norm"] = throttle
        if brake != self.state.brake:
            for name in BRAKE_PROPERTIES:
                fdm[name] = brake
        self.state.throttle = throttle
        self.state.brake = brake

    def step(self, n: int = 1) -> None:
        """Advance the dynamics by n JSBSim time steps and refresh the state."""
        run = self.fdm.run
        for _ in range(n):
            run()
        self.read()
        if self.wind.speed_mps > 0.0:
            self._ground_wind()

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
        s.weight_on_wheels = bool(fdm["gear/wow"])
        # No wheels (a model without BOGEY contacts): never near the ground.
        s.wheel_height = (
            max(0.0, min(fdm[name] for name in self._wheels) * FT) if self._wheels else math.inf
        )
        return s

    @property
    def sim_time(self) -> float:
        """JSBSim's own clock in seconds since the start."""
        return float(self.fdm.get_sim_time())

    @property
    def ground_speed(self) -> float:
        """Horizontal speed over ground, m/s."""
        return math.hypot(self.state.v_north, self.state.v_east)
