"""MissionCommand → MAVLink items (frames, speed changes, loiters, seq map) and zones → fence."""

import json
import math

from pymavlink.dialects.v20 import common as mav

from gcs.mission_items import fence_items, flight_order, mission_items, region_zones
from gcs.qgc_plan import plan_document
from services.geometry.frame import LocalFrame
from services.messages import cmasi

AGL, MSL = cmasi.AltitudeType.AGL, cmasi.AltitudeType.MSL


def wp(n, nxt, lat, speed=22.0, alt_type=AGL, tasks=(), actions=()):
    return cmasi.Waypoint(
        Number=n,
        NextWaypoint=nxt,
        Latitude=lat,
        Longitude=-80.0,
        Altitude=100.0,
        AltitudeType=alt_type,
        Speed=speed,
        AssociatedTasks=list(tasks),
        VehicleActionList=list(actions),
    )


def test_flight_order_follows_links_not_list_order():
    cmd = cmasi.MissionCommand(
        FirstWaypoint=1, WaypointList=[wp(3, 3, 0.3), wp(1, 2, 0.1), wp(2, 3, 0.2)]
    )
    assert [w.Number for w in flight_order(cmd)] == [1, 2, 3]


def test_items_frames_speed_changes_and_seq_map():
    loiter = cmasi.LoiterAction(
        Radius=150.0,
        Duration=-1,
        Direction=cmasi.LoiterDirection.CounterClockwise,
        Location=cmasi.Location3D(Latitude=0.4, Longitude=-80.0, Altitude=120.0, AltitudeType=MSL),
    )
    cmd = cmasi.MissionCommand(
        VehicleID=5,
        CommandID=9,
        FirstWaypoint=1,
        VehicleActionList=[cmasi.GimbalAngleAction(PayloadID=1, Elevation=-60.0)],
        WaypointList=[
            wp(1, 2, 0.1, tasks=[7]),
            wp(2, 3, 0.2, tasks=[7]),
            wp(3, 4, 0.3, speed=30.0, alt_type=MSL),
            wp(4, 4, 0.4, speed=30.0, actions=[loiter]),
        ],
    )
    m = mission_items(cmd)
    cmds = [it.command for it in m.items]
    assert cmds == [
        mav.MAV_CMD_DO_CHANGE_SPEED,
        mav.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW,
        mav.MAV_CMD_NAV_WAYPOINT,
        mav.MAV_CMD_NAV_WAYPOINT,
        mav.MAV_CMD_DO_CHANGE_SPEED,
        mav.MAV_CMD_NAV_WAYPOINT,
        mav.MAV_CMD_NAV_WAYPOINT,
        mav.MAV_CMD_NAV_LOITER_UNLIM,
    ]
    assert [it.seq for it in m.items] == list(range(8)) and m.items[0].current == 1
    nav = [it for it in m.items if it.command == mav.MAV_CMD_NAV_WAYPOINT]
    assert [it.frame for it in nav] == [6, 6, 5, 6]
    assert nav[0].x == 1_000_000 and nav[0].y == -800_000_000 and math.isnan(nav[0].param4)
    assert m.items[4].param2 == 30.0
    assert m.items[7].param3 == -150.0 and m.items[7].frame == 5 and m.items[7].z == 120.0
    assert [m.waypoint_of_seq[s] for s in range(8)] == [1, 1, 1, 2, 3, 3, 4, 4]
    assert m.tasks_at(3) == [7] and m.tasks_at(6) == []
    assert m.untranslated == []


def test_fence_from_zones_with_padding_and_circles():
    f = LocalFrame(25.0, -80.0)
    lat, lon = f.to_latlon(0, 0)
    rect = cmasi.KeepInZone(
        ZoneID=1,
        Boundary=cmasi.Rectangle(
            CenterPoint=cmasi.Location3D(Latitude=lat, Longitude=lon),
            Width=2000,
            Height=1000,
            Rotation=30,
        ),
    )
    circle = cmasi.KeepOutZone(
        ZoneID=2,
        Padding=50,
        Boundary=cmasi.Circle(
            CenterPoint=cmasi.Location3D(Latitude=lat, Longitude=lon), Radius=100
        ),
    )
    region = cmasi.OperatingRegion(ID=10, KeepInAreas=[1], KeepOutAreas=[2, 99])
    keep_in, keep_out = region_zones(region, {1: rect}, {2: circle})
    items = fence_items(keep_in, keep_out, f)
    assert [it.command for it in items] == [mav.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION] * 4 + [
        mav.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION
    ]
    assert all(it.param1 == 4 for it in items[:4]) and items[4].param1 == 150.0
    assert all(it.mission_type == mav.MAV_MISSION_TYPE_FENCE for it in items)
    corners = [f.to_ne(it.lat, it.lon) for it in items[:4]]
    assert max(math.hypot(n, e) for n, e in corners) == pytest_approx(math.hypot(1000, 500))
    # rotated 30° clockwise: the north extent is 1000 sin 30° + 500 cos 30°, not 500
    assert max(abs(n) for n, _ in corners) == pytest_approx(1000 * 0.5 + 500 * math.sqrt(3) / 2)


def pytest_approx(x):
    import pytest

    return pytest.approx(x, abs=1.0)


def test_qgc_plan_document_shape():
    f = LocalFrame(25.0, -80.0)
    cmd = cmasi.MissionCommand(
        VehicleID=1, FirstWaypoint=1, WaypointList=[wp(1, 2, 25.01), wp(2, 2, 25.02)]
    )
    zone = cmasi.KeepOutZone(
        ZoneID=2,
        Boundary=cmasi.Polygon(
            BoundaryPoints=[
                cmasi.Location3D(Latitude=25.0, Longitude=-80.0),
                cmasi.Location3D(Latitude=25.0, Longitude=-79.99),
                cmasi.Location3D(Latitude=25.01, Longitude=-79.99),
            ]
        ),
    )
    doc = plan_document(mission_items(cmd), (25.0, -80.0, 0.0), [], [zone], f)
    json.dumps(doc)  # serialisable (NaN yaw written as null)
    assert doc["fileType"] == "Plan" and doc["mission"]["version"] == 2
    items = doc["mission"]["items"]
    assert [i["command"] for i in items] == [178, 16, 16]
    assert items[1]["params"][3] is None and items[1]["params"][4] == 25.01
    (poly,) = doc["geoFence"]["polygons"]
    assert poly["inclusion"] is False and len(poly["polygon"]) == 3
