"""Running a campaign's runs on this machine, ``workers`` at a time, with a progress line on
stderr after each one (``campaign: 7/20 done, 1 failed, ETA 1m20s``).

Each run is a `gcs fly` child process, so a pool of threads is enough: a thread only waits for
its child and judges its flight JSON."""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable, Iterable
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

from gcs.campaign.run_one import kill_all, run_one, unflown_record
from gcs.campaign.variations import Run


class Progress:
    """Counts finished runs and says so, with an ETA from the mean wall time per run so far."""

    def __init__(
        self, total: int, say: Callable[[str], None] | None = None, clock=time.monotonic
    ) -> None:
        self.total = total
        self.done = 0
        self.failed = 0
        self.clock = clock
        self.start = clock()
        self.say = say or (lambda text: print(text, file=sys.stderr, flush=True))

    def finished(self, record: dict) -> None:
        self.done += 1
        self.failed += 0 if record["passed"] else 1
        line = f"campaign: {self.done}/{self.total} done, {self.failed} failed"
        left = self.total - self.done
        if left:
            per_run = (self.clock() - self.start) / self.done
            line += f", ETA {duration_text(per_run * left)}"
        if not record["passed"]:
            line += f" ({record['id']}: {record['reason']})"
        self.say(line)


def duration_text(seconds: float) -> str:
    """1m20s, 45s, 2h03m."""
    s = round(seconds)
    if s >= 3600:
        return f"{s // 3600}h{s % 3600 // 60:02d}m"
    return f"{s // 60}m{s % 60:02d}s" if s >= 60 else f"{s}s"


def default_workers() -> int:
    return os.cpu_count() or 1


def run_local(runs: list[Run], out_dir: str, workers: int, progress: Progress) -> list[dict]:
    """Every run flown, at most ``workers`` at once; the records in the runs' order."""
    return in_order(runs, _flown(runs, out_dir, workers), progress)


def _flown(runs: list[Run], out_dir: str, workers: int) -> Iterable[dict]:
    with ThreadPoolExecutor(max_workers=max(1, workers), thread_name_prefix="run") as pool:
        futures = {pool.submit(run_one, run, out_dir): run for run in runs}
        try:
            for future in as_completed(futures):
                yield record_of(future, futures[future], out_dir)
        except BaseException:  # Ctrl-C: no flight may outlive the campaign
            for future in futures:
                future.cancel()
            kill_all()
            raise


def record_of(future, run: Run, out_dir: str) -> dict:
    """A finished future's record; one that raised (the worker failed, not the flight) is a
    failed run with that reason, so the campaign goes on."""
    try:
        return future.result()
    except Exception as exc:  # whatever failed the worker is that run's failure
        return unflown_record(run, Path(out_dir), f"worker failed: {type(exc).__name__}: {exc}")


def in_order(runs: list[Run], finished: Iterable[dict], progress: Progress) -> list[dict]:
    """Records as they finish (progress told of each), returned in the runs' id order."""
    by_id = {}
    for record in finished:
        by_id[record["id"]] = record
        progress.finished(record)
    return [by_id[run.id] for run in runs]
