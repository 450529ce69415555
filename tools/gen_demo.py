"""Write the bundled demo scenario (`gcs demo`) into gcs/demo/.

    python -m tools.gen_demo [--out DIR] [--check]

Three aircraft, a keep-in rectangle, two keep-out zones (a polygon and a circle), point, line and
area search tasks, and an AutomationRequest whose ordering constraint makes the line search come
before the area search. Geometry is laid out in local metres (north, east) and written as
OpenUxAS files: a cfg plus MessagesToSend, exactly like the shared examples.
"""

from __future__ import annotations

import sys
from pathlib import Path

from services.geometry.frame import LocalFrame
from services.messages import cmasi, write_xml
from tools.generated import generator_main
from tools.scenario_parts import air_vehicle

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "gcs" / "demo"
ORIGIN = LocalFrame(45.3180, -121.6830)  # open country east of a volcano; ground taken as 0 m
ALTITUDE = 200.0
SPEED = 22.0


def loc(n: float, e: float, alt: float = 0.0) -> cmasi.Location3D:
    lat, lon = ORIGIN.to_latlon(n, e)
    return cmasi.Location3D(Latitude=round(lat, 7), Longitude=round(lon, 7), Altitude=alt)


def vehicle(vid: int, n: float, e: float, heading: float) -> tuple[cmasi.LmcpObject, ...]:
    return air_vehicle(vid, loc(n, e, ALTITUDE), heading, speed=SPEED, max_speed=35.0)


def scenario() -> list[tuple[str, cmasi.LmcpObject]]:
    """(file name, message) in send order."""
    files: list[tuple[str, cmasi.LmcpObject]] = []
    for vid, (n, e) in zip((1, 2, 3), ((-3200, -2200), (-3200, 0), (-3200, 2200)), strict=True):
        config, state = vehicle(vid, n, e, 0.0)
        files.append((f"AirVehicleConfiguration_V{vid}.xml", config))
        files.append((f"AirVehicleState_V{vid}.xml", state))
    keep_in = cmasi.KeepInZone(
        ZoneID=100,
        Label="operating area",
        MaxAltitude=1000.0,
        Boundary=cmasi.Rectangle(CenterPoint=loc(0, 0), Width=9000.0, Height=8000.0, Rotation=0.0),
    )
    lake = cmasi.KeepOutZone(
        ZoneID=101,
        Label="lake",
        MaxAltitude=1000.0,
        Padding=30.0,
        Boundary=cmasi.Polygon(
            BoundaryPoints=[
                loc(-400, -900),
                loc(-300, 400),
                loc(500, 700),
                loc(900, -200),
                loc(300, -1100),
            ]
        ),
    )
    tower = cmasi.KeepOutZone(
        ZoneID=102,
        Label="radio tower",
        MaxAltitude=1000.0,
        Boundary=cmasi.Circle(CenterPoint=loc(-1200, 2300), Radius=350.0),
    )
    region = cmasi.OperatingRegion(ID=200, KeepInAreas=[100], KeepOutAreas=[101, 102])
    files += [
        ("KeepInZone_100.xml", keep_in),
        ("KeepOutZone_101.xml", lake),
        ("KeepOutZone_102.xml", tower),
        ("OperatingRegion_200.xml", region),
    ]
    point_a = cmasi.PointSearchTask(TaskID=10, Label="hut", SearchLocation=loc(2400, -2600))
    point_b = cmasi.PointSearchTask(TaskID=11, Label="bridge", SearchLocation=loc(1600, 3000))
    line = cmasi.LineSearchTask(
        TaskID=20,
        Label="creek",
        PointList=[loc(-2000, -3000), loc(-1200, -2000), loc(-1500, -700)],
        ViewAngleList=[cmasi.Wedge(AzimuthCenterline=0.0, VerticalCenterline=-60.0)],
    )
    area = cmasi.AreaSearchTask(
        TaskID=30,
        Label="meadow",
        SearchArea=cmasi.Polygon(
            BoundaryPoints=[loc(1900, 600), loc(1900, 1500), loc(2600, 1500), loc(2600, 600)]
        ),
    )
    files += [
        ("PointSearchTask_10.xml", point_a),
        ("PointSearchTask_11.xml", point_b),
        ("LineSearchTask_20.xml", line),
        ("AreaSearchTask_30.xml", area),
    ]
    request = cmasi.AutomationRequest(
        EntityList=[1, 2, 3],
        TaskList=[10, 11, 20, 30],
        TaskRelationships="|(.(p20 p30) p10 p11)",
        OperatingRegion=200,
    )
    files.append(("AutomationRequest_Demo.xml", request))
    return files


CFG_HEAD = """<?xml version="1.0" encoding="UTF-8"?>
<!-- The gcs demo: written by tools/gen_demo.py. -->
<UxAS EntityID="100" FormatVersion="1.0" EntityType="Aircraft">
    <Service Type="TaskManagerService"/>
    <Service Type="AutomationRequestValidatorService" MaxResponseTime_ms="15000"/>
    <Service Type="SensorManagerService"/>
    <Service Type="RouteAggregatorService"/>
    <Service Type="RoutePlannerVisibilityService" MinimumWaypointSeparation_m="50.0"/>
    <Service Type="AssignmentTreeBranchBoundService" CostFunction="MINMAX"/>
    <Service Type="PlanBuilderService" AssignmentStartPointLead_m="50.0"/>
"""


def cfg_text(files: list[tuple[str, cmasi.LmcpObject]]) -> str:
    lines = [CFG_HEAD]
    for vid in (1, 2, 3):
        lines.append(
            f'    <Service Type="WaypointPlanManagerService" VehicleID="{vid}" '
            'NumberWaypointsToServe="100" NumberWaypointsOverlap="3"/>\n'
        )
    lines.append('    <Service Type="SendMessagesService" PathToMessageFiles="MessagesToSend/">\n')
    t = 100
    for name, msg in files:
        t = 3000 if isinstance(msg, cmasi.AutomationRequest) else t + 10
        lines.append(f'        <Message MessageFileName="{name}" SendTime_ms="{t}"/>\n')
    lines.append("    </Service>\n</UxAS>\n")
    return "".join(lines)


def render() -> dict[str, str]:
    files = scenario()
    out = {f"MessagesToSend/{name}": write_xml(msg) for name, msg in files}
    out["cfg_Demo.xml"] = cfg_text(files)
    return out


def main(argv: list[str] | None = None) -> int:
    return generator_main(argv, __doc__, render, OUT, "gen_demo")


if __name__ == "__main__":
    sys.exit(main())
