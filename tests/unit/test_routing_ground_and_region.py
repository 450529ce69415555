"""OsmPlannerService on a hand-made road network, and OperatingRegionStateService."""

from __future__ import annotations

from pathlib import Path

import pytest

from services.bus import Bus
from services.clock import Clock
from services.context import ScenarioContext
from services.messages import cmasi, route, vehicles
from services.routing.osm_planner import OsmPlannerService
from services.routing.region_state import OperatingRegionStateService
from tests.unit.test_routing_visibility import FRAME, Probe, air_config, leg, rect_zone, xy

DATA = Path(__file__).resolve().parents[1] / "data"


def road_world(osm_file: str = "roads.osm") -> tuple[Bus, Probe]:
    bus = Bus(Clock())
    planner = OsmPlannerService(ScenarioContext(frame=FRAME, base_dir=DATA))
    planner.configure(OsmFile=osm_file)
    bus.add(planner)
    probe = bus.add(Probe())
    bus.publish(vehicles.GroundVehicleConfiguration(ID=5, NominalSpeed=5.0), sender="s")
    bus.publish(vehicles.GroundVehicleConfiguration(ID=6, NominalSpeed=0.0), sender="s")
    bus.publish(air_config(1), sender="s")
    bus.run_until_idle()
    return bus, probe


def ask_ground(bus: Bus, probe: Probe, vid: int, legs, cost_only: bool = True):
    probe.send(
        route.RoutePlanRequest(
            RequestID=9, VehicleID=vid, RouteRequests=legs, IsCostOnlyRequest=cost_only
        ),
        "GroundPathPlanner",
    )
    bus.run_until_idle()
    return probe.of(route.RoutePlanResponse)[-1]


def test_road_route_detours_round_the_missing_street():
    bus, probe = road_world()
    # from 30 m south of the middle of the south street to the middle of the north street:
    # the middle north-south street is missing, so 30 + 500 + 1000 + 500 m
    resp = ask_ground(bus, probe, 5, [leg(1, (500, -30), (500, 1000))], cost_only=False)
    plan = resp.RouteResponses[0]
    assert plan.RouteCost == pytest.approx((30 + 2000) / 5.0 * 1000, abs=2)
    pts = [xy(w) for w in plan.Waypoints]
    assert pts[0] == pytest.approx((500, -30), abs=0.01)
    assert pts[-1] == pytest.approx((500, 1000), abs=0.01)
    assert [w.Number for w in plan.Waypoints] == list(range(1, len(pts) + 1))
    assert plan.Waypoints[-1].NextWaypoint == plan.Waypoints[-1].Number
    assert all(w.TurnType == cmasi.TurnType.FlyOver and w.Speed == 5.0 for w in plan.Waypoints)
    assert bus.faults == []


def test_buildings_are_not_roads_and_one_way_streets_are_one_way():
    bus, probe = road_world()
    resp = ask_ground(
        bus,
        probe,
        5,
        [
            leg(1, (0, 0), (1000, 1000)),  # the building's diagonal would be 1414 m
            leg(2, (1000, 0), (1500, 0)),  # along the one-way stub
            leg(3, (1500, 0), (1000, 0)),  # against it: no road back
            leg(4, (0, 0), (3200, 3010)),  # to the unconnected road
        ],
    )
    costs = [p.RouteCost for p in resp.RouteResponses]
    assert costs[0] == pytest.approx(2000 / 5 * 1000, abs=2)
    assert costs[1] == pytest.approx(500 / 5 * 1000, abs=2)
    assert costs[2] < 0 and costs[3] < 0
    assert "not connected" in resp.RouteResponses[3].RouteError[0].Value


def test_ground_planner_errors_and_keeps_serving():
    bus, probe = road_world()
    for vid, text in ((77, "unknown ground vehicle 77"), (6, "NominalSpeed 0")):
        resp = ask_ground(bus, probe, vid, [leg(1, (0, 0), (500, 0))])
        assert resp.RouteResponses[0].RouteCost == -1
        assert text in probe.of(cmasi.ServiceStatus)[-1].Info[0].Value
    # an aircraft request broadcast to every planner is not the road planner's business
    n = len(probe.of(route.RoutePlanResponse))
    probe.publish(route.RoutePlanRequest(RequestID=3, VehicleID=1, RouteRequests=[]))
    bus.run_until_idle()
    assert len(probe.of(route.RoutePlanResponse)) == n
    assert ask_ground(bus, probe, 5, [leg(1, (0, 0), (500, 0))]).RouteResponses[0].RouteCost > 0
    assert bus.faults == []


def test_missing_osm_file_is_reported():
    bus, probe = road_world("no_such_file.osm")
    resp = ask_ground(bus, probe, 5, [leg(1, (0, 0), (500, 0))])
    assert resp.RouteResponses[0].RouteCost == -1
    assert "no_such_file.osm" in resp.RouteResponses[0].RouteError[0].Value
    assert bus.faults == []


def test_region_state_tracks_zones_and_pads_keep_outs():
    bus = Bus(Clock())
    svc = OperatingRegionStateService(ScenarioContext(frame=FRAME))
    svc.configure(AdditionalPadding="25")
    bus.add(svc)
    probe = bus.add(Probe(cmasi.OperatingRegion, cmasi.KeepOutZone))
    bus.publish(rect_zone(cmasi.KeepInZone, 1, 0, 0, 4000, 4000), sender="s")
    bus.publish(rect_zone(cmasi.KeepOutZone, 2, 0, 0, 200, 200), sender="s")
    bus.publish(rect_zone(cmasi.KeepOutZone, 3, 900, 0, 200, 200), sender="s")
    bus.run_until_idle()
    region = probe.of(cmasi.OperatingRegion)[-1]
    assert (region.ID, region.KeepInAreas, region.KeepOutAreas) == (0, [1], [2, 3])
    padded = [z for z in probe.of(cmasi.KeepOutZone) if z.Padding > 0]  # not the originals
    assert [(z.ZoneID, z.Padding) for z in padded] == [(2, 25.0), (3, 25.0)]
    gone = rect_zone(cmasi.KeepOutZone, 2, 0, 0, 200, 200)
    gone.StartTime = gone.EndTime = -1
    bus.publish(gone, sender="s")
    bus.publish(cmasi.RemoveZones(ZoneList=[1]), sender="s")
    bus.run_until_idle()
    regions = probe.of(cmasi.OperatingRegion)
    assert [(r.KeepInAreas, r.KeepOutAreas) for r in regions[-2:]] == [([1], [3]), ([], [3])]
    assert bus.faults == []
