"""The campaign report page (issue #16 item 3): DIR/report.html from run records, with a
summary, a scenario x draw matrix, metric plots, a map of every failed flight and all runs;
self-contained and with every text escaped."""

import base64
import contextlib
import io
import json
import re

import numpy as np
import pytest
from lxml import etree, html

from gcs.campaign_report import read_runs, write_report
from gcs.campaign_report.flight_map import first_breach, least_clearance, scenario_diagram
from gcs.campaign_report.plots import distributions
from gcs.cli import main
from services.scenario import load_scenario
from tests.conftest import SCENARIOS

CFG = SCENARIOS / "openuxas/05_AssignTasks/AssignTasks_cfg.xml"
SVG_URI = re.compile(r"^data:image/svg\+xml;base64,([A-Za-z0-9+/=]+)$")
EVIL = "min_keepout_clearance_m: 0 < 15 <script>alert('x')</script>"


@pytest.fixture(scope="module")
def flight():
    """A flight JSON: the real plan of 05_AssignTasks, and tracks along each planned route,
    vehicle 1's passing through the middle of the first keep-out zone."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["plan", str(CFG), "--json"]) == 0
    plan = json.loads(out.getvalue())
    scenario = load_scenario(CFG)
    ring = scenario_diagram(scenario, []).keep_out[0].ring
    east, north = np.mean(ring, axis=0)
    inside = scenario.context.frame.to_latlon(north, east)
    vehicles = []
    for response in plan["AutomationResponses"]:
        for mission in response["MissionCommandList"]:
            track = [
                [1000 * k, w["Latitude"], w["Longitude"], w["Altitude"]]
                for k, w in enumerate(mission["WaypointList"])
            ]
            if mission["VehicleID"] == 1:
                track.insert(1, [500, inside[0], inside[1], 500.0])
            vehicles.append({"ID": mission["VehicleID"], "Track": track})
    return {**plan, "Vehicles": vehicles, "TasksCompleted": [], "Events": []}


def record(n, passed, reason="", **extra):
    rid = f"AssignTasks_cfg-{n:03d}"
    failures = [] if passed else [{"expect": "min_keepout_clearance_m", "limit": 15, "value": 0.0}]
    return {
        "id": rid,
        "scenario": str(CFG),
        "scenario_name": "AssignTasks_cfg",
        "draw": n,
        "seed": 1,
        "variation": {"udp_loss": 0.01 * n, "start_jitter_m": 10.5 * n, "speedup": 60},
        "passed": passed,
        "reason": reason,
        "failures": failures,
        "metrics": {
            "tasks_assigned": 5,
            "tasks_completed": 5 if passed else 4,
            "scenario_s": 1800.0 + n,
            "wall_s": 40.0 + n,
            "min_keepout_clearance_m": 30.0 if passed else 0.0,
            "fence_breaches": 0,
            "energy_left_pct": None,
        },
        "artifacts": {
            "flight_json": f"runs/{rid}/flight.json",
            "rrd": f"runs/{rid}/flight.rrd",
            "stderr": f"runs/{rid}/stderr.txt",
        },
        **extra,
    }


@pytest.fixture(scope="module")
def report(tmp_path_factory, flight):
    """Four runs: 1 passed, 2 failed with a flight, 3 failed before any flight JSON was
    written, 4 failed with an escaped-looking reason; runs.jsonl read back as the command
    would."""
    out = tmp_path_factory.mktemp("campaign")
    records = [
        record(1, True),
        record(2, False, "min_keepout_clearance_m: 0 < 15"),
        record(3, False, "crashed: exit status -11"),
        record(4, False, EVIL),
    ]
    for n in (1, 2, 4):
        run = out / "runs" / records[n - 1]["id"]
        run.mkdir(parents=True)
        (run / "flight.json").write_text(json.dumps(flight))
        (run / "stderr.txt").write_text("stderr\n")
    (out / "runs.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    path = write_report(out, read_runs(out / "runs.jsonl"), "nightly <b>regression</b>")
    text = path.read_text(encoding="utf-8")
    return out, path, text, html.document_fromstring(text)


def svg_of(img):
    m = SVG_URI.match(img.get("src"))
    assert m, img.get("src")[:60]
    return etree.fromstring(base64.b64decode(m.group(1)))


def test_the_page_is_written_in_the_folder_and_has_every_section(report):
    out, path, _, doc = report
    assert path == out / "report.html"
    ids = [s.get("id") for s in doc.iter("section")]
    assert ids == ["summary", "matrix", "metrics", "maps", "runs"]
    assert doc.findtext(".//title") == "Campaign report: nightly <b>regression</b>"


def test_the_summary_counts_runs_passes_and_failures(report):
    _, _, _, doc = report
    table = doc.get_element_by_id("summary").find(".//table")
    rows = {tr[0].text_content(): tr[1].text_content() for tr in table.iter("tr")}
    assert rows["runs"] == "4" and rows["passed"] == "1" and rows["failed"] == "3"
    assert rows["pass rate"] == "25.0 %"
    assert rows["total wall (sum over runs)"] == f"{41.0 + 42.0 + 43.0 + 44.0:.1f} s"
    per_scenario = doc.get_element_by_id("summary").findall(".//table")[1]
    (row,) = [tr for tr in per_scenario.iter("tr") if tr.find("td") is not None]
    assert [td.text_content() for td in row][:4] == ["AssignTasks_cfg", "4", "1", "3"]


def test_the_matrix_has_a_cell_per_draw_red_with_the_reason_for_failures(report):
    _, _, _, doc = report
    table = doc.get_element_by_id("matrix").find(".//table")
    heads = [th.text_content() for th in table.find("tr")]
    assert heads == ["scenario", "draw 1", "draw 2", "draw 3", "draw 4"]
    cells = table.findall("tr")[1].findall("td")
    assert [td.get("class") for td in cells] == ["pass", "fail", "fail", "fail"]
    assert "udp_loss=0.02" in cells[1].get("title") and "start_jitter_m=21" in cells[1].get("title")
    assert "crashed: exit status -11" in cells[2].text_content()
    assert cells[0].find("a").get("href") == "#run-AssignTasks_cfg-001"


def test_there_is_one_distribution_plot_per_numeric_metric(report):
    _, _, _, doc = report
    figures = doc.get_element_by_id("metrics").findall(".//figure")
    titles = []
    for fig in figures:
        texts = "".join(svg_of(fig.find("img")).itertext())
        titles.append(texts)
    numeric = ["tasks_completed", "tasks_assigned", "scenario_s", "wall_s"]
    numeric += ["min_keepout_clearance_m", "fence_breaches"]
    assert len(figures) == len(numeric)  # energy_left_pct is null in every run
    assert all(name in t for name, t in zip(numeric, titles, strict=True))
    assert "limit 15" in titles[numeric.index("min_keepout_clearance_m")]


def test_every_failed_run_has_a_map_with_zones_and_its_flown_tracks(report):
    _, _, _, doc = report
    maps = doc.get_element_by_id("maps").findall(".//figure")
    assert [f.get("id") for f in maps] == [
        "map-run-AssignTasks_cfg-002",
        "map-run-AssignTasks_cfg-003",
        "map-run-AssignTasks_cfg-004",
    ]
    for k, fig in enumerate(maps):
        ids = {el.get("id") for el in svg_of(fig.find("img")).iter()}
        assert {"keep-in-3", "keep-out-1", "keep-out-2", "start-1", "start-2"} <= ids
        assert {f"task-{t}-points" for t in (1, 2)} <= ids
        planned = {"route-1-on-task", "route-2-on-task", "route-2-transit"}
        assert planned <= ids if k != 1 else not planned & ids  # run 3 has no flight JSON
    flown = svg_of(maps[0].find("img"))
    ids = {el.get("id") for el in flown.iter()}
    assert {"track-1", "track-2"} <= ids
    assert "least keep-out clearance 0.0 m" in "".join(flown.itertext())
    no_flight = svg_of(maps[1].find("img"))  # run 3 crashed: the plan is drawn, no track
    assert not any(i and i.startswith("track-") for i in (el.get("id") for el in no_flight.iter()))
    assert "no flight JSON" in "".join(no_flight.itertext())


def test_the_table_of_runs_links_the_run_files_relative_to_the_folder(report):
    out, _, _, doc = report
    row = doc.get_element_by_id("run-AssignTasks_cfg-002")
    links = {a.text_content(): a.get("href") for a in row.iter("a")}
    assert links == {
        "flight.json": "runs/AssignTasks_cfg-002/flight.json",
        "stderr": "runs/AssignTasks_cfg-002/stderr.txt",
    }
    assert all((out / href).is_file() for href in links.values())
    missing = [s.text_content() for s in row.find_class("missing")]
    assert missing == ["rrd"]  # named but never written
    cells = [td.text_content() for td in row]
    assert cells[:4] == ["AssignTasks_cfg-002", "AssignTasks_cfg", cells[2], "no"]
    assert "udp_loss=0.02" in cells[2] and "(seed 1)" in cells[2]
    assert "4/5" in cells


def test_the_page_is_self_contained(report):
    _, _, _, doc = report
    for el in doc.iter():
        for attr in ("src", "href"):
            value = el.get(attr)
            if value is not None:
                assert "http" not in value.lower() and not value.startswith("//"), value
    assert doc.find(".//link") is None and doc.find(".//style") is not None


def test_text_from_the_records_is_escaped(report):
    _, _, text, doc = report
    assert doc.find(".//script") is None
    assert "<script>" not in text and "<b>regression" not in text
    assert "&lt;script&gt;alert(&#x27;x&#x27;)&lt;/script&gt;" in text
    row = doc.get_element_by_id("run-AssignTasks_cfg-004")
    assert EVIL in row.text_content()


def test_a_run_whose_scenario_cannot_be_read_gets_a_note_not_a_broken_page(tmp_path):
    bad = record(1, False, "crashed", scenario=str(tmp_path / "gone.xml"))
    doc = html.document_fromstring(write_report(tmp_path, [bad]).read_text())
    (fig,) = doc.get_element_by_id("maps").findall(".//figure")
    assert fig.find(".//img") is None
    assert "gone.xml" in fig.find_class("note")[0].text_content()


def test_least_clearance_is_the_distance_to_the_nearest_keep_out_edge_and_zero_inside():
    square = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [0.0, 100.0]])
    passing = np.array([[-50.0, -30.0], [50.0, -10.0], [150.0, -30.0]])
    assert least_clearance(passing, [square]) == pytest.approx((10.0, 1))
    through = np.array([[-50.0, 50.0], [50.0, 50.0], [150.0, 50.0]])
    assert least_clearance(through, [square]) == (0.0, 1)
    assert least_clearance(passing, []) is None


def test_first_breach_is_the_first_point_outside_every_keep_in_zone():
    big = np.array([[0.0, 0.0], [1000.0, 0.0], [1000.0, 1000.0], [0.0, 1000.0]])
    track = np.array([[10.0, 10.0], [500.0, 500.0], [1200.0, 500.0], [-5.0, 5.0]])
    assert first_breach(track, [big]) == 2
    assert first_breach(track[:2], [big]) is None


def test_distributions_skip_nulls_and_text_and_read_the_limit_from_failures():
    records = [record(1, True), record(2, False)]
    records[0]["metrics"]["note"] = "text"
    records[1]["metrics"]["scenario_s"] = None
    found = {d.name: d for d in distributions(records)}
    assert "note" not in found and "energy_left_pct" not in found
    assert found["scenario_s"].passed == [1801.0] and found["scenario_s"].missing == 1
    clearance = found["min_keepout_clearance_m"]
    assert (clearance.passed, clearance.failed, clearance.limits) == ([30.0], [0.0], [15.0])


def test_a_run_with_a_broken_flight_json_gets_a_note_naming_it(tmp_path):
    broken = record(1, False, "crashed")
    run = tmp_path / "runs" / broken["id"]
    run.mkdir(parents=True)
    (run / "flight.json").write_text(json.dumps({"AutomationResponses": [{"LmcpType": "x.Nope"}]}))
    doc = html.document_fromstring(write_report(tmp_path, [broken]).read_text())
    (fig,) = doc.get_element_by_id("maps").findall(".//figure")
    assert fig.find(".//img") is None
    assert "AutomationResponses unreadable" in fig.find_class("note")[0].text_content()
