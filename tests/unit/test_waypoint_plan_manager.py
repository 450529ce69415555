"""WaypointPlanManagerService: segments, overlap, progress-driven serving, at most 1 per second."""

from services.bus import Bus
from services.messages import cmasi
from services.service import Service
from services.waypoint_plan_manager import WaypointPlanManagerService


class Out(Service):
    TYPE_NAME = "Out"

    def __init__(self):
        super().__init__()
        self.cmds = []

    def start(self):
        self.on(cmasi.MissionCommand, self.record)

    def record(self, m):
        if self.envelope.sender.startswith("WaypointPlanManagerService"):
            self.cmds.append((self.now_ms(), m))


def mission(n=20, vehicle=400):
    wps = [
        cmasi.Waypoint(Number=i, NextWaypoint=min(i + 1, n), Latitude=i / 1000, Speed=22.0)
        for i in range(1, n + 1)
    ]
    return cmasi.MissionCommand(CommandID=1, VehicleID=vehicle, FirstWaypoint=1, WaypointList=wps)


def setup(**cfg):
    bus = Bus()
    wpm = WaypointPlanManagerService()
    wpm.configure(**{"VehicleID": "400", **cfg})
    bus.add(wpm)
    return bus, wpm, bus.add(Out())


def numbers(cmd):
    return [w.Number for w in cmd.WaypointList]


def test_segments_overlap_and_follow_progress():
    bus, wpm, out = setup(NumberWaypointsToServe="8", NumberWaypointsOverlap="3")
    bus.publish(cmasi.AutomationResponse(MissionCommandList=[mission(), mission(vehicle=500)]))
    bus.run_until(1000)
    assert [numbers(s) for s in wpm.segments] == [
        list(range(1, 9)),
        list(range(6, 14)),
        list(range(11, 19)),
        list(range(16, 21)),
    ]
    ((t, first),) = out.cmds
    assert t == 1000 and numbers(first) == list(range(1, 9)) and first.FirstWaypoint == 1
    assert first.Status == cmasi.CommandStatusType.Approved
    bus.publish(cmasi.AirVehicleState(ID=400, CurrentWaypoint=5))
    bus.run_until(2000)
    assert len(out.cmds) == 1  # still inside the first segment
    bus.publish(cmasi.AirVehicleState(ID=400, CurrentWaypoint=7))  # 7 is inner to segment 2
    bus.publish(cmasi.AirVehicleState(ID=500, CurrentWaypoint=12))  # another vehicle: ignored
    bus.run_until(3000)
    t, second = out.cmds[-1]
    assert numbers(second) == list(range(6, 14)) and second.FirstWaypoint == 7 and t == 3000
    assert len({c.CommandID for _, c in out.cmds}) == len(out.cmds)


def test_at_most_one_command_per_second_latest_wins():
    bus, wpm, out = setup(NumberWaypointsToServe="5", NumberWaypointsOverlap="2")
    bus.publish(mission(12))
    bus.run_until(1000)
    bus.publish(cmasi.AirVehicleState(ID=400, CurrentWaypoint=5))
    bus.publish(cmasi.AirVehicleState(ID=400, CurrentWaypoint=8))
    bus.run_until(2000)
    assert [numbers(c) for _, c in out.cmds] == [[1, 2, 3, 4, 5], [7, 8, 9, 10, 11]]


def test_end_of_mission_options_and_turn_type_alias():
    bus, wpm, out = setup(
        AddLoiterToEndOfMission="TRUE",
        SetLastWaypointSpeedTo0="true",
        GimbalPayloadId="7",
        LoopBackToFirstTask="true",
        **{"param.turnType": "FlyOver"},
    )
    bus.publish(mission(4))
    bus.run_until(1000)
    ((_, cmd),) = out.cmds
    last = cmd.WaypointList[-1]
    loiter, gimbal = last.VehicleActionList
    assert loiter.Radius == 200.0 and loiter.Airspeed == 0.0 and last.Speed == 0.0
    assert gimbal.PayloadID == 7 and last.NextWaypoint == 1
    assert all(w.TurnType == cmasi.TurnType.FlyOver for w in cmd.WaypointList)
    assert bus.faults == []
