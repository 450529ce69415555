"""`gcs campaign` end to end: real `gcs fly` flights of the demo (its ~20 min of scenario at 120x)
under seeded link loss and start jitter, two at a time, judged and reported. One campaign is
flown for the module and shared: a run whose expectation cannot be met fails alone and says why,
a run past its wall bound is killed and reported while the campaign finishes, the same SPEC on a
two-worker Dask LocalCluster gives the same records, and a run that passed in a baseline and
fails now is a regression."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from junitparser import Failure, JUnitXml

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "gcs" / "demo" / "cfg_Demo.xml"
SPEC = f"""\
speedup = 120
seed = 1
[variations]
udp_loss = [0.0, 0.02]
start_jitter_m = [0, 100]
[expect]
all_tasks_complete = true
no_fence_breach = true
min_keepout_clearance_m = 0
[[scenario]]
path = "{DEMO}"
name = "demo"
runs = 2
[[scenario]]
path = "{DEMO}"
name = "demo_strict"
expect = {{min_keepout_clearance_m = 100000}}   # cannot be met
[[scenario]]
path = "{DEMO}"
name = "hung"
expect = {{max_scenario_s = 1}}   # a 1 s wall bound: still starting up when it is killed
wall_margin_s = 1
kill_grace_s = 0
"""
IDS = ["demo-001", "demo-002", "demo_strict-001", "hung-001"]


def campaign(spec: Path, out: Path, *options: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "gcs.cli", "campaign", str(spec), "--out", str(out), *options],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=400,
    )


def records(out: Path) -> list[dict]:
    return [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]


@pytest.fixture(scope="module")
def flown(tmp_path_factory):
    """The SPEC flown with --workers 2: (the process, its results folder, the SPEC)."""
    folder = tmp_path_factory.mktemp("campaign")
    spec = folder / "spec.toml"
    spec.write_text(SPEC)
    out = folder / "workers"
    return campaign(spec, out, "--workers", "2"), out, spec


@pytest.mark.timeout(400)
def test_exactly_the_run_with_an_unmeetable_expectation_fails_and_says_why(flown):
    done, out, _ = flown
    assert done.returncode == 1, done.stderr
    recs = records(out)
    assert [r["id"] for r in recs] == IDS
    assert [r["id"] for r in recs if not r["passed"]] == ["demo_strict-001", "hung-001"], [
        (r["id"], r["reason"]) for r in recs
    ]
    strict = recs[2]
    (failure,) = strict["failures"]
    assert failure["expect"] == "min_keepout_clearance_m" and failure["limit"] == 100000
    assert 0 < failure["value"] == strict["metrics"]["min_keepout_clearance_m"] < 100000
    assert strict["reason"] == f"min_keepout_clearance_m: {failure['value']:g} m < 100000 m"
    for rec in recs[:3]:  # flown to the end: every metric measured, every artifact kept
        m = rec["metrics"]
        assert m["exit_status"] == 0 and m["tasks_completed"] == m["tasks_assigned"] == 4
        assert m["fence_breaches"] == 0 and 0 < m["energy_left_pct"] <= 100
        assert m["max_telemetry_latency_ms"] is not None
        for path in rec["artifacts"].values():
            assert (out / path).stat().st_size > 0, path
        flight = json.loads((out / rec["artifacts"]["flight_json"]).read_text())
        assert len(flight["Vehicles"]) == 3
        # scenario time by the vehicles' clocks, never past the station's (which leads them)
        assert m["scenario_s"] == max(v["SimTimeMs"] for v in flight["Vehicles"]) / 1000
        assert 0 < m["scenario_s"] * 1000 <= max(v["Track"][-1][0] for v in flight["Vehicles"])
    assert "campaign: 4/4 done, 2 failed" in done.stderr
    assert "campaign: 2/4 passed; failed: demo_strict-001, hung-001" in done.stderr

    xml = JUnitXml.fromfile(str(out / "junit.xml"))
    suites = {s.name: s for s in xml}
    assert {k: (s.tests, s.failures) for k, s in suites.items()} == {
        "demo": (2, 0),
        "demo_strict": (1, 1),
        "hung": (1, 1),
    }
    (case,) = list(suites["demo_strict"])
    assert case.name.startswith("demo_strict-001 speedup=120 start_jitter_m=")
    (result,) = case.result
    assert isinstance(result, Failure) and result.message == strict["reason"]
    assert all(c.is_passed for c in suites["demo"])


@pytest.mark.timeout(400)
def test_a_run_past_its_wall_bound_is_killed_and_reported(flown):
    done, out, _ = flown
    hung = records(out)[3]
    assert hung["passed"] is False
    assert hung["reason"] == f"hung: killed at its wall bound of {hung['failures'][0]['limit']:g} s"
    (failure,) = hung["failures"]
    assert failure["expect"] == "run" and failure["value"] >= failure["limit"]  # not before it
    assert hung["metrics"]["exit_status"] is None and hung["metrics"]["tasks_completed"] is None
    assert hung["artifacts"]["flight_json"] is None
    assert "(hung-001: hung: killed at its wall bound" in done.stderr


@pytest.mark.timeout(400)
def test_a_local_dask_cluster_gives_the_same_records(flown):
    _, first, spec = flown
    out = first.parent / "cluster"
    done = campaign(spec, out, "--cluster", "local:2", "--baseline", str(first))
    assert done.returncode == 1, done.stderr
    assert "on local:2" in done.stderr

    def outcome(rec: dict) -> tuple:
        kinds = [f["expect"] for f in rec["failures"]]
        return rec["id"], rec["variation"], rec["passed"], kinds

    assert [outcome(r) for r in records(out)] == [outcome(r) for r in records(first)]
    assert records(out)[3]["reason"] == records(first)[3]["reason"]
    assert json.loads((out / "regressions.json").read_text()) == []  # same outcomes
    assert f"campaign: no regression against {first}" in done.stderr


@pytest.mark.timeout(400)
def test_a_run_that_passed_in_the_baseline_and_fails_now_is_a_regression(flown):
    _, first, _ = flown
    spec = first.parent / "stricter.toml"
    # the demo scenario's first draw again, now with a clearance it cannot keep
    spec.write_text(
        SPEC.split("[[scenario]]")[0] + f'[[scenario]]\npath = "{DEMO}"\nname = "demo"\n'
        "expect = {min_keepout_clearance_m = 100000}\n"
    )
    out = first.parent / "stricter"
    done = campaign(spec, out, "--workers", "1", "--baseline", str(first))
    assert done.returncode == 1, done.stderr
    (rec,) = records(out)
    assert rec["id"] == "demo-001" and rec["variation"] == records(first)[0]["variation"]
    (found,) = json.loads((out / "regressions.json").read_text())
    assert (found["id"], found["kind"]) == ("demo-001", "now_fails")
    assert (
        "campaign: regression: demo-001: passed in the baseline, fails now: "
        "min_keepout_clearance_m:" in done.stderr
    )
