"""The campaign report (issue #16): DIR/report.html from the run records of `gcs campaign`.

The page module is imported on first use: it draws with matplotlib, which alone costs most of
a second, and a campaign command that only lists its runs should not pay for it.
"""

from __future__ import annotations

from pathlib import Path


def write_report(out_dir: Path, records: list[dict], spec_title: str = "") -> Path:
    """Write DIR/report.html for the run records; returns its path (see page.write_report)."""
    from gcs.campaign_report.page import write_report as write

    return write(Path(out_dir), records, spec_title)


def read_runs(path: Path) -> list[dict]:
    """The run records of a runs.jsonl file (see page.read_runs)."""
    from gcs.campaign_report.page import read_runs as read

    return read(Path(path))


__all__ = ["read_runs", "write_report"]
