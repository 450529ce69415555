"""What the gcs does with a vehicle that says no: a refused fence ends in a LinkError naming the
vehicle and the reason, and a vehicle that refuses payload items (gimbal, ROI) still gets the
route, with what was left out reported. Also: reaching a vehicle by udpout to its own port."""

from __future__ import annotations

import pytest
from gcs_link_support import aircraft, flying, free_port, mission_command, run

from gcs.link import Fleet, LinkError
from gcs.mission_items import MissionItem
from services.messages import cmasi

SPEEDUP = 20.0


@pytest.mark.timeout(30)
def test_a_refused_fence_names_the_vehicle_and_payload_items_go_up_with_the_route():
    port = free_port()

    async def body():
        async with Fleet([f"udpin://127.0.0.1:{port}"], entity_ids=[3]) as fleet:
            with flying([aircraft(3)], port, SPEEDUP):
                (v,) = await fleet.wait_for([3], timeout_s=10)
                two_vertex_polygon = [
                    MissionItem(
                        seq=i,
                        command=5001,
                        frame=0,
                        param1=2,
                        x=453000000 + 1000 * i,
                        y=-1210000000,
                        mission_type=1,
                    )
                    for i in range(2)
                ]
                with pytest.raises(
                    LinkError, match=r"vehicle 3 \(sysid 3\): fence upload refused: \w+"
                ):
                    await fleet.fly(
                        mission_command(3, [(0, 500)], [[]]), two_vertex_polygon, timeout_s=5
                    )
                assert v.mission is None  # nothing was adopted

                cmd = mission_command(3, [(0, 500), (500, 500)], [[], [8]])
                cmd.WaypointList[0].VehicleActionList.append(
                    cmasi.GimbalAngleAction(Azimuth=0, Elevation=-45)
                )
                cmd.WaypointList[1].VehicleActionList.append(
                    cmasi.GimbalStareAction(
                        Starepoint=cmasi.Location3D(Latitude=45.3, Longitude=-121.0)
                    )
                )
                report = await fleet.fly(cmd, timeout_s=5)
                return v, report

    v, report = run(body(), 25)
    # the payload items go up with the route (the sim accepts and passes over them), after the
    # home item an ArduPilot (the test aircraft's autopilot) keeps at 0
    assert report.dropped == [] and v.mission.home
    assert [i.command for i in v.mission.items] == [16, 178, 16, 1000, 16, 195]
    assert v.mission.waypoint_of_seq == {0: 1, 1: 1, 2: 1, 3: 1, 4: 2, 5: 2}
    assert v.mission.tasks_at(4) == [8] and v.mission.tasks_at(0) == []


@pytest.mark.timeout(30)
@pytest.mark.parametrize("signing_key", [None, bytes(range(32))], ids=["plain", "signed"])
def test_udpout_to_the_vehicles_own_port(signing_key):
    """The sim answers whoever talks to it, so a gcs can reach it with udpout to its port (the
    signing bridge speaks first too, so a signed aircraft hears the gcs)."""
    unused = free_port()

    async def body():
        with flying([aircraft(9)], unused, SPEEDUP, signing_key) as runner:
            url = f"udpout://127.0.0.1:{runner.ports[9]}"
            async with Fleet([url], entity_ids=[9], signing_key=signing_key) as fleet:
                (v,) = await fleet.wait_for([9], timeout_s=10)
                report = await fleet.fly(mission_command(9, [(0, 500)], [[]]), timeout_s=5)
                return v.sysid, report.items, runner.vehicles[0].link.stats.rx_rejected

    assert run(body(), 25) == (9, 3, 0)  # home, DO_CHANGE_SPEED, the waypoint
