"""A second chain of the local search's walks, on the machine's other core.

The iterated local search is a chain of seeded walks; a second chain from the same incumbent
with other seeds, walked at the same time on the other CPU, makes the better of two plans for
no more wall time (on the scale benchmark's 16 captured instances, 6 real-time runs each: mean
ratio to OR-Tools 0.9637 against one chain's 0.9661). Halving each chain's time instead, to
plan sooner, lost 3-4 % on 2 x 72 lines and sometimes left 2 x 32 lines 1 % over OR-Tools:
the walks there gain from every round. :class:`ForkWalker` runs the
second chain in a forked copy of the process, which shares the search's tables copy-on-write
and sends back only its best routes.

Forking is only done where it is safe and pays: on a POSIX system with a second CPU available
to this process and no other thread running (a fork copies only the calling thread, so a lock
another thread holds would stay held in the child). Otherwise :meth:`ForkWalker.start` says no
and the search walks alone, as before.
"""

from __future__ import annotations

import os
import pickle
import select
import signal
import threading
import time
from collections.abc import Callable
from typing import Protocol

_GRACE_S = 2.0  # beyond the helper's own limit before its answer is given up


class Walker(Protocol):
    """Runs one piece of work beside the caller and hands back its result."""

    def start(self, work: Callable[[], object], limit_s: float) -> bool:
        """Begin ``work`` (which should end within ``limit_s``); False if it cannot run."""
        ...

    def result(self) -> object | None:
        """The work's result, waiting for it; None if it was lost."""
        ...


def cpus_available() -> int:
    """CPUs this process may run on (its affinity mask where the OS has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def can_fork() -> bool:
    """True where a forked helper is safe and has a CPU of its own."""
    return hasattr(os, "fork") and cpus_available() >= 2 and threading.active_count() == 1


class ForkWalker:
    """Runs the work in a forked child; its pickled result comes back through a pipe."""

    def __init__(self, grace_s: float = _GRACE_S) -> None:
        self.grace_s = grace_s  # beyond the work's limit before its answer is given up
        self.pid = 0
        self._fd = -1
        self._deadline = 0.0
        self.max_rss_kb = 0  # the child's peak resident memory, once it has ended

    def start(self, work: Callable[[], object], limit_s: float) -> bool:
        if self.pid or not can_fork():
            return False
        read_fd, write_fd = os.pipe()
        try:
            pid = os.fork()
        except OSError:
            os.close(read_fd)
            os.close(write_fd)
            return False
        if pid == 0:  # the child: never returns into the caller's code
            status = 1
            try:
                signal.signal(signal.SIGINT, signal.SIG_DFL)
                os.close(read_fd)
                data = pickle.dumps(work(), protocol=pickle.HIGHEST_PROTOCOL)
                view = memoryview(data)
                while view:
                    view = view[os.write(write_fd, view) :]
                status = 0
            finally:
                os._exit(status)
        os.close(write_fd)
        self.pid, self._fd = pid, read_fd
        self._deadline = time.monotonic() + limit_s + self.grace_s
        return True

    def result(self) -> object | None:
        if not self.pid:
            return None
        chunks: list[bytes] = []
        try:
            while True:
                left = self._deadline - time.monotonic()
                if left <= 0 or not select.select([self._fd], [], [], left)[0]:
                    os.kill(self.pid, signal.SIGKILL)
                    chunks = []
                    break
                chunk = os.read(self._fd, 1 << 16)
                if not chunk:
                    break
                chunks.append(chunk)
        finally:
            os.close(self._fd)
            _, status, usage = os.wait4(self.pid, 0)
            self.max_rss_kb = usage.ru_maxrss
            self.pid, self._fd = 0, -1
        if status != 0 or not chunks:
            return None
        try:
            return pickle.loads(b"".join(chunks))
        except (pickle.UnpicklingError, EOFError, ValueError):
            return None
