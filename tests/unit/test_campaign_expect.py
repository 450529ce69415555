"""Judging campaign runs: metrics and failures from a hand-made flight JSON over the demo's zones
(gcs.campaign.expect), the records of crashed runs (run_one), regressions against a baseline,
the JUnit XML read back by a JUnit parser, and the progress line."""

from __future__ import annotations

from concurrent.futures import Future
from pathlib import Path

import pytest
from junitparser import Failure, JUnitXml

from gcs.campaign.baseline import regressions
from gcs.campaign.expect import judge, measure, scenario_of
from gcs.campaign.junit import write_junit
from gcs.campaign.run_one import run_one
from gcs.campaign.runner import Progress, duration_text, record_of
from gcs.campaign.variations import Run
from gcs.plan_outputs import World
from services.messages import cmasi

DEMO = Path(__file__).resolve().parents[2] / "gcs" / "demo" / "cfg_Demo.xml"


@pytest.fixture(scope="module")
def demo():
    return scenario_of(str(DEMO))


def _point(demo, t_ms: int, north: float, east: float) -> list:
    lat, lon = demo.context.frame.to_latlon(north, east)
    return [t_ms, lat, lon, 200.0]


def _tower(demo) -> tuple[float, float, float]:
    """The demo's circular keep-out zone 102: (north, east, radius) of its centre."""
    zone = World.of(demo).keep_out[102]
    c = zone.Boundary
    assert isinstance(c, cmasi.Circle)
    north, east = demo.context.frame.to_ne(c.CenterPoint.Latitude, c.CenterPoint.Longitude)
    return north, east, c.Radius


def _flight(demo) -> dict:
    """Vehicle 1 well inside the keep-in, vehicle 2 through the centre of the radio-tower
    keep-out, vehicle 3 out of the keep-in (north of it) and back."""
    north, east, _ = _tower(demo)
    return {
        "TaskAssignmentSummaries": [
            {"TaskList": [{"TaskID": t, "AssignedVehicle": 1} for t in (10, 11, 20, 30)]}
        ],
        "TasksCompleted": [10, 11, 20, 99],  # 99 was never assigned: not counted
        "Vehicles": [
            {
                "ID": 1,
                "Track": [_point(demo, 1000, -3000, -3000), _point(demo, 900_000, -3000, -2500)],
                "EnergyLeftPct": 80.0,
                "LatencyMs": {"mean": 10.0, "max": 120},
            },
            {
                "ID": 2,
                "Track": [
                    _point(demo, 1000, north - 1000, east),
                    _point(demo, 1_500_000, north, east),
                ],
                "EnergyLeftPct": 55.0,
                "LatencyMs": {"mean": 50.0, "max": 340},
            },
            {
                "ID": 3,
                "Track": [
                    _point(demo, 1000, 3000, 0),
                    _point(demo, 2000, 5000, 0),
                    _point(demo, 3000, 3000, 0),
                ],
                "EnergyLeftPct": None,
                "LatencyMs": None,
            },
        ],
    }


def test_metrics_of_a_hand_made_flight(demo):
    m = measure(_flight(demo), demo)
    _, _, radius = _tower(demo)
    assert (m["tasks_assigned"], m["tasks_completed"]) == (4, 3)
    assert m["scenario_s"] == 1500.0
    assert m["min_keepout_clearance_m"] == pytest.approx(-radius, rel=0.01)  # at its centre
    assert m["fence_breaches"] == 2  # vehicle 2 in the keep-out, vehicle 3 out of the keep-in
    assert m["energy_left_pct"] == 55.0
    assert m["max_telemetry_latency_ms"] == 340
    assert m["wall_s"] is None and m["exit_status"] is None  # the runner's to fill


def test_scenario_time_is_the_vehicles_own_clock_where_the_flight_has_it(demo):
    flight = _flight(demo)
    flight["Vehicles"][0]["SimTimeMs"] = 1_200_000  # the sims fell behind the station's clock
    flight["Vehicles"][1]["SimTimeMs"] = 1_100_000
    assert measure(flight, demo)["scenario_s"] == 1200.0


def test_every_expectation_not_met_is_a_failure_with_its_value_and_limit(demo):
    m = measure(_flight(demo), demo)
    expect = {
        "all_tasks_complete": True,
        "no_fence_breach": True,
        "max_scenario_s": 1000.0,
        "min_keepout_clearance_m": 15.0,
        "min_energy_left_pct": 60.0,
        "max_telemetry_latency_ms": 300.0,
    }
    failures = {f["expect"]: f for f in judge(m, expect)}
    assert list(failures) == list(expect)
    assert (
        failures["all_tasks_complete"]["text"] == "all_tasks_complete: 3/4 assigned tasks complete"
    )
    assert failures["no_fence_breach"]["value"] == 2
    assert failures["max_scenario_s"]["text"] == "max_scenario_s: 1500 s > 1000 s"
    assert failures["min_energy_left_pct"] == {
        "expect": "min_energy_left_pct",
        "limit": 60.0,
        "value": 55.0,
        "text": "min_energy_left_pct: 55 % < 60 %",
    }
    assert failures["max_telemetry_latency_ms"]["value"] == 340
    assert failures["min_keepout_clearance_m"]["value"] < -300


def test_expectations_met_give_no_failure(demo):
    m = measure(_flight(demo), demo)
    m["tasks_completed"] = 4
    loose = {
        "all_tasks_complete": True,
        "max_scenario_s": 1500.0,
        "min_energy_left_pct": 55.0,
        "max_telemetry_latency_ms": 340.0,
        "min_keepout_clearance_m": -400.0,
    }
    assert judge(m, loose) == []
    assert judge(m, {"all_tasks_complete": False, "no_fence_breach": False}) == []


def test_unmeasured_metrics_and_unassigned_tasks_fail(demo):
    m = measure({"Vehicles": [{"ID": 1, "Track": []}]}, demo)
    expect = {"all_tasks_complete": True, "max_scenario_s": 10.0, "min_keepout_clearance_m": 5.0}
    texts = [f["text"] for f in judge(m, expect)]
    assert texts == [
        "all_tasks_complete: no task was assigned",
        "max_scenario_s: not measured",
        "min_keepout_clearance_m: not measured",
    ]
    # a scenario with no keep-out zone has nothing to keep clear of
    assert judge(m, {"min_keepout_clearance_m": 5.0}, has_keep_out=False) == []


def _run(scenario: str, **expect) -> Run:
    return Run(
        id="broken-001",
        scenario_index=0,
        scenario_name="broken",
        scenario=scenario,
        draw=1,
        seed=1,
        variation={"speedup": 100.0, "seed": 5},
        expect=expect,
        fly_timeout_s=30.0,
        kill_after_s=60.0,
    )


def test_a_fly_that_prints_no_json_is_a_crashed_run_with_its_reason(tmp_path):
    rec = run_one(_run(str(tmp_path / "gone_cfg.xml"), all_tasks_complete=True), str(tmp_path))
    assert rec["passed"] is False
    assert rec["reason"].startswith("crashed: no flight JSON (exit status 2); gcs fly: ")
    assert "no such file" in rec["reason"]
    assert rec["metrics"]["exit_status"] == 2 and rec["metrics"]["tasks_completed"] is None
    assert rec["artifacts"]["flight_json"] is None
    assert rec["artifacts"]["stderr"] == "runs/broken-001/stderr.txt"
    assert (tmp_path / "runs" / "broken-001" / "stderr.txt").read_text().strip()


def test_a_worker_that_raises_fails_its_run_and_not_the_campaign(tmp_path):
    future = Future()
    future.set_exception(OSError("no more processes"))
    rec = record_of(future, _run(str(DEMO)), str(tmp_path))
    assert rec["passed"] is False and rec["id"] == "broken-001"
    assert rec["reason"] == "worker failed: OSError: no more processes"
    assert rec["metrics"]["exit_status"] is None and rec["artifacts"]["flight_json"] is None


def _record(rid: str, passed: bool, **metrics) -> dict:
    failures = (
        []
        if passed
        else [
            {
                "expect": "all_tasks_complete",
                "limit": True,
                "value": 3,
                "text": "all_tasks_complete: 3/4 assigned tasks complete",
            }
        ]
    )
    return {
        "id": rid,
        "scenario": str(DEMO),
        "scenario_name": rid.rsplit("-", 1)[0],
        "draw": int(rid.rsplit("-", 1)[1]),
        "seed": 1,
        "variation": {"speedup": 60.0, "udp_loss": 0.04, "seed": 9},
        "passed": passed,
        "reason": "; ".join(f["text"] for f in failures),
        "failures": failures,
        "metrics": {
            "scenario_s": 1000.0,
            "min_keepout_clearance_m": 20.0,
            "wall_s": 12.5,
            "energy_left_pct": 80.0,
            **metrics,
        },
        "artifacts": {"stderr": f"runs/{rid}/stderr.txt"},
    }


def test_a_run_passing_before_and_failing_now_is_a_regression():
    before = [_record("a-001", True), _record("a-002", True), _record("a-003", False)]
    now = [
        _record("a-001", True),
        _record("a-002", False),
        _record("a-003", False),
        _record("a-004", False),
    ]
    (found,) = regressions(before, now, {})
    assert found["id"] == "a-002" and found["kind"] == "now_fails"
    assert found["text"].startswith("a-002: passed in the baseline, fails now: all_tasks")


def test_metrics_worse_past_their_tolerance_are_regressions():
    before = [_record("a-001", True), _record("a-002", True)]
    now = [
        _record("a-001", True, scenario_s=1049.0, min_keepout_clearance_m=15.5),  # within
        _record(
            "a-002", True, scenario_s=1051.0, min_keepout_clearance_m=14.0, energy_left_pct=None
        ),
    ]
    tol = {"scenario_s": 0.05, "min_keepout_clearance_m": 5.0, "energy_left_pct": 1.0}
    found = regressions(before, now, tol)
    assert [(r["id"], r["metric"]) for r in found] == [
        ("a-002", "scenario_s"),
        ("a-002", "min_keepout_clearance_m"),
    ]  # energy not measured now: not compared
    assert found[0]["text"] == "a-002: scenario_s 1051 against 1000 in the baseline (tolerance 5%)"
    assert found[1]["baseline"] == 20.0 and found[1]["value"] == 14.0
    assert regressions(before, now, {}) == []  # no tolerance: metrics not compared


def test_junit_xml_reads_back_with_a_junit_parser(tmp_path):
    records = [_record("a-001", True), _record("a-002", False), _record("b-001", True)]
    path = write_junit(tmp_path / "junit.xml", records)
    xml = JUnitXml.fromfile(str(path))
    suites = {s.name: s for s in xml}
    assert list(suites) == ["a", "b"]
    assert (suites["a"].tests, suites["a"].failures, suites["b"].failures) == (2, 1, 0)
    cases = {c.name.split()[0]: c for c in suites["a"]}
    assert cases["a-001"].is_passed
    assert cases["a-002"].name == "a-002 speedup=60 udp_loss=0.04"
    (failure,) = cases["a-002"].result
    assert isinstance(failure, Failure)
    assert failure.message == "all_tasks_complete: 3/4 assigned tasks complete"
    assert failure.type == "all_tasks_complete"
    assert cases["a-002"].time == 12.5


def test_progress_says_done_failed_and_eta():
    said, now = [], [0.0]
    p = Progress(20, said.append, clock=lambda: now[0])
    for k in range(7):
        now[0] = 8.0 * (k + 1)  # 8 s a run: 13 left take 104 s
        p.finished(_record(f"a-{k + 1:03d}", k != 3))
    assert said[-1] == "campaign: 7/20 done, 1 failed, ETA 1m44s"
    assert said[3] == (
        "campaign: 4/20 done, 1 failed, ETA 2m08s "
        "(a-004: all_tasks_complete: 3/4 assigned tasks complete)"
    )
    assert duration_text(80) == "1m20s" and duration_text(7380) == "2h03m"
