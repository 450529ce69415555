"""`gcs fly --timeout` is honoured (issue #17): ten aircraft whose flight outlasts the timeout are
stopped and the flight JSON is printed within 3 s of it, measured around the whole command (the
sims' start, the connection and the shutdown included), and the exit status says the tasks were
not all done."""

from __future__ import annotations

import json
import subprocess
import sys
import time

from tests.conftest import ROOT
from tools.fleet_scenario import write_fleet_scenario

TIMEOUT_S = 8.0  # the flight itself takes about 25 s wall at 5x
BOUND_S = 3.0  # the bound past the timeout


def test_timeout_stops_ten_aircraft_and_writes_the_json(tmp_path):
    cfg = write_fleet_scenario(tmp_path, 10, 20, seed=1)
    cmd = [sys.executable, "-m", "gcs.cli", "fly", str(cfg), "--json", "--speedup", "5"]
    cmd += ["--timeout", str(TIMEOUT_S)]
    t0 = time.monotonic()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=120)
    elapsed = time.monotonic() - t0
    print(f"gcs fly --timeout {TIMEOUT_S:g}: ended after {elapsed:.2f} s wall")
    assert elapsed < TIMEOUT_S + BOUND_S, proc.stderr[-2000:]
    assert proc.returncode == 1, proc.stderr[-2000:]
    flight = json.loads(proc.stdout)  # the JSON alone on stdout
    assert len(flight["Vehicles"]) == 10
    assert len(flight["TasksCompleted"]) < 20
    assert any(e["text"].startswith("timeout after") for e in flight["Events"])
    assert "timeout after" in proc.stderr
