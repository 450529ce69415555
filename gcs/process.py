"""How a one-shot ``gcs`` process spends its time outside the work: the garbage collector
while a plan is made, and the interpreter's teardown after it.

`gcs plan` builds hundreds of thousands of messages that all live until the response. With
the default thresholds the collector walks them some 190 times on 2 vehicles x 72 lines
(about 50 ms), and the teardown then frees every module and object one by one (about 80 ms
more) although the process is about to end. mypy makes the same two choices for the same
reason.
"""

from __future__ import annotations

import atexit
import contextlib
import gc
import os
import sys
import threading
from collections.abc import Iterator

# Young objects allowed before a collection: the messages of a request outlive it anyway.
PLANNING_THRESHOLD = (200_000, 30, 30)


@contextlib.contextmanager
def planning_collector() -> Iterator[None]:
    """Collect rarely while a plan is made; the previous thresholds afterwards."""
    before = gc.get_threshold()
    gc.set_threshold(*PLANNING_THRESHOLD)
    try:
        yield
    finally:
        gc.set_threshold(*before)


def finish(status: int) -> None:
    """End the process with ``status``: the atexit handlers run (a Rerun recording or a log
    is flushed there) and stdout/stderr are flushed, but the module teardown is skipped.
    Falls back to a normal exit while another thread is alive, so nothing is cut short."""
    if threading.active_count() > 1:
        sys.exit(status)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe or stream: nothing left to deliver
            status = status or 1
    os._exit(status)
