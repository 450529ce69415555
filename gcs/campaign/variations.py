"""From a SPEC to the list of runs: every scenario × grid point × random draw, each with its
variation values and its wall bounds.

A draw's values come from a ``random.Random`` seeded with (campaign seed, scenario index, draw
number) only, so the same SPEC gives the same variations however the runs are spread over
workers or a cluster, and in whatever order they fly."""

from __future__ import annotations

import itertools
import random
from dataclasses import dataclass

from gcs.campaign.spec import BOUND_KEYS, CampaignSpec, ScenarioSpec

DECIMALS = 4  # drawn values are rounded so runs.jsonl and JUnit names read plainly


@dataclass(frozen=True)
class Run:
    """One flight to make: what a worker needs, in plain data (it travels to Dask workers).

    ``fly_timeout_s``: the wall timeout handed to `gcs fly` (it stops and reports by itself);
    ``kill_after_s``: past this wall time the run is hung and its process group is killed."""

    id: str
    scenario_index: int
    scenario_name: str
    scenario: str
    draw: int
    seed: int
    variation: dict
    expect: dict
    fly_timeout_s: float
    kill_after_s: float


def draw_values(
    ranges: dict[str, tuple[float, float]], seed: int, scenario_index: int, draw: int
) -> tuple[dict[str, float], int]:
    """The uniform draws of one run and the seed its flight gets (`gcs fly --seed`)."""
    rng = random.Random(f"campaign:{seed}:{scenario_index}:{draw}")
    values = {k: round(rng.uniform(lo, hi), DECIMALS) for k, (lo, hi) in sorted(ranges.items())}
    return values, rng.randrange(2**31)


def grid_points(grid: dict[str, list[float]]) -> list[dict[str, float]]:
    """Every combination of the grid's values (one empty point without a grid)."""
    keys = sorted(grid)
    combos = itertools.product(*(grid[k] for k in keys))
    return [dict(zip(keys, combo, strict=True)) for combo in combos]


def plan_runs(spec: CampaignSpec) -> list[Run]:
    """Every run of the campaign, in id order."""
    runs = []
    for index, scenario in enumerate(spec.scenarios):
        draw = 0
        for point in grid_points(spec.grid):
            for _ in range(scenario.runs):
                draw += 1
                runs.append(_run(spec, index, scenario, draw, point))
    return runs


def _run(spec: CampaignSpec, index: int, scenario: ScenarioSpec, draw: int, point: dict) -> Run:
    drawn, fly_seed = draw_values(spec.variations, spec.seed, index, draw)
    variation = {"speedup": spec.speedup, **point, **drawn, "seed": fly_seed}
    bound = {k: scenario.bounds.get(k, getattr(spec, k)) for k in BOUND_KEYS}
    max_s = scenario.expect.get("max_scenario_s")
    if max_s is None:
        fly_timeout = bound["timeout_s"]
    else:  # the sim may fall behind its speed-up on a loaded machine: wall_factor
        fly_timeout = max_s / variation["speedup"] * bound["wall_factor"] + bound["wall_margin_s"]
    return Run(
        id=f"{scenario.name}-{draw:03d}",
        scenario_index=index,
        scenario_name=scenario.name,
        scenario=str(scenario.path),
        draw=draw,
        seed=spec.seed,
        variation=variation,
        expect=dict(scenario.expect),
        fly_timeout_s=round(fly_timeout, 3),
        kill_after_s=round(fly_timeout + bound["kill_grace_s"], 3),
    )


def label(variation: dict) -> str:
    """The variation as a short text (JUnit test names, progress): ``udp_loss=0.04 …``."""
    return " ".join(f"{k}={v:g}" for k, v in variation.items() if k != "seed")
