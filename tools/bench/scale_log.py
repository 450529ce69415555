"""The scale benchmark's runs of the real command (tools/bench/scale.py): `gcs plan` as a user
starts it, timed from spawn to exit, on each row; and ``--log``: 8x16p seed 1 without a log and
with each log form, the overhead as the ratio of median walls."""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time
from pathlib import Path


def _size(n: int) -> str:
    return f"{n / 1e6:9.1f} MB" if n >= 1e6 else f"{n / 1e3:9.1f} kB"


LOG_ROUNDS = 3  # each form this many times, interleaved: one run each is VM noise, not overhead


def plan_command(
    cfg: Path, tree: Path, work: Path, timeout_s: float, log: Path | None = None
) -> tuple[float, str]:
    """One `gcs plan CFG --json` of ``tree`` (its ``python -m gcs.cli``, as the installed
    command runs it), spawn to exit: (wall s, exit status or "timeout")."""
    cmd = [sys.executable, "-P", "-m", "gcs.cli", "plan", str(cfg), "--json"]
    if log is not None:
        cmd += ["--log", str(log)]
    env = dict(os.environ, PYTHONPATH=str(tree))
    t0 = time.perf_counter()
    try:
        done = subprocess.run(
            cmd, env=env, cwd=work, capture_output=True, timeout=timeout_s, check=False
        )
        code = str(done.returncode)
    except subprocess.TimeoutExpired:
        code = "timeout"
    return time.perf_counter() - t0, code


def log_overhead(tree: Path, work: Path, timeout_s: float) -> None:
    """The real `gcs plan` on 8x16p seed 1 without a log, with .jsonl and with .jsonl.zst;
    each form ``LOG_ROUNDS`` times in turn, the median wall reported."""
    from tools.bench.scale_world import FAMILIES, write

    cfg = write(FAMILIES["8x16p"], 1, work / "log")
    print(
        "\n--log: `gcs plan` on 8x16p seed 1 (target: .jsonl.zst <= 27 MB, overhead <= 1.3x);"
        f" median of {LOG_ROUNDS} interleaved runs each"
    )
    names = (None, "run.jsonl", "run.jsonl.zst")
    walls: dict[str | None, list[float]] = {n: [] for n in names}
    codes: dict[str | None, set[str]] = {n: set() for n in names}
    for _ in range(LOG_ROUNDS):
        for name in names:
            log = work / "log" / name if name else None
            wall, code = plan_command(cfg, tree, work, timeout_s, log)
            walls[name].append(wall)
            codes[name].add(code)
    base = statistics.median(walls[None])
    for name in names:
        wall = statistics.median(walls[name])
        log = work / "log" / name if name else None
        size = _size(log.stat().st_size) if log and log.exists() else f"{'-':>12}"
        spread = f"{min(walls[name]):.2f}-{max(walls[name]):.2f}"
        print(
            f"  {name or 'no log':<15} wall {wall:6.2f} s ({spread})  x{wall / base:4.2f}"
            f"  log {size}  exit {','.join(sorted(codes[name]))}"
        )
