"""The station's side of flight health, with a real TelemetryAssembler fed hand-made MAVLink
fields: STATUSTEXT kept as the reason of a mode change, findings as events and ServiceStatus,
a crash losing its vehicle's open tasks (one event each) and ending the wait."""

from __future__ import annotations

from types import SimpleNamespace

from gcs.flight_health import FleetHealth
from gcs.task_progress import Progress
from gcs.telemetry import TelemetryAssembler
from services.geometry.frame import LocalFrame
from services.messages import cmasi

FRAME = LocalFrame(45.0, 7.0)
VID, OTHER = 4, 5
AUTO, RTL = 10, 11  # ArduPlane custom_mode
ARMED_CUSTOM = 128 | 1


class _Scenario:
    context = SimpleNamespace(frame=FRAME)

    def objects(self, cls):
        if cls is cmasi.AirVehicleConfiguration:
            return [cmasi.AirVehicleConfiguration(ID=VID, MinimumSpeed=15.0, NominalSpeed=20.0)]
        return []


def _link() -> SimpleNamespace:
    a = TelemetryAssembler(VID)
    return SimpleNamespace(assembler=a)


def _heartbeat(link, custom_mode: int) -> None:
    link.assembler.feed(
        "HEARTBEAT", {"autopilot": 3, "base_mode": ARMED_CUSTOM, "custom_mode": custom_mode,
                      "type": 1})  # fmt: skip


def _state(t_ms: int, north: float, east: float, alt: float, **kw) -> cmasi.AirVehicleState:
    lat, lon = FRAME.to_latlon(north, east)
    values = {"Airspeed": 20.0, "VerticalSpeed": 0.0, "EnergyAvailable": 80.0,
              "CurrentWaypoint": 1} | kw  # fmt: skip
    return cmasi.AirVehicleState(
        ID=VID, Time=t_ms, Location=cmasi.Location3D(Latitude=lat, Longitude=lon, Altitude=alt),
        **values)  # fmt: skip


def _mission() -> cmasi.MissionCommand:
    lat, lon = FRAME.to_latlon(0.0, 20000.0)
    wp = cmasi.Waypoint(Latitude=lat, Longitude=lon, Altitude=500.0, Number=1, NextWaypoint=1,
                        Speed=20.0)  # fmt: skip
    return cmasi.MissionCommand(CommandID=9, VehicleID=VID, WaypointList=[wp])


def _health():
    events, bus = [], []
    health = FleetHealth(_Scenario(), lambda t, lvl="INFO", v=None: events.append((t, lvl, v)),
                         bus.append)  # fmt: skip
    return health, events, bus


def test_statustext_is_kept_with_the_vehicle_time_it_came_at():
    a = TelemetryAssembler(VID)
    a.feed("GLOBAL_POSITION_INT", {"time_boot_ms": 4200, "lat": 0, "lon": 0, "alt": 0})
    a.feed("STATUSTEXT", {"severity": 4, "text": "GCS failsafe: RTL after 5 s"})
    a.feed("STATUSTEXT", {"severity": 6, "text": [77, 111, 100, 101]})  # a char array
    assert list(a.statustexts) == [(4200, 4, "GCS failsafe: RTL after 5 s"), (4200, 6, "Mode")]


def test_an_unasked_mode_is_an_event_and_a_warning_status_naming_vehicle_and_check():
    health, events, bus = _health()
    link = _link()
    health.set_plan(VID, _mission())
    _heartbeat(link, AUTO)
    progress = Progress()
    health.see(_state(1000, 0, 0, 500), link, progress, 1000)
    link.assembler.feed("GLOBAL_POSITION_INT", {"time_boot_ms": 1500})
    link.assembler.feed("STATUSTEXT", {"severity": 4, "text": "Fence breach"})
    _heartbeat(link, RTL)
    health.see(_state(2000, 0, 40, 500), link, progress, 2000)
    health.see(_state(3000, 0, 80, 500), link, progress, 3000)
    assert events == [('vehicle 4: mode AUTO -> RTL, not asked for by the gcs (autopilot: '
                       '"Fence breach")', "WARNING", VID)]  # fmt: skip
    status = bus[-1]
    assert status.StatusType == cmasi.ServiceStatusType.Warning
    info = {kv.Key: kv.Value for kv in status.Info}
    assert info["VehicleID"] == "4" and info["Check"] == "mode" and info["Status"] == "raised"
    _heartbeat(link, AUTO)
    health.see(_state(4000, 0, 120, 500), link, progress, 4000)
    assert events[-1][1] == "INFO" and bus[-1].StatusType == cmasi.ServiceStatusType.Information


def test_the_gcs_ending_a_flight_asks_for_its_rtl():
    events, bus = [], []
    health = FleetHealth(_Scenario(), lambda t, lvl="INFO", v=None: events.append(t), bus.append,
                         ending=lambda vid: vid == VID)  # fmt: skip
    link = _link()
    health.set_plan(VID, _mission())
    _heartbeat(link, AUTO)
    health.see(_state(1000, 0, 0, 500), link, Progress(), 1000)
    _heartbeat(link, RTL)
    health.see(_state(2000, 0, 40, 500), link, Progress(), 2000)
    assert events == [] and bus == []


def test_a_crash_loses_each_open_task_of_its_vehicle_and_nothing_is_left_to_wait_for():
    health, events, _bus = _health()
    link = _link()
    health.set_plan(VID, _mission())
    _heartbeat(link, AUTO)
    progress = Progress()
    progress.take_plan({10: VID, 11: VID, 12: OTHER, 13: VID})
    progress.completed[13] = 500
    health.see(_state(1000, 0, 0, 500), link, progress, 1000)
    assert not health.cannot_complete(progress)
    health.see(_state(2000, 0, 40, 8, VerticalSpeed=-6.0), link, progress, 2000)
    health.see(_state(3000, 0, 60, 1, Airspeed=0.0), link, progress, 3000)
    texts = [t for t, _lvl, _v in events]
    assert texts[0].startswith("vehicle 4 crashed: ground impact, sinking 6.0 m/s")
    assert texts[1:] == ["task 10 lost: vehicle 4 crashed", "task 11 lost: vehicle 4 crashed"]
    assert {lvl for _t, lvl, _v in events} == {"ERROR"}
    assert health.crashed == {VID} and health.lost == {10: VID, 11: VID}
    assert not health.cannot_complete(progress)  # task 12 of vehicle 5 may still complete
    progress.completed[12] = 4000
    assert health.cannot_complete(progress)
    assert health.end_text() == "flight cannot complete: tasks [10, 11] lost with crashed vehicle 4"


def test_the_ground_is_learnt_where_a_vehicle_said_it_stood():
    health, events, _bus = _health()
    link = _link()
    assert health.sample(_state(0, 0, 0, 300), link, False, 0) is None  # no HEARTBEAT yet
    _heartbeat(link, AUTO)
    link.assembler.landed_state = 1  # ON_GROUND, at 300 m MSL
    health.see(_state(0, 0, 0, 300, Airspeed=0.0), link, Progress(), 0)
    link.assembler.landed_state = 2
    health.see(_state(1000, 0, 0, 340, Airspeed=20.0), link, Progress(), 1000)  # airborne
    health.see(_state(2000, 0, 0, 312, Airspeed=20.0, VerticalSpeed=-1.0), link, Progress(), 2000)
    assert events == []  # 12 m up, sinking gently: flying
    health.see(_state(3000, 0, 0, 305, VerticalSpeed=-5.0), link, Progress(), 3000)
    assert events and "5 m above the ground (305 m MSL)" in events[0][0]
