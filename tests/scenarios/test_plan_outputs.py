"""`gcs plan --plan-dir` (QGroundControl .plan files) and `--rrd` (a Rerun recording that
`rerun rrd verify` accepts and that holds the map entities)."""

import json
import shutil
import subprocess
from pathlib import Path

from gcs.cli import main
from tests.conftest import ROOT, SCENARIOS
from tools import gen_demo

DEMO = ROOT / "gcs/demo/cfg_Demo.xml"
TEMPLATE = SCENARIOS / "openuxas/00_Template/cfg_Template.xml"


def test_demo_scenario_is_what_the_generator_writes():
    assert gen_demo.main(["--check"]) == 0


def test_plan_dir_writes_one_qgc_plan_per_vehicle(tmp_path):
    assert main(["plan", str(DEMO), "--plan-dir", str(tmp_path / "plans")]) == 0
    files = sorted(p.name for p in (tmp_path / "plans").iterdir())
    assert files == ["vehicle_1.plan", "vehicle_2.plan", "vehicle_3.plan"]
    doc = json.loads((tmp_path / "plans/vehicle_3.plan").read_text())
    assert doc["fileType"] == "Plan" and doc["mission"]["items"]
    assert {i["command"] for i in doc["mission"]["items"]} >= {16, 178}
    fence = doc["geoFence"]
    assert [p["inclusion"] for p in fence["polygons"]] == [True, False]
    assert [c["inclusion"] for c in fence["circles"]] == [False]
    assert fence["circles"][0]["circle"]["radius"] == 350.0


def test_plan_dir_names_plans_per_request_when_there_are_several(tmp_path):
    assert main(["plan", str(TEMPLATE), "--plan-dir", str(tmp_path / "plans")]) == 0
    names = sorted(p.name for p in (tmp_path / "plans").iterdir())
    assert names == [
        "request_1_vehicle_3.plan",
        "request_1_vehicle_5.plan",
        "request_2_vehicle_4.plan",
        "request_2_vehicle_6.plan",
    ]


def test_rrd_verifies_and_holds_zones_tasks_and_routes(tmp_path):
    rrd = tmp_path / "plan.rrd"
    assert main(["plan", str(DEMO), "--rrd", str(rrd)]) == 0
    rerun = shutil.which("rerun") or str(Path(__import__("sys").executable).with_name("rerun"))
    done = subprocess.run(
        [rerun, "rrd", "verify", str(rrd)], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    printed = subprocess.run(
        [rerun, "rrd", "print", str(rrd)], capture_output=True, text=True, timeout=120
    )
    for entity in (
        "world/zones/keep_in/100",
        "world/zones/keep_out/102",
        "world/tasks/30",
        "world/vehicles/1/route",
        "world/vehicles/3/route",
    ):
        assert entity in printed.stdout


def test_a_cfg_listing_the_diagram_service_draws_each_response_in_its_work_folder(
    tmp_path, capsys, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    assert main(["plan", str(TEMPLATE)]) == 0
    folder = tmp_path / "AutomationDiagramDataService"
    names = sorted(p.name for p in folder.iterdir())
    assert names == [
        "0001_AutomationDiagram_ID1.png",
        "0001_AutomationDiagram_ID1.svg",
        "0002_AutomationDiagram_ID2.png",
        "0002_AutomationDiagram_ID2.svg",
    ]
    err = capsys.readouterr().err
    assert err.count("gcs: diagram written:") == 4
    svg = (folder / "0001_AutomationDiagram_ID1.svg").read_text()
    assert svg.lstrip().startswith("<?xml") and "<svg" in svg
    assert "vehicle 3" in svg and "vehicle 5" in svg and "keep-out zone" in svg


def test_diagram_dir_draws_a_scenario_that_does_not_list_the_service(tmp_path):
    assert "AutomationDiagramDataService" not in DEMO.read_text()
    assert main(["plan", str(DEMO), "--diagram-dir", str(tmp_path / "d")]) == 0
    (png, svg) = sorted((tmp_path / "d").iterdir())
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
    assert svg.suffix == ".svg" and not (tmp_path / "AutomationDiagramDataService").exists()
