"""CommRelayTask (§9): the midpoint of the radio tower and the supported point, who may relay,
and re-planning as the supported entity moves."""

import math

import pytest

from services.messages import cmasi, impact, uxtask
from services.service import SERVICE_TYPES
from services.tasks.comm_relay import CommRelayTaskService
from tests.unit.dynamic_support import (
    air_state,
    errors,
    put_on_task,
    request_options,
    start_dynamic,
    warnings,
)
from tests.unit.tasks_support import air_vehicle, loc, ne

TASK = 28
TOWER = 21
SUPPORTED = 9


def tower_config(north=0.0, east=-4000.0):
    return impact.RadioTowerConfiguration(ID=TOWER, Position=loc(north, east, 30.0))


def tower_state(north, east):
    return impact.RadioTowerState(ID=TOWER, Location=loc(north, east, 30.0))


def setup(supported=SUPPORTED, destination=None, with_tower_state=True, eligible=()):
    task = impact.CommRelayTask(
        TaskID=TASK,
        SupportedEntityID=supported,
        DestinationLocation=destination,
        TowerID=TOWER,
        EligibleEntities=list(eligible),
    )
    configs = [air_vehicle(1, alt=650.0), air_vehicle(2), air_vehicle(SUPPORTED), tower_config()]
    states = [air_state(1), air_state(2, 0.0, 300.0), air_state(SUPPORTED, 4000.0, 4000.0)]
    if with_tower_state:
        states.append(tower_state(0.0, -2000.0))
    return start_dynamic(CommRelayTaskService, task, configs, states)


def test_midpoint_of_tower_state_and_supported_entity_at_nominal_altitude():
    bus, svc, _, rec, _ = setup()
    tpo = request_options(bus, rec, TASK, ())  # every known vehicle
    # quirk fix: neither the tower nor the supported entity relay for themselves
    assert [o.EligibleEntities for o in tpo.Options] == [[1], [2]]
    assert [o.OptionID for o in tpo.Options] == [1, 2]
    assert tpo.Composition == "+(p1 p2)"
    assert ne(tpo.Options[0].StartLocation) == pytest.approx((2000.0, 1000.0), abs=0.01)
    assert tpo.Options[0].StartLocation.Altitude == 650.0
    assert tpo.Options[1].StartLocation.Altitude == 500.0
    assert errors(rec) == [] and bus.faults == []


def test_tower_position_from_its_configuration_without_a_state():
    bus, _, _, rec, _ = setup(with_tower_state=False)
    tpo = request_options(bus, rec, TASK, (1,))
    assert ne(tpo.Options[0].StartLocation) == pytest.approx((2000.0, 0.0), abs=0.01)


def test_destination_location_when_no_supported_entity():
    bus, _, _, rec, _ = setup(supported=0, destination=loc(-3000.0, -2000.0))
    tpo = request_options(bus, rec, TASK, (1, SUPPORTED))
    assert [o.EligibleEntities for o in tpo.Options] == [[1], [SUPPORTED]]
    assert ne(tpo.Options[0].StartLocation) == pytest.approx((-1500.0, -2000.0), abs=0.01)


def test_no_supported_point_means_the_vehicle_stays_where_it_is():
    bus, _, _, rec, _ = setup(supported=0, destination=None)
    assert any("no DestinationLocation" in w for w in warnings(rec))
    tpo = request_options(bus, rec, TASK, (2,))
    assert ne(tpo.Options[0].StartLocation) == pytest.approx((0.0, 300.0), abs=0.01)


def test_relay_point_follows_the_supported_entity():
    bus, svc, planner, rec, missions = setup()
    put_on_task(bus, rec, TASK, 1, 1, (1,))
    bus.clock.set_now(1000)
    bus.publish(air_state(1, tasks=[TASK], wp=1))
    bus.run_until_idle()
    bus.clock.set_now(4000)
    bus.publish(air_state(SUPPORTED, 4000.0, 8000.0))  # the relay point moves 2 km east
    bus.publish(air_state(1, tasks=[TASK], wp=1))
    bus.run_until_idle()
    assert svc.replans == 1
    (mission,) = missions.of(cmasi.MissionCommand)
    end = ne(mission.WaypointList[-1])
    assert math.dist(end, (2000.0, 3000.0)) < 0.01
    assert mission.WaypointList[-1].Altitude == 650.0
    assert len(rec.of(uxtask.TaskActive)) == 1 and rec.of(uxtask.TaskComplete) == []
    assert errors(rec) == [] and bus.faults == []


def test_registered_under_both_names():
    assert SERVICE_TYPES["CommRelayTaskService"] is CommRelayTaskService
    assert SERVICE_TYPES["afrl.impact.CommRelayTask"] is CommRelayTaskService
