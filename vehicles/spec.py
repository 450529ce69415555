"""Vehicle definitions: what a simulated (or real) aircraft is, loaded from TOML or built from plain
scenario values. Stdlib only, so that sim/, gcs/ and tools/ can all share it."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, fields, replace
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
MODELS_DIR = PACKAGE_DIR / "models"

#: MAVLink system ids a vehicle may use (255 and 245..254 are customary for ground stations).
SYSID_MIN, SYSID_MAX = 1, 250

#: Steady wind above this is refused: the default airframe cruises at 22 m/s, and a wind near
#: its airspeed leaves it standing over the ground or blown backwards.
MAX_WIND_MPS = 30.0
#: Turbulence levels (MIL-F-8785C's names; sim.wind maps them onto JSBSim's milspec model).
TURBULENCE_LEVELS = ("none", "light", "moderate", "severe")
#: The autopilots a simulated aircraft can behave as (sim.dialects has one module each).
AUTOPILOTS = ("ardupilot", "px4")


class VehicleError(ValueError):
    """A vehicle definition that cannot be used; the message names the file and the problem."""


@dataclass(frozen=True)
class InitialState:
    """Where and how the aircraft starts: in the air, flying straight and level."""

    lat_deg: float
    lon_deg: float
    alt_m: float  # metres above mean sea level (home is on the ground under it: ground_alt_m)
    heading_deg: float = 0.0
    airspeed_mps: float | None = None  # None: the vehicle's cruise speed
    ground_alt_m: float = 0.0  # terrain elevation under the launch point (MSL)
    energy_pct: float = 100.0  # fuel at the start, percent of the full tanks (sim.energy)


@dataclass(frozen=True)
class VehicleSpec:
    """Performance, sensor, model and MAVLink identity of one aircraft."""

    id: int
    label: str = ""
    sysid: int = 0  # 0: derived from id by sysid_for()
    port: int = 0  # local UDP port of the vehicle; 0 = any free port
    jsbsim_model: str = "J3Cub"
    jsbsim_root: str = ""  # folder holding aircraft/, engine/, systems/; "" = JSBSim's own
    cruise_speed_mps: float = 22.0
    min_speed_mps: float = 19.0
    max_speed_mps: float = 35.0
    max_bank_deg: float = 20.0
    max_climb_mps: float = 3.0
    camera_hfov_deg: float = 45.0
    camera_vfov_deg: float = 34.0
    gimbal_min_elevation_deg: float = -130.0
    gimbal_max_elevation_deg: float = 40.0
    gimbal_min_azimuth_deg: float = -180.0
    gimbal_max_azimuth_deg: float = 180.0
    battery_capacity_wh: float = 200.0
    energy_rate_pct_per_s: float = 3.0e-4 * 100.0  # UxAS EnergyRate is a fraction per second
    wind_from_deg: float = 0.0  # steady wind: where it comes FROM, degrees true (270 = westerly)
    wind_speed_mps: float = 0.0
    turbulence: str = "none"  # one of TURBULENCE_LEVELS
    autopilot: str = "ardupilot"  # one of AUTOPILOTS: whose MAVLink conventions the sim keeps
    on_ground: bool = False  # True: starts stopped on the runway at [initial], disarmed
    low_energy_pct: float = 20.0  # energy left (percent) at which the low-energy failsafe acts
    initial: InitialState | None = None

    @property
    def mavlink_sysid(self) -> int:
        """The MAVLink system id this vehicle uses."""
        return self.sysid if self.sysid else sysid_for(self.id)


def wind_problems(from_deg: float, speed_mps: float, turbulence: str = "none") -> list[str]:
    """What is wrong with these wind values (empty if nothing)."""
    out = []
    if not (math.isfinite(from_deg) and 0.0 <= from_deg <= 360.0):
        out.append(f"wind direction {from_deg:g} outside 0..360 degrees")
    if not (math.isfinite(speed_mps) and 0.0 <= speed_mps <= MAX_WIND_MPS):
        out.append(f"wind speed {speed_mps:g} outside 0..{MAX_WIND_MPS:g} m/s")
    if turbulence not in TURBULENCE_LEVELS:
        out.append(f"turbulence {turbulence!r} is not one of {', '.join(TURBULENCE_LEVELS)}")
    return out


def parse_wind(text: str) -> tuple[float, float]:
    """FROM_DEG/SPEED_MPS (e.g. "270/10": from the west at 10 m/s) -> (from_deg in [0, 360),
    speed_mps); VehicleError with a one-line message if malformed or out of range."""
    head, sep, tail = text.partition("/")
    try:
        if not sep:
            raise ValueError
        from_deg, speed = float(head), float(tail)
    except ValueError:
        raise VehicleError(
            f"{text!r}: expected FROM_DEG/SPEED_MPS, e.g. 270/10 (from the west at 10 m/s)"
        ) from None
    bad = wind_problems(from_deg, speed)
    if bad:
        raise VehicleError(f"{text!r}: " + "; ".join(bad))
    return from_deg % 360.0, speed


def with_wind(spec: VehicleSpec, wind: tuple[float, float] | None) -> VehicleSpec:
    """The spec with its steady wind replaced by (from_deg, speed_mps); None keeps its own."""
    if wind is None:
        return spec
    return replace(spec, wind_from_deg=float(wind[0]), wind_speed_mps=float(wind[1]))


def sysid_for(vehicle_id: int) -> int:
    """Map a scenario vehicle ID to a MAVLink sysid: the ID itself where it fits in 1..250, else
    1 + (ID - 1) mod 250 (so 251 -> 1, 400 -> 150); callers must reject collisions."""
    if SYSID_MIN <= vehicle_id <= SYSID_MAX:
        return vehicle_id
    return SYSID_MIN + (vehicle_id - 1) % SYSID_MAX


def sysid_map(vehicle_ids: Iterable[int]) -> dict[int, int]:
    """The MAVLink sysid of every vehicle of one scenario, all distinct: an ID in 1..250 keeps
    itself; any other gets sysid_for(ID), or where that is taken the next free sysid after it
    (250 wraps to 1), taking the IDs in ascending order. So 1000 -> 250 and 2000 -> 1 (when
    1 is free). The sims and the gcs both use this, so they agree without being told."""
    ids = sorted(set(vehicle_ids))
    taken = {i for i in ids if SYSID_MIN <= i <= SYSID_MAX}
    out = {i: i for i in taken}
    if len(ids) > SYSID_MAX:
        raise ValueError(f"{len(ids)} vehicles: MAVLink has only {SYSID_MAX} vehicle sysids")
    for vid in ids:
        if vid in out:
            continue
        sysid = sysid_for(vid)
        while sysid in taken:
            sysid = SYSID_MIN + sysid % SYSID_MAX
        taken.add(sysid)
        out[vid] = sysid
    return out


_SPEC_FIELDS = {f.name for f in fields(VehicleSpec)} - {"initial"}
_INITIAL_FIELDS = {f.name for f in fields(InitialState)}


def _check(spec: VehicleSpec, where: str) -> VehicleSpec:
    problems = []
    if spec.sysid and not SYSID_MIN <= spec.sysid <= SYSID_MAX:
        problems.append(f"sysid {spec.sysid} outside {SYSID_MIN}..{SYSID_MAX}")
    if not 0 <= spec.port <= 65535:
        problems.append(f"port {spec.port} outside 0..65535")
    if not 0 < spec.min_speed_mps <= spec.cruise_speed_mps <= spec.max_speed_mps:
        problems.append(
            "speeds must satisfy 0 < min_speed_mps <= cruise_speed_mps <= max_speed_mps"
        )
    if not 0 < spec.max_bank_deg < 80:
        problems.append(f"max_bank_deg {spec.max_bank_deg} outside (0, 80)")
    problems.extend(wind_problems(spec.wind_from_deg, spec.wind_speed_mps, spec.turbulence))
    if spec.autopilot not in AUTOPILOTS:
        problems.append(f"autopilot {spec.autopilot!r} is not one of {', '.join(AUTOPILOTS)}")
    if not (math.isfinite(spec.low_energy_pct) and 0.0 <= spec.low_energy_pct < 100.0):
        problems.append(f"low_energy_pct {spec.low_energy_pct:g} outside 0..100")
    if spec.initial is not None:
        i = spec.initial
        if not (-90 <= i.lat_deg <= 90 and -180 <= i.lon_deg <= 180):
            problems.append(f"initial position {i.lat_deg}, {i.lon_deg} is not a lat/lon")
        if not (math.isfinite(i.energy_pct) and 0.0 < i.energy_pct <= 100.0):
            problems.append(f"initial energy_pct {i.energy_pct:g} outside (0, 100]")
    if problems:
        raise VehicleError(f"{where}: " + "; ".join(problems))
    return spec


def from_mapping(data: dict, where: str = "vehicle") -> VehicleSpec:
    """Build a spec from a TOML-shaped dict: spec keys plus an optional [initial] table."""
    unknown = set(data) - _SPEC_FIELDS - {"initial"}
    if unknown:
        raise VehicleError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}")
    if "id" not in data:
        raise VehicleError(f"{where}: missing key 'id'")
    values = {k: v for k, v in data.items() if k != "initial"}
    initial = None
    if "initial" in data:
        raw = data["initial"]
        if not isinstance(raw, dict):
            raise VehicleError(f"{where}: [initial] must be a table")
        bad = set(raw) - _INITIAL_FIELDS
        if bad:
            raise VehicleError(f"{where}: unknown key(s) in [initial]: {', '.join(sorted(bad))}")
        try:
            initial = InitialState(**{k: float(v) for k, v in raw.items()})
        except (TypeError, ValueError) as exc:
            raise VehicleError(f"{where}: bad [initial] table ({exc})") from None
    try:
        spec = VehicleSpec(**values, initial=initial)
        spec = _coerce(spec)
    except (TypeError, ValueError) as exc:
        raise VehicleError(f"{where}: {exc}") from None
    return _check(spec, where)


def _coerce(spec: VehicleSpec) -> VehicleSpec:
    """Give every field its declared type (TOML integers where floats are meant, and so on)."""
    changes: dict[str, object] = {}
    for f in fields(VehicleSpec):
        value = getattr(spec, f.name)
        if f.name == "initial":
            continue
        kind = (
            {"int": int, "str": str, "float": float, "bool": bool}[f.type]
            if f.type in ("int", "str", "float", "bool")
            else None
        )
        if kind is None:
            continue
        if kind is int and (isinstance(value, bool) or not isinstance(value, int)):
            raise ValueError(f"{f.name} must be an integer, not {value!r}")
        if kind is float and (isinstance(value, bool) or not isinstance(value, int | float)):
            raise ValueError(f"{f.name} must be a number, not {value!r}")
        if kind is bool and not isinstance(value, bool):
            raise ValueError(f"{f.name} must be true or false, not {value!r}")
        if kind is str and not isinstance(value, str):
            raise ValueError(f"{f.name} must be a string, not {value!r}")
        changes[f.name] = kind(value)
    return replace(spec, **changes)


def load(path: str | Path) -> VehicleSpec:
    """Read one vehicle definition TOML file."""
    import tomllib  # here: every gcs command imports this module, few read a vehicle file

    p = Path(path)
    try:
        with p.open("rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise VehicleError(f"{p}: no such file") from None
    except OSError as exc:
        raise VehicleError(f"{p}: cannot read ({exc.strerror})") from None
    except tomllib.TOMLDecodeError as exc:
        raise VehicleError(f"{p}: malformed TOML ({exc})") from None
    return from_mapping(data, str(p))


def default_spec(vehicle_id: int = 1) -> VehicleSpec:
    """The bundled default small UAV (vehicles/default.toml) with the given id."""
    return replace(load(PACKAGE_DIR / "default.toml"), id=vehicle_id, label=f"UAV{vehicle_id}")


def to_toml(spec: VehicleSpec) -> str:
    """Write a spec back as TOML text that load() reads into an equal spec (for subprocesses)."""
    lines = []
    for f in fields(VehicleSpec):
        if f.name == "initial":
            continue
        lines.append(f"{f.name} = {_toml_value(getattr(spec, f.name))}")
    if spec.initial is not None:
        lines.append("")
        lines.append("[initial]")
        for f in fields(InitialState):
            value = getattr(spec.initial, f.name)
            if value is not None:
                lines.append(f"{f.name} = {_toml_value(value)}")
    return "\n".join(lines) + "\n"


def _toml_value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, float):
        return repr(value)
    return str(value)


def from_scenario_values(
    id: int,
    lat_deg: float,
    lon_deg: float,
    alt_m: float,
    *,
    label: str = "",
    heading_deg: float = 0.0,
    airspeed_mps: float | None = None,
    nominal_speed_mps: float | None = None,
    min_speed_mps: float | None = None,
    max_speed_mps: float | None = None,
    max_bank_deg: float | None = None,
    camera_hfov_deg: float | None = None,
    energy_rate: float | None = None,
    port: int = 0,
    base: VehicleSpec | None = None,
) -> VehicleSpec:
    """Map a scenario vehicle (AirVehicleConfiguration + AirVehicleState as plain numbers) to a
    simulated aircraft: the default airframe carrying the scenario's envelope and start state.
    alt_m is MSL; the scenario's nominal speed becomes the cruise speed; speeds below the
    airframe's min_speed_mps are raised to it."""
    spec = base if base is not None else default_spec(id)
    # The airframe's own minimum is a floor: below it the model cannot hold altitude.
    floor = spec.min_speed_mps
    cruise = max(nominal_speed_mps or airspeed_mps or spec.cruise_speed_mps, floor)
    lo = max(min_speed_mps, floor) if min_speed_mps else floor
    hi = max_speed_mps if max_speed_mps else max(spec.max_speed_mps, cruise)
    values: dict[str, object] = dict(
        id=int(id),
        label=label or f"UAV{id}",
        sysid=0,
        port=int(port),
        cruise_speed_mps=float(cruise),
        min_speed_mps=float(min(lo, cruise)),
        max_speed_mps=float(max(hi, cruise)),
        initial=InitialState(
            lat_deg=float(lat_deg),
            lon_deg=float(lon_deg),
            alt_m=float(alt_m),
            heading_deg=float(heading_deg),
            airspeed_mps=float(airspeed_mps) if airspeed_mps else None,
        ),
    )
    if max_bank_deg:
        values["max_bank_deg"] = float(max_bank_deg)
    if camera_hfov_deg:
        values["camera_hfov_deg"] = float(camera_hfov_deg)
    if energy_rate is not None:
        values["energy_rate_pct_per_s"] = float(energy_rate) * 100.0
    return _check(replace(spec, **values), f"vehicle {id}")
