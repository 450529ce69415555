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

import argparse
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from services.geometry.frame import LocalFrame
from services.messages import LmcpObject, cmasi, impact, uxtask, vehicles, write_xml
from tools.generated import sync

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "tests" / "scenarios" / "tasks"
ORIGIN = LocalFrame(35.0500, -117.6000)  # open desert; ground taken as 0 m MSL
ALTITUDE = 300.0
SPEED = 22.0
REGION = 100
PIPELINE = (
    '<Service Type="TaskManagerService"/>',
    '<Service Type="AutomationRequestValidatorService" MaxResponseTime_ms="60000"/>',
    '<Service Type="SensorManagerService"/>',
    '<Service Type="RouteAggregatorService"/>',
    '<Service Type="RoutePlannerVisibilityService" MinimumWaypointSeparation_m="50.0"/>',
    '<Service Type="AssignmentTreeBranchBoundService" CostFunction="MINMAX"/>',
    '<Service Type="PlanBuilderService" AssignmentStartPointLead_m="50.0"/>',
)


def loc(n: float, e: float, alt: float = 0.0) -> cmasi.Location3D:
    lat, lon = ORIGIN.to_latlon(n, e)
    return cmasi.Location3D(Latitude=round(lat, 7), Longitude=round(lon, 7), Altitude=alt)


def aircraft(
    vid: int, n: float, e: float, heading: float, speed: float = SPEED, label: str = ""
) -> list[LmcpObject]:
    """An AirVehicleConfiguration (gimballed EO camera) and its AirVehicleState."""
    camera = cmasi.CameraConfiguration(
        PayloadID=vid * 10 + 1,
        SupportedWavelengthBand=cmasi.WavelengthBand.EO,
        FieldOfViewMode=cmasi.FOVOperationMode.Discrete,
        MinHorizontalFieldOfView=10.0,
        MaxHorizontalFieldOfView=45.0,
        DiscreteHorizontalFieldOfViewList=[45.0, 22.0, 10.0],
        VideoStreamHorizontalResolution=1024,
        VideoStreamVerticalResolution=768,
    )
    gimbal = cmasi.GimbalConfiguration(
        PayloadID=vid * 10,
        MinAzimuth=-180.0,
        MaxAzimuth=180.0,
        IsAzimuthClamped=True,
        MinElevation=-100.0,
        MaxElevation=10.0,
        IsElevationClamped=True,
        MaxAzimuthSlewRate=120.0,
        MaxElevationSlewRate=120.0,
        ContainedPayloadList=[camera.PayloadID],
    )
    config = cmasi.AirVehicleConfiguration(
        ID=vid,
        Label=label or f"UAV{vid}",
        NominalSpeed=speed,
        NominalAltitude=ALTITUDE,
        NominalAltitudeType=cmasi.AltitudeType.MSL,
        MinimumSpeed=19.0,
        MaximumSpeed=30.0,
        NominalFlightProfile=cmasi.FlightProfile(
            Name="cruise", Airspeed=speed, MaxBankAngle=20.0, EnergyRate=0.02
        ),
        PayloadConfigurationList=[camera, gimbal],
    )
    state = cmasi.AirVehicleState(
        ID=vid,
        Heading=heading,
        Course=heading,
        Airspeed=speed,
        Groundspeed=speed,
        Location=loc(n, e, ALTITUDE),
        EnergyAvailable=100.0,
        PayloadStateList=[cmasi.GimbalState(PayloadID=gimbal.PayloadID, Elevation=-60.0)],
    )
    return [config, state]


def ground_vehicle(vid: int, n: float, e: float) -> list[LmcpObject]:
    config = vehicles.GroundVehicleConfiguration(
        ID=vid,
        Label=f"UGV{vid}",
        NominalSpeed=8.0,
        NominalAltitude=0.0,
        NominalAltitudeType=cmasi.AltitudeType.AGL,
        MinimumSpeed=0.0,
        MaximumSpeed=12.0,
    )
    state = vehicles.GroundVehicleState(
        ID=vid, Heading=0.0, Groundspeed=0.0, Location=loc(n, e, 0.0), EnergyAvailable=100.0
    )
    return [config, state]


def square(n: float, e: float, half_n: float, half_e: float) -> cmasi.Polygon:
    corners = [(n - half_n, e - half_e), (n - half_n, e + half_e), (n + half_n, e + half_e)]
    corners.append((n + half_n, e - half_e))
    return cmasi.Polygon(BoundaryPoints=[loc(a, b) for a, b in corners])


def airspace(keep_out_centre=(1500.0, -1500.0)) -> list[LmcpObject]:
    """A 14 km keep-in square, a 600 m keep-out square ("hill"), operating region 100."""
    keep_in = cmasi.KeepInZone(
        ZoneID=1,
        Label="range",
        MaxAltitude=2000.0,
        Boundary=cmasi.Rectangle(CenterPoint=loc(0, 0), Width=14000.0, Height=14000.0),
    )
    hill = cmasi.KeepOutZone(
        ZoneID=2,
        Label="hill",
        MaxAltitude=2000.0,
        Boundary=square(*keep_out_centre, 300.0, 300.0),
    )
    region = cmasi.OperatingRegion(ID=REGION, KeepInAreas=[1], KeepOutAreas=[2])
    return [keep_in, hill, region]


def request(entities: list[int], tasks: list[int], relationships: str = "") -> LmcpObject:
    return cmasi.AutomationRequest(
        EntityList=entities,
        TaskList=tasks,
        TaskRelationships=relationships,
        OperatingRegion=REGION,
        RedoAllTasks=True,
    )


@dataclass
class Scenario:
    """One cfg + MessagesToSend: messages in send order; requests go after a pause."""

    name: str
    about: str
    messages: list[LmcpObject]
    extra_services: list[str] = field(default_factory=list)
    extra_files: dict[str, str] = field(default_factory=dict)
    request_gap_ms: int = 1000
    entity_id: int = 100  # the cfg root's EntityID: which UxAS node runs the scenario

    def files(self) -> list[tuple[str, LmcpObject, int]]:
        """(file name, message, SendTime_ms): the world from 100 ms on, 10 ms apart; requests
        from 5 s on, ``request_gap_ms`` apart, once every task is initialised."""
        out, t_world, t_request, seen = [], 90, 5000 - self.request_gap_ms, {}
        for msg in self.messages:
            if isinstance(msg, REQUESTS):
                t_request += self.request_gap_ms
                t = t_request
            else:
                t_world += 10
                t = t_world
            base = f"{msg.LMCP_NAME}_{_ident(msg)}"
            seen[base] = seen.get(base, 0) + 1
            name = base + (f"_{seen[base]}" if seen[base] > 1 else "") + ".xml"
            out.append((name, msg, t))
        return out


REQUESTS = (
    cmasi.AutomationRequest,
    uxtask.CoordinatedAutomationRequest,
    impact.BatchSummaryRequest,
    uxtask.AssignmentCoordination,
)


def _ident(msg: LmcpObject) -> str:
    for key in ("TaskID", "ID", "ZoneID", "PointID", "LineID", "AreaID", "RequestID"):
        value = getattr(msg, key, None)
        if isinstance(value, int) and value:
            return str(value)
    return "0"


def cfg_text(s: Scenario) -> str:
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f"<!-- {s.about} Written by tools/gen_task_scenarios.py. -->",
        f'<UxAS EntityID="{s.entity_id}" FormatVersion="1.0" EntityType="Aircraft">',
    ]
    lines += [f"    {x}" for x in (*PIPELINE, *s.extra_services)]
    lines.append('    <Service Type="SendMessagesService" PathToMessageFiles="MessagesToSend/">')
    for name, _msg, t in s.files():
        lines.append(f'        <Message MessageFileName="{name}" SendTime_ms="{t}"/>')
    lines += ["    </Service>", "</UxAS>", ""]
    return "\n".join(lines)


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


def impact_line() -> Scenario:
    line = impact.LineOfInterest(
        LineID=8, Line=[loc(-1000, -3500), loc(0, -2500), loc(500, -3500)], LineLabel="wadi"
    )
    return Scenario(
        "impact_line",
        "ImpactLineSearch along a line of interest.",
        [
            *aircraft(1, -3000, -1000, 0.0),
            *aircraft(2, -3000, 1000, 0.0),
            *airspace(),
            line,
            impact.ImpactLineSearchTask(TaskID=21, Label="wadi", LineID=8),
            request([1, 2], [21]),
        ],
    )


def angled_area() -> Scenario:
    aoi = impact.AreaOfInterest(AreaID=9, Area=square(2500, 2000, 250, 400), AreaLabel="field")
    return Scenario(
        "angled_area",
        "AngledAreaSearch of an area of interest at a 30 degree sweep.",
        [
            *aircraft(1, -3000, -1000, 0.0),
            *aircraft(2, -3000, 1000, 0.0),
            *airspace(),
            aoi,
            impact.AngledAreaSearchTask(TaskID=22, Label="field", SearchAreaID=9, SweepAngle=30.0),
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


def _target(vid: int = 10) -> list[LmcpObject]:
    """A vehicle no request names: in `gcs fly` it flies on its initial course (north-east)."""
    return aircraft(vid, -3000, -5000, 45.0, speed=20.0, label=f"target{vid}")


def watch() -> Scenario:
    return Scenario(
        "watch",
        "WatchTask and MultiVehicleWatchTask on a moving target.",
        [
            *aircraft(1, -5000, -3000, 0.0),
            *aircraft(2, -4000, 2000, 0.0),
            *aircraft(3, -4000, 3000, 0.0),
            *_target(),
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


def _target_course(n: float = -3000, e: float = -5000, heading: float = 45.0) -> list:
    step = 2000.0
    pts = []
    for k in range(6):
        d = k * step
        pts.append(
            (n + d * math.cos(math.radians(heading)), e + d * math.sin(math.radians(heading)))
        )
    return pts


def _waypoints(points: list[tuple[float, float]]) -> list[cmasi.Waypoint]:
    """The target's expected route as waypoints 1..n, the last one looping on itself."""
    return [
        cmasi.Waypoint(
            Number=k + 1,
            NextWaypoint=min(k + 2, len(points)),
            Latitude=loc(a, b).Latitude,
            Longitude=loc(a, b).Longitude,
            Altitude=ALTITUDE,
            Speed=20.0,
        )
        for k, (a, b) in enumerate(points)
    ]


def escort() -> Scenario:
    course = _target_course()
    road = impact.LineOfInterest(
        LineID=40, Line=[loc(a, b) for a, b in course], LineLabel="the target's road"
    )
    prescribed = _waypoints(course)
    return Scenario(
        "escort",
        "EscortTask ahead of a target along a line of interest, and behind it on prescribed "
        "waypoints.",
        [
            *aircraft(1, -5000, -5000, 45.0),
            *aircraft(2, -5000, -4000, 45.0),
            *_target(),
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
            *_target(),
            tower,
            tower_state,
            *airspace(),
            impact.CommRelayTask(TaskID=35, Label="relay", SupportedEntityID=10, TowerID=50),
            request([1], [35]),
        ],
    )


def road_grid_osm(centre=(0.0, 0.0), n_lines: int = 5, spacing: float = 400.0) -> str:
    """A square grid of two-way residential roads, n_lines each way, as an OSM XML file."""
    half = (n_lines - 1) / 2.0
    nodes, ways = [], []
    ident = {}
    for i in range(n_lines):
        for j in range(n_lines):
            nid = 1 + i * n_lines + j
            ident[i, j] = nid
            lat, lon = ORIGIN.to_latlon(
                centre[0] + (i - half) * spacing, centre[1] + (j - half) * spacing
            )
            nodes.append(f'  <node id="{nid}" lat="{lat:.9f}" lon="{lon:.9f}"/>')
    wid = 100
    for i in range(n_lines):
        for line in ([ident[i, j] for j in range(n_lines)], [ident[j, i] for j in range(n_lines)]):
            refs = "".join(f'<nd ref="{r}"/>' for r in line)
            ways.append(f'  <way id="{wid}">{refs}<tag k="highway" v="residential"/></way>')
            wid += 1
    return "\n".join(
        [
            '<?xml version="1.0" encoding="UTF-8"?>',
            "<!-- A 5 x 5 grid of roads 400 m apart: written by tools/gen_task_scenarios.py. -->",
            '<osm version="0.6" generator="gen_task_scenarios">',
            *nodes,
            *ways,
            "</osm>",
            "",
        ]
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
            *_target(),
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
    line = impact.LineOfInterest(
        LineID=8, Line=[loc(-1000, -3500), loc(0, -2500), loc(500, -3500)], LineLabel="wadi"
    )
    aoi = impact.AreaOfInterest(AreaID=9, Area=square(2500, 2000, 250, 400), AreaLabel="field")
    poi = impact.PointOfInterest(PointID=20, Location=loc(-1500, 2500), PointLabel="spiral")
    course = _target_course()
    prescribed = _waypoints(course)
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
            *_target(),
            *airspace(),
            line,
            aoi,
            poi,
            impact.ImpactLineSearchTask(TaskID=21, Label="wadi", LineID=8),
            impact.AngledAreaSearchTask(TaskID=22, Label="field", SearchAreaID=9, SweepAngle=30.0),
            impact.PatternSearchTask(
                TaskID=23,
                Label="spiral",
                SearchLocationID=20,
                Pattern=impact.AreaSearchPattern.Spiral,
                Extent=300.0,
            ),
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
    out: dict[str, str] = {}
    for make in SCENARIOS:
        s = make()
        for name, msg, _t in s.files():
            out[f"{s.name}/MessagesToSend/{name}"] = write_xml(msg)
        for name, text in s.extra_files.items():
            out[f"{s.name}/{name}"] = text
        out[f"{s.name}/cfg_{s.name}.xml"] = cfg_text(s)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--check", action="store_true", help="exit 1 if the files are out of date")
    args = ap.parse_args(argv)
    return sync(render(), args.out, args.check, "gen_task_scenarios")


if __name__ == "__main__":
    sys.exit(main())
