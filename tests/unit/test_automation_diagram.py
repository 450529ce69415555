"""AutomationDiagramDataService (§15.3) gathers each planned request into an AutomationDiagram;
gcs/diagram.py draws it (SVG, PNG) and numbers the files as the original numbers its folders."""

import dataclasses
import math
import struct
from pathlib import Path

import pytest
from lxml import etree

from gcs.cli import main
from gcs.diagram import render
from gcs.diagram_sink import install_diagram_sink, next_number
from services.automation_diagram import AutomationDiagram, AutomationDiagramDataService
from services.bus import Bus
from services.clock import Clock
from services.context import ScenarioContext
from services.messages import cmasi, impact, uxtask
from services.runner import REPLACED, build
from services.scenario import Scenario, load_scenario
from tests.conftest import SCENARIOS
from tests.unit.pipeline_support import air_state, errors, loiter, pipeline, publish_all, world
from tests.unit.tasks_support import FRAME, loc, ne

SVG = "{http://www.w3.org/2000/svg}"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
TEMPLATE = SCENARIOS / "openuxas/00_Template/cfg_Template.xml"


def square(zone_cls, zid, centre, half):
    n, e = centre
    corners = [
        (n - half, e - half),
        (n - half, e + half),
        (n + half, e + half),
        (n + half, e - half),
    ]
    return zone_cls(ZoneID=zid, Boundary=cmasi.Polygon(BoundaryPoints=[loc(*c) for c in corners]))


def planned_diagrams():
    """Two vehicles, a loiter and a line search, keep-in 1 and keep-out 2 in region 10 (and a
    keep-out 3 outside it), planned through the real pipeline with the diagram service."""
    got: list[AutomationDiagram] = []

    def diagram_service(ctx):
        ctx.diagram_sink = got.append
        return AutomationDiagramDataService(ctx)

    bus, rec = pipeline(100, cmasi.AutomationResponse, extra=(diagram_service,))
    keep_in = square(cmasi.KeepInZone, 1, (2000.0, 2000.0), 6000.0)
    keep_out = square(cmasi.KeepOutZone, 2, (1500.0, 1500.0), 300.0)
    elsewhere = square(cmasi.KeepOutZone, 3, (9000.0, 9000.0), 100.0)
    region = cmasi.OperatingRegion(ID=10, KeepInAreas=[1], KeepOutAreas=[2])
    view = cmasi.Wedge(AzimuthCenterline=0.0, VerticalCenterline=-45.0)
    line = cmasi.LineSearchTask(
        TaskID=21, PointList=[loc(3000.0, -500.0), loc(3000.0, 1500.0)], ViewAngleList=[view]
    )
    states = [air_state(1, 0.0, 0.0), air_state(2, 0.0, 4000.0, heading=90.0)]
    tasks = [keep_in, keep_out, elsewhere, region, loiter(22, 3000.0, 4000.0, radius=250.0), line]
    publish_all(bus, world(states, tasks))
    bus.run_until(bus.clock.now_ms() + 500)
    bus.publish(cmasi.AutomationRequest(EntityList=[1, 2], TaskList=[21, 22], OperatingRegion=10))
    bus.run_until(bus.clock.now_ms() + 10000)
    assert errors(rec) == [] and bus.faults == []
    (response,) = rec.of(cmasi.AutomationResponse)
    return got, response


@pytest.fixture(scope="module")
def planned():
    return planned_diagrams()


def test_the_diagram_of_a_planned_request_has_its_zones_tasks_and_routes(planned):
    got, response = planned
    (d,) = got
    assert d.region_id == 10 and not d.sandbox and d.frame == FRAME
    assert [z.zone_id for z in d.keep_in] == [1] and [z.zone_id for z in d.keep_out] == [2]
    ring = d.keep_out[0].ring  # (east, north) metres
    assert len(ring) == 4
    corners = [(1200, 1200), (1200, 1800), (1800, 1200), (1800, 1800)]
    assert all(p == pytest.approx(c) for p, c in zip(sorted(ring), corners, strict=True))
    assert [(t.task_id, t.kind) for t in d.tasks] == [(21, "LineSearchTask"), (22, "LoiterTask")]
    line, hold = d.tasks
    ((a, b),) = line.lines
    assert (a, b) == (pytest.approx((-500.0, 3000.0)), pytest.approx((1500.0, 3000.0)))
    assert hold.points == [pytest.approx((4000.0, 3000.0))]
    (circle,) = hold.areas  # the loiter circle, 250 m about its centre
    assert all(math.dist(p, (4000.0, 3000.0)) == pytest.approx(250.0, abs=0.5) for p in circle)
    assert [v.vehicle_id for v in d.vehicles] == [1, 2]
    assert d.vehicles[0].start == pytest.approx((0.0, 0.0), abs=0.01)
    assert d.vehicles[1].start == pytest.approx((4000.0, 0.0), abs=0.01)
    assert d.vehicles[1].start_heading == 90.0
    missions = {m.VehicleID: m for m in response.MissionCommandList}
    for v in d.vehicles:
        wps = missions[v.vehicle_id].WaypointList
        assert [w.number for w in v.waypoints] == [w.Number for w in wps]
        for mine, theirs in zip(v.waypoints, wps, strict=True):
            n, e = ne(theirs)
            assert (mine.east, mine.north) == pytest.approx((e, n), abs=1e-6)
            assert mine.tasks == tuple(sorted(theirs.AssociatedTasks))
    loiters = [w for v in d.vehicles for w in v.waypoints if w.loiter_radius > 0]
    assert [(w.tasks, w.loiter_radius) for w in loiters] == [((22,), 250.0)]
    assert d.answered_ms >= d.requested_ms > 0 and d.notes == []


def service_alone(sink=None):
    ctx = ScenarioContext(frame=FRAME, diagram_sink=sink)
    bus = Bus(Clock())
    svc = bus.add(AutomationDiagramDataService(ctx))
    return bus, ctx, svc


def ask(bus, rid, tasks, entities=(), region=0, missions=(), planning=()):
    request = cmasi.AutomationRequest(
        EntityList=list(entities), TaskList=list(tasks), OperatingRegion=region
    )
    bus.publish(
        uxtask.UniqueAutomationRequest(
            RequestID=rid, OriginalRequest=request, PlanningStates=list(planning)
        )
    )
    answer = cmasi.AutomationResponse(MissionCommandList=list(missions))
    bus.publish(uxtask.UniqueAutomationResponse(ResponseID=rid, OriginalResponse=answer))
    bus.run_until_idle()


def test_interest_objects_and_tracked_entities_are_resolved_and_gaps_noted():
    got = []
    bus, _, _ = service_alone(got.append)
    circle = cmasi.Circle(CenterPoint=loc(1000.0, 1000.0), Radius=100.0)
    world_ = [
        impact.AreaOfInterest(AreaID=5, Area=circle),
        impact.LineOfInterest(LineID=6, Line=[loc(0.0, 0.0), loc(0.0, 900.0)]),
        impact.PointOfInterest(PointID=7, Location=loc(-300.0, 200.0)),
        cmasi.AirVehicleState(ID=40, Location=loc(50.0, 60.0)),
        impact.AngledAreaSearchTask(TaskID=1, SearchAreaID=5),
        impact.ImpactLineSearchTask(TaskID=2, LineID=6),
        impact.ImpactPointSearchTask(TaskID=3, SearchLocationID=7),
        impact.WatchTask(TaskID=4, WatchedEntityID=40),
        impact.BlockadeTask(TaskID=8, BlockedEntityID=41, ProtectedLocation=loc(10.0, 20.0)),
        square(cmasi.KeepOutZone, 9, (0.0, 0.0), 50.0),
    ]
    for msg in world_:
        bus.publish(msg)
    ask(
        bus,
        3,
        [1, 2, 3, 4, 8, 99],
        planning=[uxtask.PlanningState(EntityID=40, PlanningPosition=loc(-20.0, 30.0))],
    )
    (d,) = got
    fig = {t.task_id: t for t in d.tasks}
    (area,) = fig[1].areas
    assert all(math.dist(p, (1000.0, 1000.0)) == pytest.approx(100.0, abs=0.5) for p in area)
    ((a, b),) = fig[2].lines
    assert (a, b) == (pytest.approx((0.0, 0.0)), pytest.approx((900.0, 0.0)))
    assert fig[3].points == [pytest.approx((200.0, -300.0))]
    assert fig[4].entities == [(40, pytest.approx((60.0, 50.0)))]
    assert fig[8].entities == [] and fig[8].points == [pytest.approx((20.0, 10.0))]
    assert [z.zone_id for z in d.keep_out] == [9]  # region 0: every known zone
    assert "task 99 unknown" in d.notes
    assert "task 8: blocked entity 41 has no state" in d.notes
    # an empty EntityList is every vehicle with a state; its PlanningState is where it starts
    assert [v.vehicle_id for v in d.vehicles] == [40]
    assert d.vehicles[0].start == pytest.approx((30.0, -20.0)) and d.vehicles[0].waypoints == []
    assert bus.faults == []


def test_without_a_sink_nothing_is_gathered_and_a_sink_set_later_is_used():
    bus, ctx, _ = service_alone()
    ask(bus, 1, [])  # no sink: nothing to hand it to
    got = []
    ctx.diagram_sink = got.append
    ask(bus, 2, [], region=77)
    bus.publish(uxtask.UniqueAutomationResponse(ResponseID=55))  # a request it never saw
    bus.run_until_idle()
    assert [d.request_id for d in got] == [2]
    assert got[0].notes == ["operating region 77 unknown"]
    assert bus.faults == []


def svg_tree(path: Path):
    return etree.parse(str(path))


def group(tree, gid):
    (g,) = [g for g in tree.iter(f"{SVG}g") if g.get("id") == gid]
    return g


def test_render_writes_an_svg_a_person_and_a_parser_can_read_and_a_png(planned, tmp_path):
    got, _ = planned
    d = dataclasses.replace(got[0], scenario="two-vehicles")
    written = render(d, tmp_path / "plan.png")
    assert written == [tmp_path / "plan.svg", tmp_path / "plan.png"]
    tree = svg_tree(written[0])
    for gid in ("keep-in-1", "keep-out-2", "task-21-line-0", "task-22-points"):
        assert group(tree, gid).iter(f"{SVG}path"), gid
    for vid in (1, 2):
        assert list(group(tree, f"route-{vid}-transit").iter(f"{SVG}path")), vid
        assert list(group(tree, f"start-{vid}").iter(f"{SVG}path"))
    assert list(group(tree, "route-1-on-task").iter(f"{SVG}path"))  # along the line
    assert not [g for g in tree.iter(f"{SVG}g") if g.get("id") == "route-2-on-task"]  # loiters
    ids = [g.get("id") for g in tree.iter() if g.get("id")]
    assert len(ids) == len(set(ids))  # SVG ids are unique
    texts = ["".join(t.itertext()) for t in tree.iter(f"{SVG}text")]
    assert any(t.startswith("vehicle 1 (tasks 21)") for t in texts)
    assert any(t.startswith("vehicle 2 (tasks 22)") for t in texts)
    assert any("request 1 of two-vehicles" in t for t in texts)
    assert {"keep-in zone", "keep-out zone", "LineSearchTask", "LoiterTask"} <= set(texts)
    assert {"T21", "T22", "east (m)", "north (m)"} <= set(texts)
    png = written[1].read_bytes()
    assert png.startswith(PNG_SIGNATURE) and len(png) > 20_000
    width, height = struct.unpack(">II", png[16:24])
    assert width > 800 and height > 600
    only_svg = render(d, tmp_path / "alone.svg")
    assert only_svg == [tmp_path / "alone.svg"] and not (tmp_path / "alone.png").exists()


def test_install_diagram_sink_numbers_after_what_the_folder_holds(planned, tmp_path):
    got, _ = planned
    folder = tmp_path / "diagrams"
    folder.mkdir()
    (folder / "0007_AutomationDiagram_ID3.svg").write_text("<svg/>")
    (folder / "notes.txt").write_text("not numbered")
    scenario = Scenario(Path("/x/cfg_Example.xml"), "cfg", ScenarioContext(frame=FRAME))
    written = install_diagram_sink(scenario, folder)
    assert next_number(folder) == 8
    scenario.context.diagram_sink(got[0])
    scenario.context.diagram_sink(got[0])
    names = [p.name for p in written]
    assert names == [
        "0008_AutomationDiagram_ID1.svg",
        "0008_AutomationDiagram_ID1.png",
        "0009_AutomationDiagram_ID1.svg",
        "0009_AutomationDiagram_ID1.png",
    ]
    assert all(p.is_file() and p.stat().st_size > 1000 for p in written)
    texts = ["".join(t.itertext()) for t in svg_tree(written[0]).iter(f"{SVG}text")]
    assert any("of cfg_Example" in t for t in texts)
    assert next_number(tmp_path / "diagrams") == 10


def test_an_openuxas_cfg_draws_every_request_and_warns_of_nothing_missing(tmp_path, capsys):
    assert "Test_SimulationTime" in REPLACED and REPLACED["Test_SimulationTime"]
    scenario = load_scenario(TEMPLATE)
    names = [el.get("Type") for el in scenario.services]
    assert {"AutomationDiagramDataService", "Test_SimulationTime"} <= set(names)
    written = install_diagram_sink(scenario, tmp_path)
    run = build(scenario, Bus())
    assert run.unimplemented == []
    assert run.run()
    assert [p.name for p in written] == [
        "0001_AutomationDiagram_ID1.svg",
        "0001_AutomationDiagram_ID1.png",
        "0002_AutomationDiagram_ID2.svg",
        "0002_AutomationDiagram_ID2.png",
    ]
    assert main(["plan", str(TEMPLATE)]) == 0
    assert "not implemented" not in capsys.readouterr().err


def test_the_sink_names_the_service_by_its_type() -> None:
    """gcs/diagram_sink.py spells the cfg Type out so that plans without diagrams never import
    the service's module; it must stay the service's own."""
    from gcs import diagram_sink
    from services.automation_diagram import AutomationDiagramDataService

    assert diagram_sink.SERVICE_TYPE == AutomationDiagramDataService.TYPE_NAME
