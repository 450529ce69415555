"""Write the task scenarios of tests/scenarios/tasks/: one per OpenUxAS task type, and a mixed
one flown end to end.

    python -m tools.gen_task_scenarios [--out DIR] [--check]

Each scenario is an OpenUxAS cfg plus MessagesToSend, laid out in local metres (north, east)
about one origin and written through the message model, so the files are exactly what OpenUxAS
reads. They are ours (not copies of OpenUxAS examples): every IMPACT and UXTASK task type, its
points/lines/areas of interest, moving targets (vehicles no request names), ground vehicles on a
road map for the cordon, a radio tower for the relay.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

from services.messages import LmcpObject, cmasi, impact, uxtask
from tools.generated import generator_main
from tools.scenario_parts import Scenario
from tools.scenario_parts import render as render_scenarios
from tools.task_scenario_world import (
    ALTITUDE,
    SPEED,
    aircraft,
    airspace,
    course_waypoints,
    ground_vehicle,
    loc,
    request,
    road_grid_osm,
    square,
    target_course,
    target_vehicle,
)

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "tests" / "scenarios" / "tasks"
# -- the scenarios ------------------------------------------------------------------------------


def impact_point() -> Scenario:
    poi = impact.PointOfInterest(PointID=7, Location=loc(2000, 2000), PointLabel="hut")
    loiter_in_hill = cmasi.LoiterAction(
        LoiterType=cmasi.LoiterType.Circular,
        Radius=150.0,
        Direction=cmasi.LoiterDirection.Clockwise,
        Duration=60000,
        Airspeed=SPEED,
        Location=loc(1500, -1400),  # inside the hill: MoveOut takes it out
    )
    return Scenario(
        "impact_point",
        "ImpactPointSearch: at a point of interest with a standoff, and at a loiter point "
        "inside a keep-out zone.",
        [
            *aircraft(1, -3000, -1000, 0.0),
            *aircraft(2, -3000, 1000, 0.0),
            *airspace(),
            poi,
            impact.ImpactPointSearchTask(
                TaskID=11, Label="hut", SearchLocationID=7, StandoffDistance=400.0
            ),
            impact.ImpactPointSearchTask(
                TaskID=12,
                Label="ridge",
                SearchLocation=loc(1500, -1400),
                StandoffDistance=0.0,
                DesiredAction=loiter_in_hill,
            ),
            request([1, 2], [11, 12]),
        ],
    )


def _wadi() -> list[LmcpObject]:
    """A line of interest and its ImpactLineSearch (task 21)."""
    line = impact.LineOfInterest(
        LineID=8, Line=[loc(-1000, -3500), loc(0, -2500), loc(500, -3500)], LineLabel="wadi"
    )
    return [line, impact.ImpactLineSearchTask(TaskID=21, Label="wadi", LineID=8)]


def _field() -> list[LmcpObject]:
    """An area of interest and its AngledAreaSearch at a 30° sweep (task 22)."""
    aoi = impact.AreaOfInterest(AreaID=9, Area=square(2500, 2000, 250, 400), AreaLabel="field")
    task = impact.AngledAreaSearchTask(TaskID=22, Label="field", SearchAreaID=9, SweepAngle=30.0)
    return [aoi, task]


def _spiral() -> list[LmcpObject]:
    """A point of interest and a 300 m spiral PatternSearch about it (task 23)."""
    poi = impact.PointOfInterest(PointID=20, Location=loc(-1500, 2500), PointLabel="spiral")
    task = impact.PatternSearchTask(
        TaskID=23,
        Label="spiral",
        SearchLocationID=20,
        Pattern=impact.AreaSearchPattern.Spiral,
        Extent=300.0,
    )
    return [poi, task]


def impact_line() -> Scenario:
    return Scenario(
        "impact_line",
        "ImpactLineSearch along a line of interest.",
        [
            *aircraft(1, -3000, -1000, 0.0),
            *aircraft(2, -3000, 1000, 0.0),
            *airspace(),
            *_wadi(),
            request([1, 2], [21]),
        ],
    )


def angled_area() -> Scenario:
    return Scenario(
        "angled_area",
        "AngledAreaSearch of an area of interest at a 30 degree sweep.",
        [
            *aircraft(1, -3000, -1000, 0.0),
            *aircraft(2, -3000, 1000, 0.0),
            *airspace(),
            *_field(),
            request([1, 2], [22]),
        ],
    )


def pattern_search() -> Scenario:
    pois = [
        impact.PointOfInterest(PointID=20, Location=loc(-1500, 2500), PointLabel="spiral"),
        impact.PointOfInterest(PointID=21, Location=loc(2500, -3500), PointLabel="sector"),
    ]
    return Scenario(
        "pattern_search",
        "PatternSearch: a spiral and a sector about points of interest, a sweep about a location.",
        [
            *aircraft(1, -3000, -1000, 0.0),
            *aircraft(2, -3000, 1000, 0.0),
            *aircraft(3, -3000, 3000, 0.0),
            *airspace(),
            *pois,
            impact.PatternSearchTask(
                TaskID=23,
                Label="spiral",
                SearchLocationID=20,
                Pattern=impact.AreaSearchPattern.Spiral,
                Extent=300.0,
            ),
            impact.PatternSearchTask(
                TaskID=24,
                Label="sector",
                SearchLocationID=21,
                Pattern=impact.AreaSearchPattern.Sector,
                Extent=400.0,
            ),
            impact.PatternSearchTask(
                TaskID=25,
                Label="sweep",
                SearchLocation=loc(3000, 3500),
                Pattern=impact.AreaSearchPattern.Sweep,
                Extent=400.0,
            ),
            request([1, 2, 3], [23, 24, 25]),
        ],
    )


def watch() -> Scenario:
    return Scenario(
        "watch",
        "WatchTask and MultiVehicleWatchTask on a moving target.",
        [
            *aircraft(1, -5000, -3000, 0.0),
            *aircraft(2, -4000, 2000, 0.0),
            *aircraft(3, -4000, 3000, 0.0),
            *target_vehicle(),
            *airspace(),
            impact.WatchTask(TaskID=31, Label="watch", WatchedEntityID=10, EligibleEntities=[1]),
            impact.MultiVehicleWatchTask(
                TaskID=33,
                Label="two watch",
                WatchedEntityID=10,
                NumberVehicles=2,
                EligibleEntities=[2, 3],
            ),
            request([1], [31]),
            request([2, 3], [33]),
        ],
    )


def escort() -> Scenario:
    course = target_course()
    road = impact.LineOfInterest(
        LineID=40, Line=[loc(a, b) for a, b in course], LineLabel="the target's road"
    )
    prescribed = course_waypoints(course)
    return Scenario(
        "escort",
        "EscortTask ahead of a target along a line of interest, and behind it on prescribed "
        "waypoints.",
        [
            *aircraft(1, -5000, -5000, 45.0),
            *aircraft(2, -5000, -4000, 45.0),
            *target_vehicle(),
            *airspace(),
            road,
            impact.EscortTask(
                TaskID=32,
                Label="ahead",
                SupportedEntityID=10,
                RouteID=40,
                StandoffDistance=500.0,
                EligibleEntities=[1],
            ),
            impact.EscortTask(
                TaskID=34,
                Label="behind",
                SupportedEntityID=10,
                PrescribedWaypoints=prescribed,
                StandoffDistance=-400.0,
                EligibleEntities=[2],
            ),
            request([1, 2], [32, 34]),
        ],
    )


def comm_relay() -> Scenario:
    tower = impact.RadioTowerConfiguration(
        ID=50, Label="tower", Position=loc(-4000, 0, 50.0), Range=8000.0, Enabled=True
    )
    tower_state = impact.RadioTowerState(ID=50, Location=loc(-4000, 0, 50.0), Enabled=True)
    return Scenario(
        "comm_relay",
        "CommRelayTask between a radio tower and a moving vehicle.",
        [
            *aircraft(1, -5000, 1000, 0.0),
            *target_vehicle(),
            tower,
            tower_state,
            *airspace(),
            impact.CommRelayTask(TaskID=35, Label="relay", SupportedEntityID=10, TowerID=50),
            request([1], [35]),
        ],
    )


def cordon() -> Scenario:
    return Scenario(
        "cordon",
        "CordonTask: two ground vehicles close the roads leaving a circle, on an OSM road grid.",
        [
            *ground_vehicle(61, -800, -800),
            *ground_vehicle(62, 800, 800),
            impact.CordonTask(
                TaskID=36, Label="cordon", CordonLocation=loc(0, 0), StandoffDistance=500.0
            ),
            cmasi.AutomationRequest(EntityList=[61, 62], TaskList=[36], RedoAllTasks=True),
        ],
        extra_services=['<Service Type="OsmPlannerService" OsmFile="roads.osm"/>'],
        extra_files={"roads.osm": road_grid_osm()},
    )


def blockade() -> Scenario:
    return Scenario(
        "blockade",
        "BlockadeTask: two aircraft stand between a moving vehicle and a protected location.",
        [
            *aircraft(1, 1000, -800, 225.0),
            *aircraft(2, 1000, 800, 225.0),
            *target_vehicle(),
            *airspace(),
            impact.BlockadeTask(
                TaskID=37,
                Label="block",
                BlockedEntityID=10,
                StandoffDistance=300.0,
                NumberVehicles=2,
                ProtectedLocation=loc(2000, 0),
            ),
            request([1, 2], [37]),
        ],
    )


def _rendezvous_task(tid: int = 41) -> LmcpObject:
    return uxtask.RendezvousTask(
        TaskID=tid,
        Label="meet",
        NumberOfParticipants=2,
        RendezvousStates=[
            uxtask.PlanningState(EntityID=5, PlanningPosition=loc(3500, 4000, ALTITUDE)),
            uxtask.PlanningState(EntityID=6, PlanningPosition=loc(3500, 4400, ALTITUDE)),
        ],
    )


def rendezvous() -> Scenario:
    return Scenario(
        "rendezvous",
        "RendezvousTask: two aircraft 8 km and 4.7 km away arrive at their meeting states "
        "together.",
        [
            *aircraft(5, -4500, 3000, 0.0),
            *aircraft(6, -1000, 5500, 0.0),
            *airspace(),
            _rendezvous_task(),
            request([5, 6], [41]),
        ],
    )


def coordination() -> Scenario:
    """Run as UxAS entity 1: the coordinator plans once vehicle 2's planning state is in."""
    return Scenario(
        "coordination",
        "AssignmentCoordinatorTask: a CoordinatedAutomationRequest planned once both vehicles' "
        "planning states are in; a BatchSummaryRequest.",
        [
            *aircraft(1, -3000, -1000, 0.0),
            *aircraft(2, -3000, 1000, 0.0),
            *airspace(),
            cmasi.PointSearchTask(TaskID=51, Label="well", SearchLocation=loc(1000, -2000)),
            cmasi.PointSearchTask(TaskID=52, Label="tank", SearchLocation=loc(1500, 2500)),
            uxtask.AssignmentCoordinatorTask(TaskID=10000, Label="coordinator"),
            uxtask.CoordinatedAutomationRequest(
                RequestID=100000,
                MaximumResponseTime=10000,
                OriginalRequest=request([1, 2], [51, 52]),
            ),
            uxtask.AssignmentCoordination(
                CoordinatedAutomationRequestID=100000,
                PlanningState=uxtask.PlanningState(
                    EntityID=2, PlanningPosition=loc(-3000, 1000, ALTITUDE), PlanningHeading=0.0
                ),
            ),
            impact.BatchSummaryRequest(RequestID=7, Vehicles=[1, 2], TaskList=[51, 52]),
        ],
        extra_services=[
            '<Service Type="BatchSummaryService"/>',
            '<Service Type="AutomationDiagramDataService"/>',
            '<Service Type="Test_SimulationTime"/>',
        ],
        entity_id=1,
    )


def mixed_flight() -> Scenario:
    """The flown scenario: static IMPACT searches, a Watch and an Escort of a moving target, and a
    rendezvous, each in its own request."""
    course = target_course()
    prescribed = course_waypoints(course)
    return Scenario(
        "mixed_flight",
        "Flown end to end: ImpactLineSearch, AngledAreaSearch, PatternSearch, Watch, Escort and "
        "Rendezvous.",
        [
            *aircraft(1, -4000, -1000, 0.0),
            *aircraft(2, -4000, 1000, 0.0),
            *aircraft(3, -3500, -3500, 45.0, speed=25.0),
            *aircraft(4, -2000, -4500, 45.0, speed=25.0),
            *aircraft(5, -4500, 3000, 0.0),
            *aircraft(6, -1000, 5500, 0.0),
            *target_vehicle(),
            *airspace(),
            *_wadi(),
            *_field(),
            *_spiral(),
            impact.WatchTask(TaskID=31, Label="watch", WatchedEntityID=10, EligibleEntities=[3]),
            impact.EscortTask(
                TaskID=32,
                Label="escort",
                SupportedEntityID=10,
                PrescribedWaypoints=prescribed,
                StandoffDistance=500.0,
                EligibleEntities=[4],
            ),
            _rendezvous_task(),
            request([1, 2], [21, 22, 23]),
            request([3, 4], [31, 32]),
            request([5, 6], [41]),
        ],
    )


def tasked_target() -> Scenario:
    """The watched and escorted vehicle is itself tasked (as OpenUxAS's examples move theirs
    with a search task): it flies an ImpactLineSearch while vehicle 3 watches it and vehicle 4
    escorts it along its own mission (RouteID 0, no prescribed waypoints)."""
    line = impact.LineOfInterest(
        LineID=8, Line=[loc(-1000, -3500), loc(0, -2500), loc(1500, -1500)], LineLabel="road"
    )
    return Scenario(
        "tasked_target",
        "Watch and Escort of a vehicle that flies its own ImpactLineSearch.",
        [
            *aircraft(10, -3000, -4000, 45.0, speed=20.0, label="searcher"),
            *aircraft(3, -3500, -3000, 45.0, speed=25.0),
            *aircraft(4, -2500, -4000, 45.0, speed=25.0),
            *airspace(keep_out_centre=(3000.0, 3000.0)),
            line,
            impact.ImpactLineSearchTask(TaskID=21, Label="road", LineID=8, EligibleEntities=[10]),
            impact.WatchTask(TaskID=31, Label="watch", WatchedEntityID=10, EligibleEntities=[3]),
            impact.EscortTask(
                TaskID=32,
                Label="escort",
                SupportedEntityID=10,
                StandoffDistance=300.0,
                EligibleEntities=[4],
            ),
            request([10], [21]),
            request([3, 4], [31, 32]),
        ],
    )


SCENARIOS: tuple[Callable[[], Scenario], ...] = (
    impact_point,
    impact_line,
    angled_area,
    pattern_search,
    watch,
    escort,
    comm_relay,
    cordon,
    blockade,
    rendezvous,
    coordination,
    tasked_target,
    mixed_flight,
)


def render() -> dict[str, str]:
    return render_scenarios([make() for make in SCENARIOS])


def main(argv: list[str] | None = None) -> int:
    return generator_main(argv, __doc__, render, OUT, "gen_task_scenarios")


if __name__ == "__main__":
    sys.exit(main())
