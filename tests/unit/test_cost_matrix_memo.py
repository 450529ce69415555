"""The planner remembers the lengths of small cost-only requests (the same task legs come
for every vehicle): a repeat is answered the same at each vehicle's speed, and a zone that
changes the region's map is never answered from the old map."""

from __future__ import annotations

from services.messages import cmasi
from services.routing.visibility_planner import RoutePlannerVisibilityService
from tests.unit.test_routing_visibility import air_config, ask, leg, rect_zone, world  # noqa: F401

LEGS = [leg(1, (-300, 500), (300, 500)), leg(2, (-300, 0), (300, 0)), leg(3, (0, -900), (0, 900))]


def _costs(bus, probe, rid: int, vehicle: int) -> list[int]:
    resp = ask(bus, probe, RequestID=rid, VehicleID=vehicle, OperatingRegion=10,
               IsCostOnlyRequest=True, RouteRequests=LEGS)  # fmt: skip
    return [p.RouteCost for p in resp.RouteResponses]


def test_a_repeated_request_gets_the_same_answer_at_each_vehicles_speed(world):  # noqa: F811
    bus, probe = world
    bus.publish(air_config(2, speed=40.0), sender="scenario")
    bus.run_until_idle()
    first = _costs(bus, probe, 1, 1)
    assert _costs(bus, probe, 2, 1) == first
    (planner,) = [s for s in bus.services.values() if isinstance(s, RoutePlannerVisibilityService)]
    assert len(planner._memo) == 1  # the repeat came from memory
    assert all(abs(b - a / 2) <= 1 for a, b in zip(first, _costs(bus, probe, 3, 2), strict=True))
    assert first[0] < first[1]  # the leg at north 500 passes clear of the keep-out; at 0 not
    assert bus.faults == []


def test_a_new_zone_of_the_region_is_not_answered_from_memory(world):  # noqa: F811
    bus, probe = world
    before = _costs(bus, probe, 1, 1)
    bus.publish(rect_zone(cmasi.KeepOutZone, 2, 0, 500, 100, 100), sender="scenario")
    bus.run_until_idle()  # zone 2 moved onto the first leg (and off the other two)
    after = _costs(bus, probe, 2, 1)
    assert after[0] > before[0] and after[1] < before[1]
    assert bus.faults == []
