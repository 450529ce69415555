"""Regression against an earlier campaign (``--baseline DIR``): a run that passed there and fails
now, or a metric worse than there by more than the SPEC's ``[tolerance]`` allows.

Tolerances are keyed by metric. ``scenario_s`` and ``wall_s`` are relative (0.05: 5 % longer is
still fine), because a longer scenario takes proportionally longer; every other one is absolute, in
the metric's unit (``min_keepout_clearance_m = 5``: 5 m closer is still fine). A metric without a
tolerance is not compared; a run's pass turning into a fail always is."""

from __future__ import annotations

import json
from pathlib import Path

#: metric -> (relative?, higher is worse?)
TOLERANCES: dict[str, tuple[bool, bool]] = {
    "scenario_s": (True, True),
    "wall_s": (True, True),
    "tasks_completed": (False, False),
    "min_keepout_clearance_m": (False, False),
    "fence_breaches": (False, True),
    "energy_left_pct": (False, False),
    "max_telemetry_latency_ms": (False, True),
}


class BaselineError(ValueError):
    """A baseline folder without a readable runs.jsonl."""


def load_runs(folder: str | Path) -> list[dict]:
    """The records of DIR/runs.jsonl."""
    path = Path(folder) / "runs.jsonl"
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        raise BaselineError(f"--baseline {folder}: cannot read {path}: {exc.strerror}") from None
    try:
        return [json.loads(line) for line in lines if line.strip()]
    except json.JSONDecodeError as exc:
        raise BaselineError(f"--baseline {folder}: {path}: not JSON lines: {exc}") from None


def regressions(baseline: list[dict], records: list[dict], tolerance: dict[str, float]) -> list:
    """Every regression of ``records`` against ``baseline``, run by run (matched by id), in the
    records' order: {"id", "kind": "now_fails"|"metric", "metric", "baseline", "value",
    "tolerance", "text"}."""
    before = {r["id"]: r for r in baseline}
    out = []
    for rec in records:
        old = before.get(rec["id"])
        if old is None:
            continue
        if old.get("passed") and not rec.get("passed"):
            out.append(
                {
                    "id": rec["id"],
                    "kind": "now_fails",
                    "metric": None,
                    "baseline": True,
                    "value": False,
                    "tolerance": None,
                    "text": f"{rec['id']}: passed in the baseline, fails now: {rec['reason']}",
                }
            )
        for metric, allowed in tolerance.items():
            worse = _worse(metric, old["metrics"].get(metric), rec["metrics"].get(metric), allowed)
            if worse is not None:
                worse["text"] = f"{rec['id']}: {worse['text']}"
                out.append({"id": rec["id"], "kind": "metric", "metric": metric, **worse})
    return out


def _worse(metric: str, old, new, allowed: float) -> dict | None:
    if old is None or new is None:
        return None
    relative, higher_worse = TOLERANCES[metric]
    limit = old * (1 + allowed) if relative else old + allowed
    if not higher_worse:
        limit = old * (1 - allowed) if relative else old - allowed
    if (new > limit) if higher_worse else (new < limit):
        how = f"{allowed:.0%}" if relative else f"{allowed:g}"
        return {
            "baseline": old,
            "value": new,
            "tolerance": allowed,
            "text": f"{metric} {new:g} against {old:g} in the baseline (tolerance {how})",
        }
    return None


def write_regressions(folder: Path, found: list[dict]) -> Path:
    """DIR/regressions.json: the list, empty when nothing regressed."""
    path = folder / "regressions.json"
    path.write_text(json.dumps(found, indent=1) + "\n", encoding="utf-8")
    return path
