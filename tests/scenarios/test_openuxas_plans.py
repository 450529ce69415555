"""Every shared OpenUxAS scenario planned offline through the full pipeline, with invariants:
every request answered, every required task assigned (one branch of each `+`), the algebra's
order held (in assignment order, so per vehicle), no route leg inside a keep-out or outside the keep-ins, on-task waypoints tagged,
waypoint numbering consistent."""

import math

import pytest
from shapely.geometry import LineString, Point, Polygon
from shapely.ops import unary_union

from gcs.mission_items import flight_order
from gcs.plan_outputs import World
from gcs.plan_record import PlanRecord
from services.assignment.algebra import Atom, Op, parse
from services.bus import Bus
from services.geometry.zones import to_xy
from services.messages import cmasi
from services.runner import build
from services.scenario import load_scenario
from tests.conftest import ROOT, SCENARIOS

CFGS = {
    "00_Template": SCENARIOS / "openuxas/00_Template/cfg_Template.xml",
    "02_WaterwaySearch": SCENARIOS / "openuxas/02_Example_WaterwaySearch/cfg_WaterwaySearch.xml",
    "05_AssignTasks": SCENARIOS / "openuxas/05_AssignTasks/AssignTasks_cfg.xml",
    "demo": ROOT / "gcs/demo/cfg_Demo.xml",  # ours: three aircraft, a circle keep-out
}
SAMPLE_M = 5.0


@pytest.fixture(scope="module", params=sorted(CFGS))
def planned(request):
    scenario = load_scenario(CFGS[request.param])
    bus = Bus()
    record = PlanRecord(bus)
    run = build(scenario, bus)
    assert run.run(), "the pipeline was still busy at the time limit"
    return request.param, scenario, World.of(scenario), record, run, bus


def _true_shape(zone, frame):
    """The real zone (a circle as a circle), not the planner's conservative polygon."""
    b = zone.Boundary
    if isinstance(b, cmasi.Circle):
        return Point(to_xy(frame, b.CenterPoint)).buffer(b.Radius, quad_segs=64)
    if isinstance(b, cmasi.Polygon):
        return Polygon([to_xy(frame, p) for p in b.BoundaryPoints])
    from services.geometry.zones import rectangle

    return rectangle(*to_xy(frame, b.CenterPoint), b.Width, b.Height, b.Rotation)


def _samples(line: LineString):
    n = max(1, math.ceil(line.length / SAMPLE_M))
    return [line.interpolate(i / n, normalized=True) for i in range(n + 1)]


def _required(node, chosen: set[int]) -> list[int]:
    """Tasks the algebra requires given which tasks were assigned (a `+` needs exactly one)."""
    if isinstance(node, Atom):
        return [node.key]
    if node.kind == "+":
        hits = [c for c in node.children if set(_tasks(c)) & chosen]
        assert len(hits) == 1, f"choice {node} has {len(hits)} branches assigned"
        return _required(hits[0], chosen)
    return [t for c in node.children for t in _required(c, chosen)]


def _tasks(node) -> list[int]:
    return [node.key] if isinstance(node, Atom) else [t for c in node.children for t in _tasks(c)]


def _sequences(node):
    if isinstance(node, Op):
        if node.kind == ".":
            yield node
        for c in node.children:
            yield from _sequences(c)


def _algebra(request: cmasi.AutomationRequest):
    text = request.TaskRelationships.strip()
    if not text:
        return Op("|", tuple(Atom(t) for t in request.TaskList))
    node = parse(text)

    def keyed(n):
        if isinstance(n, Atom):
            return Atom(int(str(n.key).lstrip("p")) if not isinstance(n.key, int) else n.key)
        return Op(n.kind, tuple(keyed(c) for c in n.children))

    return keyed(node)


def test_every_request_is_answered_without_errors(planned):
    name, scenario, world, record, run, bus = planned
    answered = record.answered(run)
    assert len(answered) == len(world.requests) >= 1
    for _request, response in answered:
        assert response.Info == [], f"{name}: {[kv.Value for kv in response.Info]}"
        assert response.MissionCommandList
    assert bus.faults == []
    errors = [s for s in record.statuses if s.StatusType == cmasi.ServiceStatusType.Error]
    assert errors == []


def test_required_tasks_assigned_and_order_held(planned):
    name, scenario, world, record, run, bus = planned
    assert len(record.summaries) == len(world.requests)
    for (request, response), summary in zip(record.answered(run), record.summaries, strict=True):
        assigned = {a.TaskID: a for a in summary.TaskList}
        node = _algebra(request)
        required = _required(node, set(assigned))
        assert sorted(required) == sorted(assigned), f"{name}: assigned {sorted(assigned)}"
        vehicles = set(request.EntityList) or set(world.states)
        assert {a.AssignedVehicle for a in summary.TaskList} <= vehicles
        for a in summary.TaskList:  # only eligible vehicles
            eligible = world.tasks[a.TaskID].EligibleEntities
            assert not eligible or a.AssignedVehicle in eligible
        # the assignment order (and so each vehicle's order) respects every sequence; like the
        # original, `.` across different vehicles is an order of assignment, not of time
        order = [a.TaskID for a in summary.TaskList]
        for seq in _sequences(node):
            child_of = {t: i for i, c in enumerate(seq.children) for t in _tasks(c)}
            steps = [child_of[t] for t in order if t in child_of]
            assert steps == sorted(steps), f"{name}: sequence {seq} broken by order {order}"
            for v in {a.AssignedVehicle for a in summary.TaskList}:
                mine = [
                    child_of[a.TaskID]
                    for a in summary.TaskList
                    if a.AssignedVehicle == v and a.TaskID in child_of
                ]
                assert mine == sorted(mine)
        # each vehicle's mission visits its tasks in the order the summary gives
        missions = {m.VehicleID: m for m in response.MissionCommandList}
        for v, m in missions.items():
            visited = []
            for w in flight_order(m):
                for t in w.AssociatedTasks:
                    if not visited or visited[-1] != t:
                        visited.append(t)
            planned_order = [a.TaskID for a in summary.TaskList if a.AssignedVehicle == v]
            assert visited == planned_order, f"{name}: vehicle {v} visits {visited}"


def test_routes_stay_in_keep_in_and_out_of_keep_out(planned):
    name, scenario, world, record, run, bus = planned
    frame = scenario.context.frame
    checked = 0
    for request, response in record.answered(run):
        if request.OperatingRegion == 0:
            continue
        for m in response.MissionCommandList:
            keep_in, keep_out = world.zones_for(request.OperatingRegion, m.VehicleID)
            allowed = unary_union([_true_shape(z, frame) for z in keep_in]) if keep_in else None
            forbidden = [(z.ZoneID, _true_shape(z, frame)) for z in keep_out]
            pts = [to_xy(frame, w) for w in flight_order(m)]
            for a, b in zip(pts, pts[1:], strict=False):
                if a == b:
                    continue
                for p in _samples(LineString([a, b])):
                    checked += 1
                    for zid, shape in forbidden:
                        assert not shape.contains(p), (
                            f"{name}: vehicle {m.VehicleID} in keep-out {zid}"
                        )
                    if allowed is not None:
                        assert allowed.buffer(0.5).contains(p), (
                            f"{name}: vehicle {m.VehicleID} left keep-in"
                        )
    if name != "02_WaterwaySearch":
        assert checked > 1000  # the samples were really taken


def test_waypoints_tagged_and_numbered_consistently(planned):
    name, scenario, world, record, run, bus = planned
    for (_request, response), summary in zip(record.answered(run), record.summaries, strict=True):
        for m in response.MissionCommandList:
            numbers = [w.Number for w in m.WaypointList]
            assert numbers == list(range(numbers[0], numbers[0] + len(numbers))), name
            assert m.FirstWaypoint == numbers[0]
            order = flight_order(m)
            assert [w.Number for w in order] == numbers  # the links visit every waypoint once
            assert order[-1].NextWaypoint == order[-1].Number  # the last one holds
            tasks = {a.TaskID for a in summary.TaskList if a.AssignedVehicle == m.VehicleID}
            tagged = {t for w in m.WaypointList for t in w.AssociatedTasks}
            assert tagged == tasks, f"{name}: vehicle {m.VehicleID} tags {tagged}, assigned {tasks}"
            assert all(w.Altitude > 0 and w.Speed > 0 for w in m.WaypointList)
