"""Write tests/scenarios/distributed/: two UxAS nodes (entities 1000 and 2000) that plan one
CoordinatedAutomationRequest together over ZRE, in the shape of OpenUxAS's
examples/03_Example_DistributedCooperation (uxas-tasks-extended §13).

    python -m tools.gen_distributed_scenario [--out DIR] [--check]

Both cfgs load the same world (both vehicles' configurations and initial states, keep-out zones
10 and 11, operating region 100, area of interest 100, line of interest 101, tasks 50, 51, 21,
20 and 30), an AssignmentCoordinatorTask at 1 s and CoordinatedAutomationRequest 100000 at 5 s.
Each has a WaypointPlanManager for its own vehicle, a Zyre bridge exchanging AirVehicleState
and AssignmentCoordination, and a TCP bridge client toward its vehicle's AMASE port (9800 for
1000, 9900 for 2000, as in the example). The positions and shapes are ours.
"""

from __future__ import annotations

import sys
from pathlib import Path

from services.messages import LmcpObject, cmasi, impact, uxtask, write_xml
from tools.generated import generator_main
from tools.scenario_parts import PIPELINE
from tools.task_scenario_world import aircraft, loc

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "tests" / "scenarios" / "distributed"
ENTITIES = (1000, 2000)
AMASE_PORTS = {1000: 9800, 2000: 9900}
REQUEST_ID = 100000
REGION = 100
TASKS = (50, 51, 21, 20, 30)
ZYRE_MESSAGES = ("afrl.cmasi.AirVehicleState", "uxas.messages.task.AssignmentCoordination")
AMASE_MESSAGES = (
    "afrl.cmasi.MissionCommand",
    "afrl.cmasi.LineSearchTask",
    "afrl.impact.ImpactLineSearchTask",
    "afrl.impact.AngledAreaSearchTask",
    "afrl.cmasi.AreaSearchTask",
    "afrl.cmasi.VehicleActionCommand",
    "afrl.cmasi.KeepInZone",
    "afrl.cmasi.KeepOutZone",
)


def _square(n: float, e: float, half: float) -> cmasi.Polygon:
    corners = [(n - half, e - half), (n - half, e + half), (n + half, e + half)]
    corners.append((n + half, e - half))
    return cmasi.Polygon(BoundaryPoints=[loc(a, b) for a, b in corners])


def world() -> list[tuple[str, LmcpObject, int]]:
    """(file name, message, SendTime_ms) in send order, the same for both nodes."""
    c1000, s1000 = aircraft(1000, -3500, -1500, 0.0)
    c2000, s2000 = aircraft(2000, -3500, 1500, 0.0)
    view = [cmasi.Wedge(AzimuthCenterline=0.0, VerticalCenterline=-60.0)]
    hill = cmasi.KeepOutZone(
        ZoneID=10, Label="hill", MaxAltitude=2000.0, Boundary=_square(-500, -2500, 300)
    )
    tower = cmasi.KeepOutZone(
        ZoneID=11, Label="tower", MaxAltitude=2000.0, Boundary=_square(500, 2000, 250)
    )
    crater = impact.AreaOfInterest(
        AreaID=100, AreaLabel="crater", Area=cmasi.Circle(CenterPoint=loc(2000, 0), Radius=300.0)
    )
    wadi = impact.LineOfInterest(
        LineID=101, LineLabel="wadi", Line=[loc(-1000, -3000), loc(0, -2000), loc(500, -3000)]
    )
    field = cmasi.AreaSearchTask(
        TaskID=50, Label="field", SearchArea=_square(1500, 3000, 250), ViewAngleList=view
    )
    road = cmasi.LineSearchTask(
        TaskID=20,
        Label="road",
        PointList=[loc(-1500, 0), loc(-800, 600), loc(-300, 400)],
        ViewAngleList=view,
    )
    ridge = cmasi.LineSearchTask(
        TaskID=30, Label="ridge", PointList=[loc(2500, -2500), loc(3000, -1500)], ViewAngleList=view
    )
    return [
        ("AirVehicleConfiguration_V1000.xml", c1000, 50),
        ("AirVehicleConfiguration_V2000.xml", c2000, 60),
        ("AirVehicleState_V1000.xml", s1000, 70),
        ("AirVehicleState_V2000.xml", s2000, 80),
        ("KeepOutZone_10.xml", hill, 200),
        ("KeepOutZone_11.xml", tower, 210),
        ("OperatingRegion_100.xml", cmasi.OperatingRegion(ID=REGION, KeepOutAreas=[10, 11]), 240),
        ("AreaOfInterest_100.xml", crater, 300),
        ("LineOfInterest_101.xml", wadi, 310),
        ("AreaSearchTask_50.xml", field, 400),
        (
            "AngledAreaSearchTask_51.xml",
            impact.AngledAreaSearchTask(
                TaskID=51, Label="crater", SearchAreaID=100, SweepAngle=30.0
            ),
            410,
        ),
        (
            "ImpactLineSearchTask_21.xml",
            impact.ImpactLineSearchTask(TaskID=21, Label="wadi", LineID=101),
            490,
        ),
        ("LineSearchTask_20.xml", road, 500),
        ("LineSearchTask_30.xml", ridge, 510),
        (
            "AssignmentCoordinatorTask.xml",
            uxtask.AssignmentCoordinatorTask(TaskID=10000, Label="coordinator"),
            1000,
        ),
        ("CoordinatedAutomationRequest.xml", coordinated_request(list(ENTITIES), 10000), 5000),
    ]


def coordinated_request(entities: list[int], wait_ms: int) -> uxtask.CoordinatedAutomationRequest:
    """Request 100000: every task, by the listed vehicles, planned once all have reported (or
    ``wait_ms`` has passed)."""
    return uxtask.CoordinatedAutomationRequest(
        RequestID=REQUEST_ID,
        MaximumResponseTime=wait_ms,
        OriginalRequest=cmasi.AutomationRequest(
            EntityList=entities, TaskList=list(TASKS), OperatingRegion=REGION, RedoAllTasks=True
        ),
    )


def cfg_text(entity: int) -> str:
    peer = [e for e in ENTITIES if e != entity][0]
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f"<!-- Distributed cooperation, node {entity} (node {peer} runs cfg_{peer}.xml): the "
        "coordinated request is planned once both vehicles' planning states are in. Give gcs "
        "run the network device lo to keep ZRE on loopback. Written by "
        "tools/gen_distributed_scenario.py. -->",
        f'<UxAS EntityID="{entity}" FormatVersion="1.0" EntityType="Aircraft">',
        '    <Bridge Type="LmcpObjectNetworkZeroMqZyreBridge" NetworkDevice="eth0">',
        *(f'        <SubscribeToExternalMessage MessageType="{m}"/>' for m in ZYRE_MESSAGES),
        "    </Bridge>",
        f'    <Bridge Type="LmcpObjectNetworkTcpBridge" '
        f'TcpAddress="tcp://127.0.0.1:{AMASE_PORTS[entity]}" Server="FALSE" '
        'ConsiderSelfGenerated="TRUE">',
        *(f'        <SubscribeToMessage MessageType="{m}"/>' for m in AMASE_MESSAGES),
        "    </Bridge>",
        '    <Service Type="Test_SimulationTime"/>',
        *(f"    {s}" for s in PIPELINE),
        f'    <Service Type="WaypointPlanManagerService" VehicleID="{entity}" '
        'NumberWaypointsToServe="1000" NumberWaypointsOverlap="5" DefaultLoiterRadius_m="250" '
        'AddLoiterToEndOfSegments="FALSE" AddLoiterToEndOfMission="FALSE" '
        'LoopBackToFirstTask="FALSE"/>',
        '    <Service Type="SendMessagesService" PathToMessageFiles="MessagesToSend/">',
        *(
            f'        <Message MessageFileName="{name}" SendTime_ms="{t}"/>'
            for name, _msg, t in world()
        ),
        "    </Service>",
        "</UxAS>",
        "",
    ]
    return "\n".join(lines)


def render() -> dict[str, str]:
    files = {f"MessagesToSend/{name}": write_xml(msg) for name, msg, _t in world()}
    for entity in ENTITIES:
        files[f"cfg_{entity}.xml"] = cfg_text(entity)
    return files


def main(argv: list[str] | None = None) -> int:
    return generator_main(argv, __doc__, render, OUT, "gen_distributed_scenario")


if __name__ == "__main__":
    sys.exit(main())
