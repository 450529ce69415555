"""CordonTask and the road planner's egress nodes: which nodes close a circle on the test road
map, the ordered-selection composition (without repeated options, over the eligible vehicles:
quirks fixed), ground implementation along the roads, and the timeout when nobody answers."""

import pytest

from services.assignment.algebra import TaskComposition, atoms, mission_formula, parse
from services.bus import Bus
from services.clock import Clock
from services.context import ScenarioContext
from services.messages import cmasi, impact, route, uxtask, vehicles
from services.service import ConfigError
from services.tasks.cordon import CordonTaskService, ordered_selections
from tests.unit.group_tasks_support import errors, ground_vehicle, road_planner, state
from tests.unit.tasks_support import (
    FRAME,
    Recorder,
    implementation_request,
    loc,
    ne,
    plan_options,
    start_task,
    unique_request,
)

# the test road map (tests/data/roads.osm), (north, east): a 500 m grid from node 1 at (0, 0)
NODE = {1: (0, 0), 2: (0, 500), 3: (0, 1000), 4: (500, 0), 5: (500, 500), 6: (500, 1000)}
NODE[31] = (0, 1500)  # the end of the one-way stub east of node 3


def egress(centre_ne, radius, osm="roads.osm"):
    ctx = ScenarioContext(frame=FRAME)
    bus = Bus(Clock())
    bus.add(road_planner(ctx, osm))
    rec = bus.add(Recorder(ctx, route.EgressRouteResponse, cmasi.ServiceStatus))
    rec.publish(
        route.EgressRouteRequest(RequestID=36, StartLocation=loc(*centre_ne), Radius=radius)
    )
    bus.run_until_idle()
    (resp,) = rec.of(route.EgressRouteResponse)  # replied to the requester
    assert resp.ResponseID == 36
    nodes = [ne(p) for p in resp.NodeLocations]
    return nodes, resp.Headings, rec


def near(points):
    return [pytest.approx(p, abs=0.01) for p in points]


def test_egress_nodes_are_the_first_nodes_outside_on_each_road_out():
    # round node 5: the middle street leaves east and west (no north-south street there)
    nodes, headings, rec = egress(NODE[5], 100.0)
    assert nodes == near([NODE[6], NODE[4]])
    assert headings == pytest.approx([90.0, 270.0])  # bearings from the centre, clockwise
    # round the south-west corner: north and east
    nodes, headings, _ = egress(NODE[1], 100.0)
    assert nodes == near([NODE[4], NODE[2]]) and headings == pytest.approx([0.0, 90.0])
    assert errors(rec) == []


def test_a_road_through_the_circle_between_two_nodes_leaves_both_ways():
    nodes, _, _ = egress((500.0, 250.0), 100.0)  # mid-block on the middle street: no node inside
    assert nodes == near([NODE[5], NODE[4]])


def test_one_way_streets_only_count_in_their_direction():
    # node 3: the one-way stub leads out east to 31, and the two-way streets north and west
    nodes, headings, _ = egress(NODE[3], 100.0)
    assert nodes == near([NODE[6], NODE[31], NODE[2]])
    assert headings == pytest.approx([0.0, 90.0, 270.0])
    # node 31: the only road there comes in one way, so there is no way out
    assert egress(NODE[31], 100.0)[0] == []


def test_egress_without_a_road_map_is_answered_empty_with_an_error():
    nodes, _, rec = egress(NODE[5], 100.0, osm="no_such_file.osm")
    assert nodes == []
    assert any("EgressRouteRequest 36" in e and "no_such_file.osm" in e for e in errors(rec))


def test_road_points_follow_the_drive_and_report_unconnected_ends():
    ctx = ScenarioContext(frame=FRAME)
    bus = Bus(Clock())
    bus.add(road_planner(ctx))
    for c in (ground_vehicle(5),):
        bus.publish(c)
    rec = bus.add(Recorder(ctx, route.RoadPointsResponse, cmasi.ServiceStatus))
    rec.publish(
        route.RoadPointsRequest(
            RequestID=4,
            RoadPointsRequests=[
                route.RoadPointsConstraints(
                    RoadPointsID=1, StartLocation=loc(-30, 500), EndLocation=loc(1000, 500)
                ),
                route.RoadPointsConstraints(
                    RoadPointsID=2, StartLocation=loc(0, 0), EndLocation=loc(3010, 3200)
                ),
            ],
        )
    )
    bus.run_until_idle()
    (resp,) = rec.of(route.RoadPointsResponse)
    assert resp.ResponseID == 4
    first, second = resp.RoadPointsResponses
    pts = [ne(p) for p in first.Line]
    assert first.LineID == 1 and pts[0] == pytest.approx((-30, 500), abs=0.01)
    assert pts[-1] == pytest.approx((1000, 500), abs=0.01)
    # round the missing middle street: down the west or east side
    assert pts[1] == pytest.approx((0, 500), abs=0.01) and len(pts) == 7
    assert second.LineID == 2 and second.Line == []
    assert any("RoadPointsRequest 4: no road points for [2]" in e for e in errors(rec))


def test_ordered_selections_as_the_original_enumerates_them():
    # §10's example: vehicles 13, 14 and three nodes
    assert ordered_selections([13, 14], 3) == [
        [(13, 0), (14, 1)],
        [(13, 1), (14, 0)],
        [(13, 0), (14, 2)],
        [(13, 2), (14, 0)],
        [(13, 1), (14, 2)],
        [(13, 2), (14, 1)],
    ]
    # more vehicles than nodes: each ordered choice of vehicles, the i-th to node i
    assert ordered_selections([1, 2, 3], 2)[:3] == [
        [(1, 0), (2, 1)],
        [(2, 0), (1, 1)],
        [(1, 0), (3, 1)],
    ]
    assert len(ordered_selections([1, 2, 3], 2)) == 6
    assert len(ordered_selections([1, 2, 3, 4], 6)) == 64  # 360, capped
    assert ordered_selections([], 3) == [] and ordered_selections([1], 0) == []


def cordon(centre=NODE[3], radius=100.0, eligible=()):
    return impact.CordonTask(
        TaskID=36, CordonLocation=loc(*centre), StandoffDistance=radius, EligibleEntities=eligible
    )


def setup(task, vehicle_ids=(61, 62), planner=True):
    configs = [ground_vehicle(v) for v in vehicle_ids]
    states = [state(v, 0.0, 0.0, cls=vehicles.GroundVehicleState) for v in vehicle_ids]
    before = [road_planner] if planner else []
    return start_task(CordonTaskService, task, configs, extra=states, before=before)


def check_formula(tpo):
    ids = tuple(o.OptionID for o in tpo.Options)
    root = mission_formula("", [36], {36: TaskComposition(tpo.Composition, ids)})
    assert sorted(a.key[1] for a in atoms(root)) == sorted(ids)  # each option exactly once


def test_two_vehicles_three_nodes_each_alternative_sends_both_to_distinct_nodes():
    bus, svc, _, rec = setup(cordon())
    tpo = plan_options(bus, rec, 36, entities=(61, 62))
    assert tpo.Composition == (
        "+(.(p10 p11) .(p12 p13) .(p14 p15) .(p16 p17) .(p18 p19) .(p20 p21))"
    )
    check_formula(tpo)
    by_id = {o.OptionID: o for o in tpo.Options}
    nodes = [NODE[6], NODE[31], NODE[2]]  # egress order: north, east, west
    # §10's ordered selections: (1,2) (2,1) (1,3) (3,1) (2,3) (3,2)
    expected = [(0, 1), (1, 0), (0, 2), (2, 0), (1, 2), (2, 1)]
    for alt, (a, b) in zip(parse(tpo.Composition).children, expected, strict=True):
        first, second = (by_id[atom.key] for atom in alt.children)
        assert first.EligibleEntities == [61] and second.EligibleEntities == [62]
        assert ne(first.StartLocation) == pytest.approx(nodes[a], abs=0.01)
        assert ne(second.StartLocation) == pytest.approx(nodes[b], abs=0.01)
    for o in tpo.Options:
        assert (o.StartHeading, o.EndHeading, o.Cost) == (0.0, 0.0, 0)
        assert o.StartLocation == o.EndLocation
    assert not svc.busy() and errors(rec) == [] and bus.faults == []


def test_composition_is_over_the_eligible_vehicles_not_the_entity_list():
    bus, _, _, rec = setup(cordon(eligible=[61]))
    tpo = plan_options(bus, rec, 36, entities=(61, 62))
    assert tpo.Composition == "+(.(p10) .(p11) .(p12))"
    assert all(o.EligibleEntities == [61] for o in tpo.Options)


def test_more_vehicles_than_nodes_leaves_one_at_home_in_each_alternative():
    bus, _, _, rec = setup(cordon(centre=NODE[5]), vehicle_ids=(61, 62, 63))
    tpo = plan_options(bus, rec, 36, entities=(61, 62, 63))
    alternatives = parse(tpo.Composition).children
    assert len(alternatives) == 6 and all(len(a.children) == 2 for a in alternatives)
    check_formula(tpo)


def test_implementation_drives_the_roads_to_the_node_and_tags_the_arrival():
    bus, _, planner, rec = setup(cordon())
    plan_options(bus, rec, 36, entities=(61, 62))
    bus.publish(implementation_request(36, 10, 61, (0.0, 0.0), 0.0, first_wp=3))
    bus.run_until_idle()
    (resp,) = rec.of(uxtask.TaskImplementationResponse)
    assert planner.requests == []  # a ground vehicle: the road planner's
    wps = resp.TaskWaypoints
    pts = [ne(w) for w in wps]
    # node 1 → along a side of the block → node 6, then the untagged terminal copy
    assert pts[0] == pytest.approx(NODE[1], abs=0.01)
    assert pts[-2] == pytest.approx(NODE[6], abs=0.01) and pts[-1] == pts[-2]
    assert pts[1:3] in (near([NODE[2], NODE[3]]), near([NODE[4], NODE[5]]))
    assert [w.Number for w in wps] == [3, 4, 5, 6, 7]
    assert [w.NextWaypoint for w in wps] == [4, 5, 6, 7, 7]
    assert [w.AssociatedTasks for w in wps] == [[], [], [], [36], []]
    assert all(w.Speed == 10.0 for w in wps)
    assert resp.FinalTime == pytest.approx(1500 / 10.0 * 1000, abs=2)  # 1500 m at 10 m/s
    assert errors(rec) == [] and bus.faults == []


def test_no_road_planner_times_out_with_an_error_and_no_options():
    bus, svc, _, rec = setup(cordon(), planner=False)
    bus.publish(unique_request(1, [36], [61, 62]))
    bus.run_until_idle()
    assert rec.of(uxtask.TaskPlanOptions) == [] and svc.busy()
    bus.run_until(2999)
    assert rec.of(uxtask.TaskPlanOptions) == []
    bus.run_until(3000)
    (tpo,) = rec.of(uxtask.TaskPlanOptions)
    assert tpo.Options == [] and tpo.Composition == "" and tpo.CorrespondingAutomationRequestID == 1
    assert any("no EgressRouteResponse 36 within 3000 ms" in e for e in errors(rec))
    assert not svc.busy()
    # a late answer changes nothing
    bus.publish(route.EgressRouteResponse(ResponseID=36, NodeLocations=[loc(*NODE[6])]))
    bus.run_until(10_000)
    assert len(rec.of(uxtask.TaskPlanOptions)) == 1 and bus.faults == []


def test_a_new_request_restarts_the_wait():
    bus, _, _, rec = setup(cordon(), planner=False)
    bus.publish(unique_request(1, [36], [61, 62]))
    bus.run_until(1000)
    bus.publish(unique_request(2, [36], [61]))
    bus.run_until(3500)
    assert rec.of(uxtask.TaskPlanOptions) == []  # the first request's timer is gone
    bus.run_until(4000)
    assert [t.CorrespondingAutomationRequestID for t in rec.of(uxtask.TaskPlanOptions)] == [2]


def test_egress_timeout_is_a_task_option():
    configs = [ground_vehicle(61)]
    bus, _, _, rec = start_task(
        CordonTaskService, cordon(), configs, options={"EgressTimeout_ms": "500"}
    )
    bus.publish(unique_request(1, [36], [61]))
    bus.run_until(500)
    assert len(rec.of(uxtask.TaskPlanOptions)) == 1


def test_no_road_out_of_the_circle_is_an_error_and_no_options():
    bus, _, _, rec = setup(cordon(centre=NODE[31]))
    tpo = plan_options(bus, rec, 36, entities=(61, 62))
    assert tpo.Options == [] and tpo.Composition == ""
    assert any("no road leaves the 100 m cordon circle" in e for e in errors(rec))


def test_cordon_needs_a_location_and_a_radius():
    with pytest.raises(ConfigError, match="no CordonLocation"):
        CordonTaskService(task=impact.CordonTask(TaskID=1)).configure()
    with pytest.raises(ConfigError, match="circle is empty"):
        CordonTaskService(task=cordon(radius=0.0)).configure()


@pytest.mark.parametrize("raw", ["soon", "inf"])
def test_a_bad_egress_timeout_falls_back_to_3_s_with_a_warning(raw):
    configs = [ground_vehicle(61)]
    bus, _, _, rec = start_task(
        CordonTaskService, cordon(), configs, options={"EgressTimeout_ms": raw}
    )
    bus.publish(unique_request(1, [36], [61]))
    bus.run_until(2999)
    assert rec.of(uxtask.TaskPlanOptions) == []
    bus.run_until(3000)
    assert len(rec.of(uxtask.TaskPlanOptions)) == 1 and bus.faults == []
    warnings = [s.Info[0].Value for s in rec.of(cmasi.ServiceStatus)]
    assert any(f"EgressTimeout_ms '{raw}' is not a number" in w for w in warnings)
