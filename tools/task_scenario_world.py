"""The world the task scenarios share (tools/gen_task_scenarios.py): one origin in open
desert, camera aircraft and ground vehicles, the airspace (a keep-in square, a keep-out "hill",
operating region 100), the moving target and its course, and a road grid for the cordon.
Positions are local metres (north, east) about the origin."""

from __future__ import annotations

import math

from services.geometry.frame import LocalFrame
from services.messages import LmcpObject, cmasi, vehicles
from tools.scenario_parts import air_vehicle

ORIGIN = LocalFrame(35.0500, -117.6000)  # open desert; ground taken as 0 m MSL
ALTITUDE = 300.0
SPEED = 22.0
REGION = 100


def loc(n: float, e: float, alt: float = 0.0) -> cmasi.Location3D:
    lat, lon = ORIGIN.to_latlon(n, e)
    return cmasi.Location3D(Latitude=round(lat, 7), Longitude=round(lon, 7), Altitude=alt)


def aircraft(
    vid: int, n: float, e: float, heading: float, speed: float = SPEED, label: str = ""
) -> list[LmcpObject]:
    """An AirVehicleConfiguration (gimballed EO camera) and its AirVehicleState."""
    return list(
        air_vehicle(vid, loc(n, e, ALTITUDE), heading, speed=speed, max_speed=30.0, label=label)
    )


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


def target_vehicle(vid: int = 10) -> list[LmcpObject]:
    """A vehicle no request names: in `gcs fly` it flies on its initial course (north-east)."""
    return aircraft(vid, -3000, -5000, 45.0, speed=20.0, label=f"target{vid}")


def target_course(n: float = -3000, e: float = -5000, heading: float = 45.0) -> list:
    step = 2000.0
    pts = []
    for k in range(6):
        d = k * step
        pts.append(
            (n + d * math.cos(math.radians(heading)), e + d * math.sin(math.radians(heading)))
        )
    return pts


def course_waypoints(points: list[tuple[float, float]]) -> list[cmasi.Waypoint]:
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
