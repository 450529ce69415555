"""The campaign SPEC: a small TOML file naming scenarios, their variations, expectations and
regression tolerances, read and checked before anything flies, so a typo costs one line and
exit status 2 instead of a campaign of wasted flights.

Keys (all optional but one of ``scenarios`` / ``[[scenario]]``):

    scenarios = ["a_cfg.xml", "folder/"]   # cfg files, or folders: every cfg XML in them
    [[scenario]]                           # or one table per scenario, to name it and give it
    path = "a_cfg.xml"                     #   its own runs and expectations (merged over [expect])
    name = "a_strict"
    runs = 2
    expect = {min_keepout_clearance_m = 50}
    speedup = 60            seed = 0        runs = 1 (random draws per grid point)
    timeout_s = 900         # fly's wall timeout when no max_scenario_s bounds the run
    wall_factor = 2.0       wall_margin_s = 30     kill_grace_s = 30   (gcs.campaign.variations)
                            # (these four may also be given per [[scenario]])
    [variations]  KEY = [low, high]         # drawn uniformly per run
    [grid]        KEY = [v1, v2, ...]       # every value, crossed with the other grid keys
    [expect]      all_tasks_complete, max_scenario_s, min_keepout_clearance_m, no_fence_breach,
                  min_energy_left_pct, max_telemetry_latency_ms
    [tolerance]   METRIC = allowed worsening against --baseline (gcs.campaign.baseline)

Relative paths are resolved against the SPEC's folder."""

from __future__ import annotations

import math
import tomllib
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

from gcs.campaign.baseline import TOLERANCES

#: variation key -> (least, greatest) value allowed
VARIATION_BOUNDS: dict[str, tuple[float, float]] = {
    "udp_loss": (0.0, 1.0),
    "udp_delay_ms": (0.0, math.inf),
    "start_jitter_m": (0.0, math.inf),
    "wind_from_deg": (0.0, 360.0),
    "wind_speed_mps": (0.0, math.inf),
    "speedup": (0.01, math.inf),
}
#: expectation -> its kind: a bool switch or a number with its least allowed value
EXPECTATIONS: dict[str, type] = {
    "all_tasks_complete": bool,
    "no_fence_breach": bool,
    "max_scenario_s": float,
    "min_keepout_clearance_m": float,
    "min_energy_left_pct": float,
    "max_telemetry_latency_ms": float,
}
TOP_KEYS = {
    "scenarios",
    "scenario",
    "speedup",
    "seed",
    "runs",
    "timeout_s",
    "wall_factor",
    "wall_margin_s",
    "kill_grace_s",
    "variations",
    "grid",
    "expect",
    "tolerance",
}
BOUND_KEYS = ("timeout_s", "wall_factor", "wall_margin_s", "kill_grace_s")
SCENARIO_KEYS = {"path", "name", "runs", "expect", *BOUND_KEYS}


class SpecError(ValueError):
    """A bad SPEC: one line naming the file and the key."""


@dataclass(frozen=True)
class ScenarioSpec:
    """One scenario of the campaign: its file, its name in run ids, its draws and expectations."""

    name: str
    path: Path
    runs: int
    expect: dict
    bounds: dict = field(default_factory=dict)  # its own timeout_s, wall_margin_s… if given


@dataclass(frozen=True)
class CampaignSpec:
    path: Path
    scenarios: list[ScenarioSpec]
    speedup: float = 60.0
    seed: int = 0
    timeout_s: float = 900.0
    wall_factor: float = 2.0
    wall_margin_s: float = 30.0
    kill_grace_s: float = 30.0
    variations: dict[str, tuple[float, float]] = field(default_factory=dict)
    grid: dict[str, list[float]] = field(default_factory=dict)
    tolerance: dict[str, float] = field(default_factory=dict)


def load_spec(path: str | Path) -> CampaignSpec:
    """Read and check a SPEC; any problem raises SpecError naming SPEC and the key."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise SpecError(f"SPEC {path}: no such file") from None
    except OSError as exc:
        raise SpecError(f"SPEC {path}: cannot read: {exc.strerror or exc}") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise SpecError(f"SPEC {path}: not TOML: {exc}") from None
    return _Reader(path).spec(data)


class _Reader:
    def __init__(self, path: Path) -> None:
        self.path = path
        self.folder = path.resolve().parent

    def fail(self, key: str, problem: str) -> SpecError:
        return SpecError(f"SPEC {self.path}: {key}: {problem}")

    def spec(self, data: dict) -> CampaignSpec:
        self.unknown(data, TOP_KEYS, "")
        runs = self.integer(data, "runs", 1, least=1)
        expect = self.expect(data.get("expect", {}), "[expect]")
        scenarios = self.scenarios(data, runs, expect)
        variations = self.variations(data.get("variations", {}))
        grid = self.grid(data.get("grid", {}))
        both = sorted(set(variations) & set(grid))
        if both:
            raise self.fail(f"[grid] {both[0]}", "also in [variations]: give it in one of them")
        return CampaignSpec(
            path=self.path,
            scenarios=scenarios,
            speedup=self.number(data, "speedup", 60.0, least=None),
            seed=self.integer(data, "seed", 0, least=0),
            **{k: self.bound(data, k, k) for k in BOUND_KEYS if k in data},
            variations=variations,
            grid=grid,
            tolerance=self.tolerance(data.get("tolerance", {})),
        )

    def unknown(self, table: dict, known: set[str], where: str) -> None:
        for key in table:
            if key not in known:
                raise self.fail(f"{where}{key}", f"unknown key (known: {', '.join(sorted(known))})")

    def table(self, value, key: str) -> dict:
        if not isinstance(value, dict):
            raise self.fail(key, "must be a table")
        return value

    def number(
        self, data: dict, key: str, default: float, least: float | None, where: str | None = None
    ) -> float:
        """A number >= least (None: > 0)."""
        value = data.get(key, default)
        if isinstance(value, bool) or not isinstance(value, int | float) or math.isnan(value):
            raise self.fail(where or key, f"{value!r} is not a number")
        if least is None and not value > 0:
            raise self.fail(where or key, f"{value:g} must be > 0")
        if least is not None and not value >= least:
            raise self.fail(where or key, f"{value:g} must be >= {least:g}")
        return float(value)

    def bound(self, data: dict, key: str, where: str) -> float:
        least = {"timeout_s": None, "wall_factor": 1.0}.get(key, 0.0)
        return self.number(data, key, 0.0, least, where)

    def integer(self, data: dict, key: str, default: int, least: int, where: str = "") -> int:
        value = data.get(key, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(f"{where}{key}", f"{value!r} is not a whole number")
        if value < least:
            raise self.fail(f"{where}{key}", f"{value} must be >= {least}")
        return value

    def scenarios(self, data: dict, runs: int, expect: dict) -> list[ScenarioSpec]:
        given = data.get("scenarios", [])
        if not isinstance(given, list) or not all(isinstance(s, str) for s in given):
            raise self.fail("scenarios", "must be a list of file or folder paths")
        tables = data.get("scenario", [])
        if not isinstance(tables, list):
            raise self.fail("scenario", "must be an array of tables ([[scenario]])")
        out = [
            ScenarioSpec(p.stem, p, runs, dict(expect))
            for k, text in enumerate(given)
            for p in self.cfg_files(text, f"scenarios[{k}]")
        ]
        for k, t in enumerate(tables):
            where = f"[[scenario]] {k + 1} "
            t = self.table(t, where.strip())
            self.unknown(t, SCENARIO_KEYS, where)
            if not isinstance(t.get("path"), str):
                raise self.fail(f"{where}path", "missing (the scenario's cfg file)")
            (p,) = self.cfg_files(t["path"], f"{where}path", folder_ok=False)
            name = t.get("name", p.stem)
            if not isinstance(name, str) or not name or any(c in name for c in "/\\ "):
                raise self.fail(f"{where}name", f"{name!r} is not a name (no spaces or slashes)")
            own = self.expect(self.table(t.get("expect", {}), f"{where}expect"), f"{where}expect.")
            n = self.integer(t, "runs", runs, 1, where)
            bounds = {k: self.bound(t, k, f"{where}{k}") for k in BOUND_KEYS if k in t}
            out.append(ScenarioSpec(name, p, n, {**expect, **own}, bounds))
        if not out:
            raise self.fail("scenarios", "no scenario given")
        seen: set[str] = set()
        for s in out:
            if s.name in seen:
                raise self.fail(
                    "scenarios", f"two scenarios named {s.name!r}: name one in a [[scenario]] table"
                )
            seen.add(s.name)
        return out

    def cfg_files(self, text: str, key: str, folder_ok: bool = True) -> list[Path]:
        p = (self.folder / text).resolve()
        if p.is_dir() and folder_ok:
            found = sorted(f for f in p.glob("*.xml") if _is_cfg(f))
            if not found:
                raise self.fail(key, f"{text}: no cfg XML (<UxAS> root) in that folder")
            return found
        if not p.is_file():
            raise self.fail(key, f"{text}: no such scenario file ({p})")
        return [p]

    def expect(self, table: dict, where: str) -> dict:
        table = self.table(table, where.rstrip("."))
        prefix = where if where.endswith(".") else f"{where} "
        self.unknown(table, set(EXPECTATIONS), prefix)
        out: dict = {}
        for key, value in table.items():
            if EXPECTATIONS[key] is bool:
                if not isinstance(value, bool):
                    raise self.fail(f"{prefix}{key}", f"{value!r} is not true or false")
                out[key] = value
            else:
                least = -math.inf if key == "min_keepout_clearance_m" else 0.0
                out[key] = self.number(table, key, 0.0, least, f"{prefix}{key}")
        return out

    def variations(self, table) -> dict[str, tuple[float, float]]:
        table = self.table(table, "[variations]")
        self.unknown(table, set(VARIATION_BOUNDS), "[variations] ")
        out = {}
        for key, value in table.items():
            where = f"[variations] {key}"
            if not (isinstance(value, list) and len(value) == 2):
                raise self.fail(where, f"{value!r} is not [low, high]")
            lo, hi = (self.bounded(key, v, where) for v in value)
            if lo > hi:
                raise self.fail(where, f"[{lo:g}, {hi:g}]: low is above high")
            out[key] = (lo, hi)
        return out

    def grid(self, table) -> dict[str, list[float]]:
        table = self.table(table, "[grid]")
        self.unknown(table, set(VARIATION_BOUNDS), "[grid] ")
        out = {}
        for key, value in table.items():
            where = f"[grid] {key}"
            if not isinstance(value, list) or not value:
                raise self.fail(where, f"{value!r} is not a list of values")
            out[key] = [self.bounded(key, v, where) for v in value]
        return out

    def bounded(self, key: str, value, where: str) -> float:
        lo, hi = VARIATION_BOUNDS[key]
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(where, f"{value!r} is not a number")
        if not lo <= value <= hi:
            raise self.fail(where, f"{value} is outside {lo:g}..{hi:g}")
        return float(value)

    def tolerance(self, table) -> dict[str, float]:
        table = self.table(table, "[tolerance]")
        self.unknown(table, set(TOLERANCES), "[tolerance] ")
        return {k: self.number(table, k, 0.0, 0.0, f"[tolerance] {k}") for k in table}


def _is_cfg(path: Path) -> bool:
    """An OpenUxAS cfg file: its root element is <UxAS>."""
    try:
        with open(path, "rb") as f:
            for _, elem in ET.iterparse(f, events=("start",)):
                return elem.tag == "UxAS"
    except (ET.ParseError, OSError):
        return False
    return False
