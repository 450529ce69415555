"""`gcs campaign SPEC --out DIR [--workers N] [--cluster ADDRESS|local:N] [--baseline DIR]`:
plan the runs, fly them, write DIR/runs.jsonl, DIR/junit.xml and DIR/report.html, compare with a
baseline. Exit status 0 when every run passed (and nothing regressed), 1 when some run failed
or regressed, 2 on bad input (SPEC, scenario, --cluster, --baseline)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def add_parser(sub) -> None:
    """The `campaign` subcommand on gcs's subparsers (its handler imports this module's deps
    only when it runs: `gcs plan` never loads Dask)."""
    c = sub.add_parser(
        "campaign",
        help="SITL regression: scenarios × variations flown in parallel, judged, reported",
    )
    c.add_argument("spec", metavar="SPEC", help="campaign TOML (see README: SITL regression)")
    c.add_argument("--out", metavar="DIR", required=True, help="results folder (created)")
    where = c.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="flights at once on this machine (default: the number of cores)",
    )
    where.add_argument(
        "--cluster",
        metavar="ADDRESS",
        help="fly on a Dask cluster: tcp://HOST:PORT of its scheduler, or local:N to start N "
        "local workers for the campaign (needs the cluster extra)",
    )
    c.add_argument(
        "--baseline",
        metavar="DIR",
        help="an earlier campaign's results: a run that passed there and fails now, or a metric "
        "worse past the SPEC's [tolerance], is a regression (exit status 1)",
    )
    c.set_defaults(func=run_campaign)


def run_campaign(args: argparse.Namespace) -> int:
    """The whole campaign; bad input raises a ValueError (gcs.cli: one line, exit status 2)."""
    from gcs.campaign.baseline import load_runs
    from gcs.campaign.spec import load_spec
    from gcs.campaign.variations import plan_runs

    spec = load_spec(args.spec)
    check_scenarios(spec)
    baseline = load_runs(args.baseline) if args.baseline else None
    out = _checked_options(args)
    runs = plan_runs(spec)
    records = fly(runs, out, args)
    write_results(out, records, spec)
    failed = [r["id"] for r in records if not r["passed"]]
    say(
        f"{len(records) - len(failed)}/{len(records)} passed"
        + (f"; failed: {', '.join(failed)}" if failed else "")
        + f"; results in {out}"
    )
    regressed = compare(out, baseline, records, spec, args.baseline) if baseline is not None else []
    return 1 if failed or regressed else 0


def say(text: str) -> None:
    print(f"campaign: {text}", file=sys.stderr, flush=True)


def _checked_options(args: argparse.Namespace) -> Path:
    """--workers and --cluster checked, --out created: before anything flies."""
    from gcs.campaign.spec import SpecError

    if args.workers is not None and args.workers < 1:
        raise SpecError(f"--workers {args.workers} must be >= 1")
    if args.cluster:
        from gcs.campaign.cluster import parse_address

        parse_address(args.cluster)
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise SpecError(f"--out {out}: cannot create: {exc.strerror or exc}") from None
    return out


def fly(runs: list, out: Path, args: argparse.Namespace) -> list[dict]:
    """Every run flown where the options say, with progress on stderr; records in id order."""
    from gcs.campaign.runner import Progress, default_workers, run_local

    progress = Progress(len(runs))
    workers = args.workers or default_workers()
    say(f"{len(runs)} runs on {args.cluster or f'{workers} local workers'}")
    if args.cluster:
        from gcs.campaign.cluster import run_cluster

        return run_cluster(runs, str(out.resolve()), args.cluster, progress)
    return run_local(runs, str(out.resolve()), workers, progress)


def compare(out: Path, baseline: list[dict], records: list[dict], spec, where: str) -> list:
    """Regressions against the baseline: on stderr, and DIR/regressions.json."""
    from gcs.campaign.baseline import regressions, write_regressions

    found = regressions(baseline, records, spec.tolerance)
    write_regressions(out, found)
    for r in found:
        say(f"regression: {r['text']}")
    if not found:
        say(f"no regression against {where}")
    return found


def check_scenarios(spec) -> None:
    """Every scenario of a CampaignSpec loads (else one line, exit 2) before anything flies."""
    from gcs.campaign.expect import scenario_of
    from gcs.campaign.spec import SpecError
    from services.scenario import ScenarioError

    for s in spec.scenarios:
        try:
            scenario_of(str(s.path))
        except ScenarioError as exc:
            raise SpecError(f"SPEC {spec.path}: scenario {s.name}: {exc}") from None


def write_results(out: Path, records: list[dict], spec) -> None:
    """DIR/runs.jsonl, DIR/junit.xml and DIR/report.html (gcs.campaign_report, when present)."""
    from gcs.campaign.junit import write_junit

    with open(out / "runs.jsonl", "w", encoding="utf-8") as f:
        for rec in records:
            f.write(json.dumps(rec) + "\n")
    write_junit(out / "junit.xml", records)
    try:
        from gcs.campaign_report import write_report
    except ModuleNotFoundError as exc:
        if exc.name != "gcs.campaign_report":
            raise
        return
    write_report(out, records, spec.path.name)
