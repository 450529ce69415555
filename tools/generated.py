"""Writing generated files, or checking that the committed ones are what a generator writes."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path


def sync(files: dict[str, str], out: Path, check: bool, prog: str) -> int:
    """Write each ``files`` entry (path relative to ``out`` → text) that differs; with ``check``
    write nothing and return 1, naming them, if any differs."""
    stale = []
    for name, text in files.items():
        path = out / name
        if not path.exists() or path.read_text() != text:
            stale.append(name)
            if not check:
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_text(text)
    if check and stale:
        print(f"{prog}: out of date: " + ", ".join(stale), file=sys.stderr)
        return 1
    return 0


def generator_main(
    argv: list[str] | None, doc: str, render: Callable[[], dict[str, str]], out: Path, prog: str
) -> int:
    """The command line every scenario generator shares: ``[--out DIR] [--check]``."""
    ap = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=out)
    ap.add_argument("--check", action="store_true", help="exit 1 if the files are out of date")
    args = ap.parse_args(argv)
    return sync(render(), args.out, args.check, prog)
