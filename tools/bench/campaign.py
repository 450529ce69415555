"""Campaign benchmark (issue #16 item 5): how fast `gcs campaign` gets through runs.

    tools/run python -m tools.bench.campaign [--quick] [--runs N] [--aircraft-runs N]
        [--speedups 10,20,40] [--speedup 60] [--max-s 1800] [--out DIR] [--timeout S]
        [--skip-cluster] [--only throughput|aircraft]

Part 1, throughput: one SPEC over the bundled demo (gcs/demo) and 05_AssignTasks with ``--runs``
random draws each (UDP loss and start-position jitter), flown by `gcs campaign` three ways:
``--workers 1``, ``--workers 2`` and ``--cluster local:2``. For each: runs per wall minute (wall
from starting the command to its exit, so start-up and the report page count), and the ratios
to one worker; the variations of each run are compared across the three ways (same seeds, same
draws). Part 2, aircraft per worker: ten-aircraft scenarios (the shared regression scenario and
the CI flight's tools.fleet_scenario 10 x 20, seed 1) at each speed-up of ``--speedups`` with one
worker, all tasks expected within ``--max-s`` sim seconds (which also bounds each run's wall):
whether every run completed all its tasks, and the sim/wall ratio the runs achieved (metrics
scenario_s / wall_s), so the line where a worker stops keeping up shows how many aircraft it
flies at which speed-up. Each campaign runs as a child process (`python -m gcs.cli campaign`)
under ``--timeout``; a campaign that fails prints its reason and the benchmark goes on.
Figures are printed, never asserted; on a shared machine they are noisy.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "gcs/demo/cfg_Demo.xml"
SHARED = ROOT.parent / "shared/scenarios"
ASSIGN = SHARED / "openuxas/05_AssignTasks/AssignTasks_cfg.xml"
TEN = SHARED / "regressions/ten-aircraft-twenty-points/cfg.xml"
MODES = (("1 worker", ["--workers", "1"]), ("2 workers", ["--workers", "2"]))
CLUSTER = ("cluster local:2", ["--cluster", "local:2"])
FLEET = (10, 20, 1)  # aircraft, tasks, seed of tools.fleet_scenario: the CI flight's scenario


@dataclass
class Outcome:
    """One campaign as the benchmark saw it: its records (runs.jsonl) and its wall time."""

    label: str
    wall_s: float
    records: list[dict] = field(default_factory=list)
    exit_status: int | None = None
    error: str = ""  # why there are no records (timeout, crash), with the stderr tail

    @property
    def passed(self) -> int:
        return sum(1 for r in self.records if r.get("passed"))

    @property
    def runs_per_minute(self) -> float:
        return 60.0 * len(self.records) / self.wall_s if self.wall_s > 0 else float("nan")


def spec_text(
    scenarios: list[Path], runs: int, speedup: float, seed: int, vary: bool, max_s: float = 0.0
) -> str:
    """A campaign SPEC in the TOML of issue #16: the scenarios, random draws, expectations
    (``max_s`` > 0: all tasks within that many sim seconds, which also bounds each run's wall)."""
    lines = [
        "scenarios = [" + ", ".join(json.dumps(str(s)) for s in scenarios) + "]",
        f"speedup = {speedup:g}",
        f"seed = {seed}",
        f"runs = {runs}",
    ]
    if vary:
        lines += ["", "[variations]", "udp_loss = [0.0, 0.05]", "start_jitter_m = [0, 200]"]
    lines += ["", "[expect]", "all_tasks_complete = true"]
    if max_s > 0:
        lines.append(f"max_scenario_s = {max_s:g}")
    return "\n".join(lines) + "\n"


def run_campaign(label: str, spec: Path, out: Path, mode: list[str], timeout: float) -> Outcome:
    """`gcs campaign SPEC --out OUT MODE` in a child; its stderr (the progress) goes to a file."""
    out.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "gcs.cli", "campaign", str(spec), "--out", str(out), *mode]
    log = out.parent / f"{out.name}.stderr.txt"
    start = time.monotonic()
    with open(log, "w", encoding="utf-8") as err:
        child = subprocess.Popen(
            cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=err, start_new_session=True
        )
        try:
            status = child.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(child.pid, 9)  # the campaign's own session: its workers go with it
            child.wait()
            status = None
    wall = time.monotonic() - start
    outcome = Outcome(label, wall, exit_status=status)
    runs = out / "runs.jsonl"
    if runs.is_file():
        text = runs.read_text(encoding="utf-8")
        outcome.records = [json.loads(line) for line in text.splitlines() if line.strip()]
    if status is None:
        outcome.error = f"killed after {timeout:.0f} s"
    if not outcome.records:
        tail = log.read_text(encoding="utf-8", errors="replace").strip().splitlines()[-3:]
        why = outcome.error or f"exit status {status}, no runs.jsonl"
        outcome.error = why + ("; stderr: " + " | ".join(tail) if tail else "")
    return outcome


def throughput_table(outcomes: list[Outcome]) -> list[str]:
    """Lines: runs per wall minute for each way, then the growth over one worker."""
    lines = [
        f"{'how':<16} {'runs':>5} {'passed':>6} {'wall s':>8} {'runs/min':>9} "
        f"{'run wall s (mean)':>18} {'exit':>5}"
    ]
    for o in outcomes:
        walls = [w for r in o.records if _number(w := (r.get("metrics") or {}).get("wall_s"))]
        mean = f"{statistics.fmean(walls):.1f}" if walls else "-"
        lines.append(
            f"{o.label:<16} {len(o.records):>5} {o.passed:>6} {o.wall_s:>8.1f} "
            f"{o.runs_per_minute:>9.2f} {mean:>18} {_fmt_status(o.exit_status):>5}"
        )
        if o.error:
            lines.append(f"{'':<16} {o.error}")
    base = outcomes[0] if outcomes and outcomes[0].records else None
    for o in outcomes[1:]:
        if base is not None and o.records:
            ratio = o.runs_per_minute / base.runs_per_minute
            lines.append(f"runs/min {o.label} / {base.label}: {ratio:.2f}")
    return lines


def same_variations(outcomes: list[Outcome]) -> str:
    """Whether every way drew the same variation for each run id (same seeds, same draws)."""
    drawn = [{r["id"]: r.get("variation") for r in o.records} for o in outcomes if o.records]
    if len(drawn) < 2:
        return "variations across ways: fewer than two campaigns to compare"
    same = all(d == drawn[0] for d in drawn[1:])
    return f"variations across ways: {'identical' if same else 'DIFFERENT'} ({len(drawn[0])} runs)"


def aircraft_line(speedup: float, name: str, aircraft: int, records: list[dict]) -> str:
    """One scenario at one speed-up of part 2: completion, achieved sim/wall, and
    aircraft-seconds flown per wall second."""
    head = f"{speedup:>8g} {name:<28.28} {aircraft:>3}"
    if not records:
        return f"{head} {'-':>5}  no runs"
    complete = all(_all_tasks_done(r) for r in records)
    passed = sum(1 for r in records if r.get("passed"))
    ratios = [
        m["scenario_s"] / m["wall_s"]
        for r in records
        if _number((m := r.get("metrics") or {}).get("scenario_s"))
        and _number(m.get("wall_s"))
        and m["wall_s"] > 0
    ]
    done = "yes" if complete else "NO"
    if not ratios:
        return f"{head} {done:>5}  (no scenario_s / wall_s metrics)"
    mean, low = statistics.fmean(ratios), min(ratios)
    return (
        f"{head} {done:>5} {mean:>9.1f} {low:>9.1f} {aircraft * mean:>9.0f}  "
        f"({len(records)} runs, {passed} passed, {100.0 * mean / speedup:.0f} % of the asked "
        "speed-up)"
    )


def aircraft_count(cfg: Path) -> int:
    """The scenario's aircraft (its vehicle configurations)."""
    from services.messages import cmasi
    from services.scenario import load_scenario

    return len(load_scenario(cfg).objects(cmasi.EntityConfiguration))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="few runs, two speed-ups")
    ap.add_argument("--runs", type=int, help="draws per scenario in part 1 (default 10)")
    ap.add_argument("--aircraft-runs", type=int, help="runs per speed-up in part 2 (default 2)")
    ap.add_argument("--speedups", help="part 2's speed-ups (default 10,20,40)")
    ap.add_argument("--speedup", type=float, default=60.0, help="part 1's speed-up")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--max-s", type=float, default=1800.0, help="part 2's max_scenario_s")
    ap.add_argument("--timeout", type=float, default=3600.0, help="bound on each campaign (s)")
    ap.add_argument("--out", type=Path, help="keep the results folders here (default: temp)")
    ap.add_argument("--skip-cluster", action="store_true", help="no --cluster local:2 campaign")
    ap.add_argument("--only", choices=("throughput", "aircraft"))
    args = ap.parse_args(argv)
    runs = args.runs or (2 if args.quick else 10)
    aircraft_runs = args.aircraft_runs or (1 if args.quick else 2)
    speedups = [
        float(x) for x in (args.speedups or ("20,40" if args.quick else "10,20,40")).split(",")
    ]
    with tempfile.TemporaryDirectory(prefix="bench-campaign-") as tmp:
        base = args.out or Path(tmp)
        base.mkdir(parents=True, exist_ok=True)
        if args.only != "aircraft":
            throughput(base, runs, args)
        if args.only != "throughput":
            aircraft(base, speedups, aircraft_runs, args)
        if args.out:
            print(f"results kept in {base}")
    return 0


def throughput(base: Path, runs: int, args: argparse.Namespace) -> None:
    scenarios = [DEMO, ASSIGN]
    spec = base / "throughput.toml"
    spec.write_text(spec_text(scenarios, runs, args.speedup, args.seed, vary=True))
    print(
        f"part 1: {len(scenarios)} scenarios x {runs} draws = {len(scenarios) * runs} runs at "
        f"{args.speedup:g}x, {os.cpu_count()} cores here",
        flush=True,
    )
    modes = list(MODES) + ([] if args.skip_cluster else [CLUSTER])
    outcomes = []
    for k, (label, mode) in enumerate(modes):
        outcomes.append(run_campaign(label, spec, base / f"throughput-{k}", mode, args.timeout))
        print(
            f"  {label}: {len(outcomes[-1].records)} runs in {outcomes[-1].wall_s:.1f} s",
            flush=True,
        )
    print("\n".join(throughput_table(outcomes)))
    print(same_variations(outcomes), flush=True)


def aircraft(base: Path, speedups: list[float], runs: int, args: argparse.Namespace) -> None:
    from tools.fleet_scenario import write_fleet_scenario

    generated = write_fleet_scenario(base / "fleet", FLEET[0], FLEET[1], FLEET[2])
    scenarios = [TEN, generated]
    counts = {_name(cfg): aircraft_count(cfg) for cfg in scenarios}
    print(
        f"\npart 2: {', '.join(f'{n} ({c} aircraft)' for n, c in counts.items())}; "
        f"{runs} run(s) each per speed-up, 1 worker, all tasks within {args.max_s:g} sim s"
    )
    print(
        f"{'speed-up':>8} {'scenario':<28} {'ac':>3} {'done':>5} {'sim/wall':>9} {'min':>9} "
        f"{'ac-s/s':>9}  (ac-s/s: aircraft-seconds flown per wall second)",
        flush=True,
    )
    for x in speedups:
        spec = base / f"aircraft-{x:g}.toml"
        spec.write_text(spec_text(scenarios, runs, x, args.seed, vary=False, max_s=args.max_s))
        o = run_campaign(
            f"{x:g}x", spec, base / f"aircraft-{x:g}", ["--workers", "1"], args.timeout
        )
        if o.error:
            print(f"{x:>8g} campaign failed: {o.error}", flush=True)
        for cfg in scenarios:
            name = _name(cfg)
            mine = [r for r in o.records if r.get("scenario") == str(cfg.resolve())]
            mine = mine or [r for r in o.records if r.get("scenario_name") == name]
            print(aircraft_line(x, name, counts[name], mine), flush=True)


def _name(cfg: Path) -> str:
    """How the report names a scenario: its cfg, with its folder when the cfg is a bare cfg.xml."""
    return f"{cfg.parent.name}/{cfg.name}"


def _all_tasks_done(record: dict) -> bool:
    """Its metrics say so; a run without them counts as done only if it passed."""
    m = record.get("metrics") or {}
    done, assigned = m.get("tasks_completed"), m.get("tasks_assigned")
    if _number(done) and _number(assigned):
        return assigned > 0 and done >= assigned
    return bool(record.get("passed"))


def _number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _fmt_status(status: int | None) -> str:
    return "kill" if status is None else str(status)


if __name__ == "__main__":
    sys.exit(main())
