"""gcs/process.py: the quick end of a one-shot command and the planning collector."""

from __future__ import annotations

import gc
import subprocess
import sys
import textwrap

from gcs.process import PLANNING_THRESHOLD, planning_collector


def _run(body: str) -> subprocess.CompletedProcess:
    code = textwrap.dedent(
        """
        import atexit, sys, threading, time
        from gcs.process import finish

        class Noisy:  # its __del__ speaks only if the teardown frees it
            def __del__(self):
                sys.stderr.write("teardown ran\\n")

        keep = Noisy()
        atexit.register(lambda: sys.stderr.write("atexit ran\\n"))
        sys.stdout.write("partial line, unflushed")
        """
    )
    return subprocess.run(
        [sys.executable, "-c", code + textwrap.dedent(body)],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )


def test_finish_flushes_runs_atexit_and_skips_the_teardown():
    done = _run("finish(3)")
    assert done.returncode == 3
    assert done.stdout == "partial line, unflushed"
    assert "atexit ran" in done.stderr
    assert "teardown ran" not in done.stderr


def test_finish_exits_normally_while_another_thread_runs():
    done = _run(
        """
        def late():
            time.sleep(0.3)
            sys.stderr.write("thread finished\\n")

        threading.Thread(target=late).start()
        finish(0)
        """
    )
    assert done.returncode == 0
    assert "thread finished" in done.stderr
    assert "teardown ran" in done.stderr  # the normal exit, not the quick one


def test_planning_collector_restores_the_thresholds():
    before = gc.get_threshold()
    with planning_collector():
        assert gc.get_threshold() == PLANNING_THRESHOLD
    assert gc.get_threshold() == before
