"""RoutePlannerVisibilityService and its geometry: zones, visibility paths, smoothing."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, box

from services.bus import Bus
from services.clock import Clock
from services.context import ScenarioContext
from services.geometry.frame import LocalFrame
from services.geometry.smoothing import smooth
from services.geometry.visibility import NoRoute, Route, VisibilityMap
from services.geometry.zones import boundary_polygon, circumscribed_circle, rectangle, zone_polygon
from services.messages import LmcpObject, cmasi, route, vehicles
from services.routing.visibility_planner import RoutePlannerVisibilityService, vehicle_params
from services.service import Service

FRAME = LocalFrame(45.0, -120.0)


class Probe(Service):
    """Stands in for a requester: records what it receives."""

    TYPE_NAME = "Probe"

    def __init__(self, *types: type[LmcpObject]):
        super().__init__(ScenarioContext(frame=FRAME))
        self.types = types or (route.RoutePlanResponse, cmasi.ServiceStatus)
        self.got: list[LmcpObject] = []

    def start(self) -> None:
        for t in self.types:
            self.on(t, self.got.append)

    def of(self, cls: type[LmcpObject]) -> list:
        return [m for m in self.got if isinstance(m, cls)]


def loc(east: float, north: float, alt: float = 100.0) -> cmasi.Location3D:
    lat, lon = FRAME.to_latlon(north, east)
    return cmasi.Location3D(Latitude=lat, Longitude=lon, Altitude=alt)


def xy(p: cmasi.Location3D) -> tuple[float, float]:
    n, e = FRAME.to_ne(p.Latitude, p.Longitude)
    return e, n


def rect_zone(cls, zid: int, east: float, north: float, w: float, h: float, rot: float = 0.0):
    return cls(
        ZoneID=zid,
        Boundary=cmasi.Rectangle(CenterPoint=loc(east, north), Width=w, Height=h, Rotation=rot),
    )


def air_config(vid: int, speed: float = 20.0, bank: float = 20.0) -> cmasi.AirVehicleConfiguration:
    return cmasi.AirVehicleConfiguration(
        ID=vid,
        NominalSpeed=speed,
        NominalFlightProfile=cmasi.FlightProfile(MaxBankAngle=bank, Airspeed=speed),
    )


def leg(rid: int, a: tuple[float, float], b: tuple[float, float]) -> route.RouteConstraints:
    return route.RouteConstraints(RouteID=rid, StartLocation=loc(*a), EndLocation=loc(*b))


@pytest.fixture
def world():
    """A bus with the planner, vehicle 1 (20 m/s), region 10: keep-in 4 km square around a
    200 m square keep-out centred on the origin."""
    bus = Bus(Clock())
    planner = RoutePlannerVisibilityService(ScenarioContext(frame=FRAME))
    planner.configure(MinimumWaypointSeparation_m="50", Clearance_m="1")  # hand-checked lengths
    bus.add(planner)
    probe = bus.add(Probe())
    for msg in (
        air_config(1),
        rect_zone(cmasi.KeepInZone, 1, 0, 0, 4000, 4000),
        rect_zone(cmasi.KeepOutZone, 2, 0, 0, 200, 200),
        cmasi.OperatingRegion(ID=10, KeepInAreas=[1], KeepOutAreas=[2]),
    ):
        bus.publish(msg, sender="scenario")
    bus.run_until_idle()
    return bus, probe


def ask(bus: Bus, probe: Probe, **fields) -> route.RoutePlanResponse:
    before = len(probe.of(route.RoutePlanResponse))
    probe.send(route.RoutePlanRequest(**fields), "AircraftPathPlanner")
    bus.run_until_idle()
    responses = probe.of(route.RoutePlanResponse)
    assert len(responses) == before + 1
    return responses[-1]


# -- zones ------------------------------------------------------------------------------------
def test_rectangle_rotation_is_clockwise_about_the_centre():
    r = rectangle(0, 0, 200, 100, 90.0)  # 200 m east-west, turned a quarter clockwise
    minx, miny, maxx, maxy = r.bounds
    assert (maxx - minx, maxy - miny) == pytest.approx((100, 200))
    r30 = rectangle(0, 0, 200, 0.001, 30.0)  # a thin east-west bar turned 30° clockwise
    east_end = max(r30.exterior.coords, key=lambda p: p[0])
    assert east_end[1] == pytest.approx(-100 * math.sin(math.radians(30)), abs=0.01)


def test_circle_is_circumscribed_and_padding_grows_keep_outs():
    poly = circumscribed_circle(0, 0, 500)
    ring = [
        (499.999 * math.sin(a), 499.999 * math.cos(a)) for a in np.linspace(0, 2 * math.pi, 721)
    ]
    assert all(poly.covers(Point(p)) for p in ring)
    assert poly.area < math.pi * 500**2 * 1.02
    zone = cmasi.KeepOutZone(
        ZoneID=1, Padding=50.0, Boundary=cmasi.Circle(CenterPoint=loc(0, 0), Radius=100)
    )
    grown = zone_polygon(zone, FRAME)
    assert grown.covers(Point(0, 149.9)) and not grown.covers(Point(0, 170))
    keep_in = cmasi.KeepInZone(ZoneID=2, Padding=50.0, Boundary=zone.Boundary)
    assert zone_polygon(keep_in, FRAME).area == pytest.approx(
        boundary_polygon(zone.Boundary, FRAME).area
    )


# -- geometry ---------------------------------------------------------------------------------
def test_path_goes_round_a_square_keep_out_with_known_length():
    vmap = VisibilityMap([box(-2000, -2000, 2000, 2000)], [box(-100, -100, 100, 100)], clearance=1)
    found = vmap.route((-300, 0), (300, 0))
    assert isinstance(found, Route)
    # round two corners of the square grown by the 1 m clearance: 2·|(199, 101)| + 202
    assert found.length == pytest.approx(2 * math.hypot(199, 101) + 202, abs=1e-6)
    assert len(found.points) == 4 and abs(found.points[1][1]) == pytest.approx(101)
    direct = vmap.route((-300, 500), (300, 500))
    assert direct.points == [(-300, 500), (300, 500)] and direct.length == pytest.approx(600)


def test_unreachable_points_give_reasons():
    vmap = VisibilityMap([box(0, 0, 1000, 1000)], [box(400, -10, 600, 1010)])
    assert "keep-out" in vmap.route((500, 500), (100, 100)).reason
    assert "keep-in" in vmap.route((100, 100), (2000, 100)).reason
    assert "not connected" in vmap.route((100, 100), (900, 100)).reason  # a wall cuts the region


def test_turn_radius_from_bank_angle():
    p = vehicle_params(air_config(1, speed=22.0, bank=20.0))
    assert p.turn_radius == pytest.approx(22.0**2 / (9.80665 * math.tan(math.radians(20))))
    assert p.turn_radius == pytest.approx(135.6, abs=0.1)
    ground = vehicles.GroundVehicleConfiguration(ID=2, NominalSpeed=5.0)
    assert vehicle_params(ground, offset=3.0).turn_radius == 3.0


def samples(points, step: float = 5.0) -> list[Point]:
    line = LineString(points)
    return [line.interpolate(d) for d in np.arange(0.0, line.length + step, step)]


@st.composite
def regions(draw):
    """A keep-in square with up to 8 rotated rectangle or circle keep-outs, and two points."""
    keep_outs = []
    for _ in range(draw(st.integers(1, 8))):
        cx, cy = draw(st.floats(-3000, 3000)), draw(st.floats(-3000, 3000))
        if draw(st.booleans()):
            w, h = draw(st.floats(50, 1200)), draw(st.floats(50, 1200))
            keep_outs.append(rectangle(cx, cy, w, h, draw(st.floats(0, 180))))
        else:
            keep_outs.append(circumscribed_circle(cx, cy, draw(st.floats(30, 600))))
    pts = [(draw(st.floats(-3900, 3900)), draw(st.floats(-3900, 3900))) for _ in range(2)]
    return keep_outs, pts


@settings(max_examples=40, derandomize=True, deadline=None, suppress_health_check=list(HealthCheck))
@given(regions())
def test_random_regions_routes_stay_in_free_space(case):
    keep_outs, (a, b) = case
    keep_in = box(-4000, -4000, 4000, 4000)
    vmap = VisibilityMap([keep_in], keep_outs, clearance=1.0)
    found = vmap.route(a, b)
    blocked = shapely.unary_union(keep_outs)
    if isinstance(found, NoRoute):
        assert (
            blocked.covers(Point(a)) or blocked.covers(Point(b)) or "not connected" in found.reason
        )
        return
    assert found.points[0] == pytest.approx(a) and found.points[-1] == pytest.approx(b)
    smoothed = smooth(found.points, 135.6, vmap.safe, spacing=50.0)
    for pts in (found.points, smoothed):
        for p in samples(pts)[1:-1]:
            assert not blocked.contains(p), f"{p} inside a keep-out"
            assert keep_in.covers(p), f"{p} outside the keep-in"


@settings(max_examples=30, derandomize=True, deadline=None, suppress_health_check=list(HealthCheck))
@given(regions())
def test_corner_distances_are_the_graphs_shortest_paths(case):
    """The numpy all-pairs distances equal networkx's Dijkstra over the same visibility graph,
    and each corner's neighbour list is its row of the graph."""
    import networkx as nx

    keep_outs, _ = case
    vmap = VisibilityMap([box(-4000, -4000, 4000, 4000)], keep_outs, clearance=1.0)
    n = len(vmap.nodes.xy)
    graph = nx.Graph()
    graph.add_nodes_from(range(n))
    i, j = np.nonzero(np.triu(np.isfinite(vmap.weights), k=1))
    edges = zip(i.tolist(), j.tolist(), vmap.weights[i, j].tolist(), strict=True)
    graph.add_weighted_edges_from(edges)
    assert vmap.edge_count == graph.number_of_edges()
    for src, lengths in nx.all_pairs_dijkstra_path_length(graph):
        row = np.full(n, np.inf)
        row[list(lengths)] = list(lengths.values())
        np.testing.assert_allclose(vmap.dist[src], row, rtol=1e-12, atol=1e-9)
    for u in range(n):
        assert sorted(vmap._adj[u][0].tolist()) == sorted(graph[u])


def test_smoothing_rounds_a_free_corner_and_keeps_a_tight_one():
    pts = [(0.0, 0.0), (1000.0, 0.0), (1000.0, 1000.0)]
    rounded = smooth(pts, 100.0, lambda _pts: True, spacing=20.0)
    assert len(rounded) > 5 and rounded[0] == pts[0] and rounded[-1] == pts[-1]
    assert min(math.dist(p, (900.0, 100.0)) for p in rounded[1:-1]) == pytest.approx(100.0)
    kept = smooth(pts, 100.0, lambda _pts: False, spacing=20.0)
    assert kept == pts


# -- the service ------------------------------------------------------------------------------
def test_service_answers_round_the_square_with_cost_and_waypoints(world):
    bus, probe = world
    resp = ask(
        bus,
        probe,
        RequestID=7,
        VehicleID=1,
        OperatingRegion=10,
        IsCostOnlyRequest=False,
        RouteRequests=[leg(1, (-300, 0), (300, 0)), leg(2, (-300, 500), (300, 500))],
    )
    assert resp.ResponseID == 7 and resp.VehicleID == 1 and resp.OperatingRegion == 10
    round_corner, straight = resp.RouteResponses
    expected_m = 2 * math.hypot(199, 101) + 202
    assert abs(round_corner.RouteCost - expected_m / 20.0 * 1000) <= 50  # within a metre
    assert straight.RouteCost == pytest.approx(30000, abs=1)
    wps = [xy(w) for w in round_corner.Waypoints]
    assert wps[0] == pytest.approx((-300, 0), abs=0.01) and wps[-1] == pytest.approx(
        (300, 0), abs=0.01
    )
    square = box(-100, -100, 100, 100)
    assert all(not square.contains(p) for p in samples(wps))
    assert all(w.Altitude == 100.0 for w in round_corner.Waypoints)
    assert bus.faults == []


def test_cost_only_has_no_waypoints(world):
    bus, probe = world
    resp = ask(
        bus,
        probe,
        RequestID=1,
        VehicleID=1,
        OperatingRegion=10,
        IsCostOnlyRequest=True,
        RouteRequests=[leg(5, (-300, 0), (300, 0))],
    )
    assert resp.RouteResponses[0].RouteCost > 0 and resp.RouteResponses[0].Waypoints == []


def test_unreachable_legs_are_negative_and_the_rest_answered(world):
    bus, probe = world
    resp = ask(
        bus,
        probe,
        RequestID=2,
        VehicleID=1,
        OperatingRegion=10,
        RouteRequests=[
            leg(1, (0, 0), (500, 500)),  # starts inside the keep-out
            leg(2, (500, 500), (5000, 0)),  # ends outside the keep-in
            leg(3, (-300, 0), (300, 0)),
        ],
    )
    costs = [p.RouteCost for p in resp.RouteResponses]
    assert costs[0] < 0 and costs[1] < 0 and costs[2] > 0
    assert "keep-out" in resp.RouteResponses[0].RouteError[0].Value
    assert "keep-in" in resp.RouteResponses[1].RouteError[0].Value
    assert bus.faults == []


def test_malformed_requests_report_and_service_keeps_serving(world):
    bus, probe = world
    bus.publish(air_config(9, speed=0.0), sender="scenario")
    bus.run_until_idle()
    cases = [
        (42, 10, "unknown vehicle 42"),
        (1, 99, "unknown operating region 99"),
        (9, 10, "NominalSpeed 0"),
    ]
    for i, (vid, region, text) in enumerate(cases):
        resp = ask(
            bus,
            probe,
            RequestID=100 + i,
            VehicleID=vid,
            OperatingRegion=region,
            RouteRequests=[leg(1, (-300, 0), (300, 0))],
        )
        assert resp.RouteResponses[0].RouteCost == -1
        status = probe.of(cmasi.ServiceStatus)[-1]
        assert status.StatusType == cmasi.ServiceStatusType.Error and text in status.Info[0].Value
    good = ask(
        bus,
        probe,
        RequestID=200,
        VehicleID=1,
        OperatingRegion=10,
        RouteRequests=[leg(1, (-300, 0), (300, 0))],
    )
    assert good.RouteResponses[0].RouteCost > 0
    assert bus.faults == []


def test_zone_arriving_after_its_region_is_applied(world):
    bus, probe = world
    bus.publish(cmasi.OperatingRegion(ID=11, KeepInAreas=[1], KeepOutAreas=[2, 3]), sender="s")
    bus.run_until_idle()
    missing = ask(
        bus,
        probe,
        RequestID=1,
        VehicleID=1,
        OperatingRegion=11,
        RouteRequests=[leg(1, (-300, 500), (300, 500))],
    )
    assert missing.RouteResponses[0].RouteCost == -1
    assert "keep-out zone 3 not received" in probe.of(cmasi.ServiceStatus)[-1].Info[0].Value
    bus.publish(rect_zone(cmasi.KeepOutZone, 3, 0, 500, 100, 100), sender="s")
    bus.run_until_idle()
    resp = ask(
        bus,
        probe,
        RequestID=2,
        VehicleID=1,
        OperatingRegion=11,
        RouteRequests=[leg(1, (-300, 500), (300, 500))],
    )
    assert resp.RouteResponses[0].RouteCost > 30000  # now goes round zone 3
    assert bus.faults == []


def test_ground_vehicles_are_left_to_the_road_planner(world):
    bus, probe = world
    bus.publish(vehicles.GroundVehicleConfiguration(ID=5, NominalSpeed=5.0), sender="s")
    bus.run_until_idle()
    probe.publish(
        route.RoutePlanRequest(
            RequestID=3,
            VehicleID=5,
            OperatingRegion=10,
            RouteRequests=[leg(1, (-300, 0), (300, 0))],
        )
    )
    bus.run_until_idle()
    assert probe.of(route.RoutePlanResponse) == [] and bus.faults == []
