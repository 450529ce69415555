"""The scale benchmark's scenario generator and child runner (tools/bench/scale*.py)."""

from __future__ import annotations

from pathlib import Path

import pytest
from shapely.geometry import LineString, Point, Polygon

from services.messages import cmasi
from services.scenario import load_scenario
from tools.bench import scale, scale_world
from tools.bench.scale_world import FAMILIES, TINY, Family
from tools.scenario_parts import render
from tools.task_scenario_world import ORIGIN

ROOT = Path(__file__).resolve().parents[2]
MIXED = Family("test", 3, 5, 3, 2, 12_000.0, 4)


def _ne(p: cmasi.Location3D) -> tuple[float, float]:
    return ORIGIN.to_ne(p.Latitude, p.Longitude)


def test_same_seed_same_files_other_seed_other_files():
    one = render([scale_world.scenario(MIXED, 1)])
    assert render([scale_world.scenario(MIXED, 1)]) == one
    assert render([scale_world.scenario(MIXED, 2)]) != one


def test_the_written_scenario_loads_with_the_asked_counts(tmp_path):
    cfg = scale_world.write(MIXED, 3, tmp_path)
    sc = load_scenario(cfg)
    assert sc.kind == "cfg" and not sc.warnings
    kinds = [type(m) for m in sc.objects()]
    assert kinds.count(cmasi.AirVehicleConfiguration) == 3
    assert kinds.count(cmasi.AirVehicleState) == 3
    assert kinds.count(cmasi.PointSearchTask) == 5
    assert kinds.count(cmasi.LineSearchTask) == 3
    assert kinds.count(cmasi.AreaSearchTask) == 2
    assert kinds.count(cmasi.KeepOutZone) == 4
    (region,) = sc.objects(cmasi.OperatingRegion)
    assert len(region.KeepOutAreas) == 4 and region.KeepInAreas == [scale_world.KEEP_IN]
    (req,) = sc.objects(cmasi.AutomationRequest)
    assert req.EntityList == [1, 2, 3] and req.TaskList == list(range(1, 11))
    assert req.OperatingRegion == region.ID


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_tasks_and_vehicles_clear_of_the_keep_outs(seed):
    msgs = scale_world.scenario(FAMILIES["4x32m"], seed).messages
    zones = [
        Polygon([_ne(p) for p in z.Boundary.BoundaryPoints])
        for z in msgs
        if isinstance(z, cmasi.KeepOutZone)
    ]
    shapes = []
    for m in msgs:
        if isinstance(m, cmasi.PointSearchTask):
            shapes.append(Point(_ne(m.SearchLocation)))
        elif isinstance(m, cmasi.LineSearchTask):
            shapes.append(LineString([_ne(p) for p in m.PointList]))
        elif isinstance(m, cmasi.AreaSearchTask):
            shapes.append(Polygon([_ne(p) for p in m.SearchArea.BoundaryPoints]))
        elif isinstance(m, cmasi.AirVehicleState):
            shapes.append(Point(_ne(m.Location)))
    assert len(shapes) == 32 + 4
    half = FAMILIES["4x32m"].square_m / 2
    for s in shapes:
        assert min(s.distance(z) for z in zones) > 100.0
        assert max(abs(c) for c in s.bounds) < half  # inside the keep-in square


def test_a_tiny_family_plans_through_the_child_runner(tmp_path):
    cfg = scale_world.write(TINY, 1, tmp_path)
    row = scale.run_child(cfg, ROOT, mem_cap_gb=8.0, timeout_s=60.0, work=tmp_path)
    assert "reason" not in row
    assert row["cost"] > 0 and row["legs"] > 0 and row["routes_asked"] > 0
    assert row["rss_mb"] > 0 and row["plan_s"] >= row["total_s"] >= row["matrix_s"] > 0
    pytest.importorskip("ortools")
    options, ortools = scale.reference(row, 0.2)
    assert 0 < options <= TINY.points * 16  # 16 headings each, fewer if some are pruned
    assert ortools is not None and ortools > 0
    row["options"], row["ortools"] = options, ortools
    line = scale.format_row(TINY.key, 1, row)
    assert f"{row['cost']:>10d}{ortools:>10d}" in line and "FAILED" not in line


def test_a_child_that_fails_gives_a_row_with_the_reason(tmp_path):
    cfg = scale_world.write(TINY, 2, tmp_path)
    slow = scale.run_child(cfg, ROOT, mem_cap_gb=8.0, timeout_s=0.05, work=tmp_path)
    assert slow["reason"] == "timeout after 0.05 s" and "cost" not in slow
    starved = scale.run_child(cfg, ROOT, mem_cap_gb=0.05, timeout_s=60.0, work=tmp_path)
    assert starved["reason"].startswith("exit ") and "cost" not in starved
    assert "FAILED: exit " in scale.format_row(TINY.key, 2, starved)


def test_command_wall_is_the_median_of_runs_that_all_exited_0():
    row: dict = {}
    scale._command_wall(row, [(0.9, "0"), (0.7, "0"), (1.4, "0")])
    assert row["cli_s"] == 0.9 and row["cli_range"] == "0.70-1.40"
    assert "0.90  0.70-1.40" in scale.format_row(TINY.key, 1, row)
    failed: dict = {"note": "child note"}
    scale._command_wall(failed, [(0.9, "0"), (0.2, "2")])
    assert "cli_s" not in failed
    assert failed["note"] == "gcs plan ended with 0, 2; child note"
