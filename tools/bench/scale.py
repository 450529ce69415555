"""Scale benchmark (issue #15 item 5): `gcs plan` on random scenarios against OR-Tools.

The whole pipeline on scenarios of growing size, each in its own child process, against
OR-Tools given the same cost matrix.

    tools/run python -m tools.bench.scale [--quick] [--families 2x16p,8x16p] [--seeds 1,2,3]
        [--ortools-s 10] [--mem-cap-gb 8] [--timeout 300] [--tree DIR] [--ortools-tree DIR]
        [--log]

Families and their scenarios are those of tools/bench/scale_world.py. A child
(tools/bench/scale_child.py run as a script, source tree ``--tree`` first on its path, address
space capped by RLIMIT_AS) loads the cfg, runs it on a Bus and reports its walls (bus observer
timestamps), the assignment's Seconds and Cost, the matrix size and the routes asked, plus the
captured UniqueAutomationRequest, TaskPlanOptions and AssignmentCostMatrix; the parent builds the
Instance from them with its own source tree and gives OR-Tools ``--ortools-s`` seconds on it.
``--ortools-tree`` gives OR-Tools another tree's matrix instead (a second child
per row, untimed), so that a tree that prunes options is measured against the unpruned problem.
Peak RSS is the child's own plus that of the assignment's forked helper (the second chain of
walks; ``RUSAGE_CHILDREN`` in the child): a bound above the two processes' joint peak, as the
peaks need not coincide and pages they share are counted twice. The address-space cap applies
to each process. A child that fails prints its row with the reason.
``--log`` also times the real ``gcs plan`` on 8x16p seed 1 with ``--log`` .jsonl / .jsonl.zst.
Figures are printed, never asserted.
"""

from __future__ import annotations

import argparse
import os
import pickle
import resource
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from tools.bench.scale_log import log_overhead, plan_command
from tools.bench.scale_world import ALL_FAMILIES, FAMILIES, write

ROOT = Path(__file__).resolve().parents[2]
CHILD = Path(__file__).resolve().with_name("scale_child.py")  # run as a script
QUICK_FAMILIES = ("2x16p", "2x32l", "8x16p")
GROWTH_TASKS = ("2x16p", "2x32p", "2x32l", "2x72l")
GROWTH_VEHICLES = ("2x16p", "4x32m", "8x16p", "20x200m")
BIG = "20x200m"
CLI_ROUNDS = 3  # the real command's wall is this many runs' median: one run is VM noise


# -- the parent ---------------------------------------------------------------------------------
def run_child(cfg: Path, tree: Path, mem_cap_gb: float, timeout_s: float, work: Path) -> dict:
    """One child run of ``cfg``: its row (``reason`` set when it failed), ``plan_s`` (spawn to
    the end of the run, as `gcs plan` would take) and ``rss_mb`` (the child's peak)."""
    out = work / f"row_{cfg.stem}.pickle"
    cap = int(mem_cap_gb * 2**30)

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))

    env = dict(os.environ, PYTHONPATH=str(tree))
    err_path = work / f"stderr_{cfg.stem}.txt"
    t0 = time.time()
    with open(err_path, "wb") as err:
        proc = subprocess.Popen(
            [sys.executable, "-P", str(CHILD), str(cfg), str(out)],
            env=env,
            cwd=work,
            stdout=subprocess.DEVNULL,
            stderr=err,
            preexec_fn=limit,
        )
        timed_out = threading.Event()

        def kill() -> None:
            timed_out.set()
            proc.kill()

        timer = threading.Timer(timeout_s, kill)
        timer.start()
        _, status, usage = os.wait4(proc.pid, 0)
        timer.cancel()
        proc.returncode = os.waitstatus_to_exitcode(status)
    wall = time.time() - t0
    row: dict = {}
    if out.exists():
        with open(out, "rb") as fh:
            row = pickle.load(fh)
    row["rss_mb"] = usage.ru_maxrss / 1024.0
    if "maxrss_kb" in row:
        row["rss_mb"] = (row["maxrss_kb"] + row.get("helper_rss_kb", 0)) / 1024.0
    row["plan_s"] = row["done_epoch"] - t0 if "done_epoch" in row else wall
    if timed_out.is_set():
        row["reason"] = f"timeout after {timeout_s:g} s"
    elif proc.returncode != 0:
        tail = err_path.read_text(errors="replace").strip().splitlines()
        row["reason"] = f"exit {proc.returncode}: " + (tail[-1][:140] if tail else "no stderr")
    elif row.get("cost") is None and "reason" not in row:
        row["reason"] = "no assignment"
    return row


def reference(row: dict, seconds: float) -> tuple[int | None, int | None]:
    """(options, OR-Tools cost) on the Instance this source tree builds from the child's
    captured messages (None, None when the child did not get as far as the matrix)."""
    if row.get("unique") is None:
        return None, None
    from services.assignment.problem import from_messages
    from services.messages import uxtask
    from tools.bench.ortools_reference import ortools_cost
    from tools.bench.scale_child import leg_fields

    rid, region = row.pop("matrix_head")
    cols = row.pop("matrix_cols")
    try:  # this tree keeps a matrix as columns
        from services.messages.columns import StructColumns

        entries = StructColumns(uxtask.TaskOptionCost, **cols)
    except ImportError:
        names = leg_fields()
        values = zip(*(cols[name].tolist() for name in names), strict=True)
        entries = [uxtask.TaskOptionCost(**dict(zip(names, v, strict=True))) for v in values]
    matrix = uxtask.AssignmentCostMatrix(
        CorrespondingAutomationRequestID=rid, OperatingRegion=region, CostMatrix=entries
    )
    inst = from_messages(row.pop("unique"), row.pop("plans"), matrix)
    return len(inst.options), ortools_cost(inst, "MINMAX", seconds)


HEAD = (
    f"{'family':<9}{'seed':>4}{'gcs plan':>9}{'its runs':>11}{'plan s':>8}{'req→resp':>9}"
    f"{'matrix s':>9}{'search s':>9}"
    f"{'RSS MB':>8}{'options':>8}{'legs':>9}{'routes':>9}{'cost':>10}{'OR-Tools':>10}{'ratio':>8}"
)


def _f(x, fmt: str, width: int) -> str:
    return f"{'-':>{width}}" if x is None else f"{x:>{width}{fmt}}"


def format_row(key: str, seed: int, r: dict) -> str:
    ratio = r["cost"] / r["ortools"] if r.get("cost") and r.get("ortools") else None
    line = (
        f"{key:<9}{seed:>4}{_f(r.get('cli_s'), '.2f', 9)}{_f(r.get('cli_range'), '', 11)}"
        f"{_f(r.get('plan_s'), '.2f', 8)}"
        f"{_f(r.get('total_s'), '.2f', 9)}"
        f"{_f(r.get('matrix_s'), '.2f', 9)}{_f(r.get('search_s'), '.3f', 9)}"
        f"{_f(r.get('rss_mb'), '.0f', 8)}{_f(r.get('options'), 'd', 8)}"
        f"{_f(r.get('legs'), 'd', 9)}{_f(r.get('routes_asked'), 'd', 9)}"
        f"{_f(r.get('cost'), 'd', 10)}{_f(r.get('ortools'), 'd', 10)}{_f(ratio, '.4f', 8)}"
    )
    if r.get("reason"):
        line += f"  FAILED: {r['reason']}"
    return line + (f"  ({r['note']})" if r.get("note") else "")


def growth(title: str, keys: tuple[str, ...], rows: dict, families: dict) -> None:
    """Medians per family, in the order given, over the seeds whose run got as far as the cost
    matrix (walls) and those with both costs (ratio); ``planned``: seeds with an assignment."""
    print(f"\n{title} (medians over the seeds; ratio over those with an assignment)")
    print(
        f"  {'family':<9}{'vehicles':>9}{'tasks':>7}{'planned':>8}{'gcs plan':>9}{'plan s':>8}"
        f"{'matrix s':>9}"
        f"{'search s':>9}{'RSS MB':>8}{'legs':>9}{'ratio':>7}"
    )
    for key in keys:
        mine = [r for (k, _), r in rows.items() if k == key]
        if not mine:
            continue
        f = families[key]
        done = [r for r in mine if r.get("legs")]
        planned = sum(1 for r in mine if r.get("cost"))
        ratios = [r["cost"] / r["ortools"] for r in mine if r.get("cost") and r.get("ortools")]
        head = f"  {key:<9}{f.vehicles:>9}{f.tasks:>7}{f'{planned}/{len(mine)}':>8}"
        if not done:
            print(f"{head}  no seed got a cost matrix")
            continue

        def med(name: str, rs=done):
            xs = [r[name] for r in rs if r.get(name) is not None]
            return statistics.median(xs) if xs else None

        print(
            f"{head}{_f(med('cli_s'), '.2f', 9)}{_f(med('plan_s'), '.2f', 8)}"
            f"{_f(med('matrix_s'), '.2f', 9)}"
            f"{_f(med('search_s'), '.3f', 9)}{_f(med('rss_mb'), '.0f', 8)}"
            f"{_f(med('legs'), '.0f', 9)}"
            f"{_f(statistics.median(ratios) if ratios else None, '.3f', 7)}"
        )


def _command_wall(row: dict, runs: list[tuple[float, str]]) -> None:
    """The command's median wall and its spread, if every run exited 0."""
    codes = sorted({code for _, code in runs})
    if codes == ["0"]:  # the wall of a command that failed times nothing
        walls = [wall for wall, _ in runs]
        row["cli_s"] = statistics.median(walls)
        row["cli_range"] = f"{min(walls):.2f}-{max(walls):.2f}" if len(walls) > 1 else "-"
    else:
        note = f"gcs plan ended with {', '.join(codes)}"
        row["note"] = f"{note}; {row['note']}" if row.get("note") else note


def main(argv: list[str] | None = None) -> int:
    args_in = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help=f"{','.join(QUICK_FAMILIES)}, seed 1")
    ap.add_argument("--families", help=f"comma-separated, of {','.join(ALL_FAMILIES)}")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--big-seeds", default="1", help=f"seeds of {BIG} (default 1)")
    ap.add_argument("--ortools-s", type=float, help="OR-Tools seconds (10; 2 with --quick)")
    ap.add_argument("--mem-cap-gb", type=float, default=8.0)
    ap.add_argument("--timeout", type=float, default=300.0, help="wall seconds per child")
    ap.add_argument("--tree", type=Path, default=ROOT, help="source tree the children run")
    ap.add_argument(
        "--ortools-tree",
        type=Path,
        help="give OR-Tools the options and matrix this tree's pipeline makes (e.g. the tree "
        "before options were pruned), not those of --tree",
    )
    ap.add_argument("--log", action="store_true", help="also time gcs plan --log on 8x16p")
    args = ap.parse_args(args_in)
    keys = args.families.split(",") if args.families else list(FAMILIES)
    if args.quick and not args.families:
        keys = list(QUICK_FAMILIES)
    seeds = [int(s) for s in ("1" if args.quick else args.seeds).split(",")]
    big_seeds = [int(s) for s in args.big_seeds.split(",")]
    unknown = [k for k in keys if k not in ALL_FAMILIES]
    if unknown:
        ap.error(f"unknown families {unknown}; known: {', '.join(ALL_FAMILIES)}")
    if args.ortools_s is None:
        args.ortools_s = 2.0 if args.quick else 10.0
    tree = args.tree.resolve()
    print(f"scale benchmark: tree {tree}; children capped at {args.mem_cap_gb:g} GB address")
    same = (
        f"the matrix of {args.ortools_tree.resolve()}" if args.ortools_tree else "the same matrix"
    )
    print(f"space and {args.timeout:g} s wall; OR-Tools {args.ortools_s:g} s on {same};")
    print("cost is MINMAX (longest finish, ms); ratio = ours / OR-Tools. Families:")
    for k in keys:
        print(f"  {ALL_FAMILIES[k].describe()}")
    print(
        f"gcs plan: the real `gcs plan CFG --json`, spawn to exit, median of {CLI_ROUNDS} runs"
        f" ({BIG}: 1), each in its own pass over the rows, minutes apart; its runs: least-most;\n"
        "plan s: the measuring child, spawn to end of run (loading included); "
        "req→resp: AutomationRequest to AutomationResponse;\nmatrix s: UniqueAutomationRequest "
        "to AssignmentCostMatrix; search s: the assignment's Seconds; legs: TaskOptionCost "
        "entries; routes: RouteConstraints asked\n"
    )
    print(HEAD, flush=True)
    rows: dict[tuple[str, int], dict] = {}
    with tempfile.TemporaryDirectory(prefix="scale_bench_") as tmp:
        work = Path(tmp)
        cfgs: dict[tuple[str, int], Path] = {}
        runs: dict[tuple[str, int], list[tuple[float, str]]] = {}
        for key in keys:
            for seed in big_seeds if key == BIG else seeds:
                cfg = cfgs[key, seed] = write(ALL_FAMILIES[key], seed, work)
                row = rows[key, seed] = run_child(cfg, tree, args.mem_cap_gb, args.timeout, work)
                runs[key, seed] = [plan_command(cfg, tree, work, args.timeout)]
                if args.ortools_tree:  # a second child, run only for its matrix
                    ref = run_child(
                        cfg, args.ortools_tree.resolve(), args.mem_cap_gb, args.timeout, work
                    )
                    row.update(unique=ref.get("unique"), plans=ref.get("plans"))
                    row.update(
                        matrix_cols=ref.get("matrix_cols"), matrix_head=ref.get("matrix_head")
                    )
                try:
                    row["options"], row["ortools"] = reference(row, args.ortools_s)
                except Exception as exc:  # a reference that cannot run is shown, not fatal
                    why = f"OR-Tools reference: {type(exc).__name__}: {exc}"[:160]
                    row["note"] = f"{row['note']}; {why}" if row.get("note") else why
                print(f"  ({key} seed {seed} measured)", file=sys.stderr, flush=True)
        # the command's other runs come in later passes over every row, minutes apart, so that
        # one slow minute of the machine cannot set all of a row's runs
        for _ in range(CLI_ROUNDS - 1):
            for (key, seed), cfg in cfgs.items():
                if key != BIG:
                    runs[key, seed].append(plan_command(cfg, tree, work, args.timeout))
        for (key, seed), row in rows.items():
            _command_wall(row, runs[key, seed])
            print(format_row(key, seed, row), flush=True)
        growth("Growth, 2 vehicles: wall vs tasks", GROWTH_TASKS, rows, ALL_FAMILIES)
        growth("Growth: wall vs vehicles", GROWTH_VEHICLES, rows, ALL_FAMILIES)
        if args.log:
            log_overhead(tree, work, args.timeout)
    return 0


if __name__ == "__main__":
    sys.exit(main())
