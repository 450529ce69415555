"""The gcs speaks each autopilot's dialect to the sim: 05_AssignTasks' planned missions (each opens
with a DO_CHANGE_SPEED, the item a real ArduPlane would overwrite at seq 0) are uploaded to
aircraft that behave as ArduPilot and as PX4 (the vehicle spec's `autopilot`), downloaded back
and compared item by item with the plan: nothing dropped, reordered or changed, and on ArduPilot
the plan starts at seq 1 behind the home item. Then one aircraft of each flies a short mission:
MISSION_CURRENT / MISSION_ITEM_REACHED land on the plan's waypoints (never ArduPilot's home) and
the HEARTBEAT reads in the autopilot's own mode names."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
from gcs_link_support import aircraft, flying, free_port, mission_command, run, until

from gcs.link import Fleet
from gcs.mission_items import mission_items
from gcs.plan_record import PlanRecord
from gcs.scenario_vehicles import sim_specs
from services.bus import Bus
from services.messages import cmasi
from services.runner import build
from services.scenario import load_scenario
from tests.conftest import SCENARIOS

ASSIGN = SCENARIOS / "openuxas/05_AssignTasks/AssignTasks_cfg.xml"
SPEEDUP = 40.0
AUTOPILOT_ID = {"ardupilot": 3, "px4": 12}
MISSION_MODE = {"ardupilot": "AUTO", "px4": "AUTO.MISSION"}


@pytest.fixture(scope="module")
def assign():
    """05_AssignTasks planned offline: (scenario, its MissionCommands)."""
    scenario = load_scenario(ASSIGN)
    bus = Bus()
    record = PlanRecord(bus)
    services = build(scenario, bus)
    services.run()
    cmds = [m for _, r in record.answered(services) for m in r.MissionCommandList if m]
    assert {c.VehicleID for c in cmds} == {1, 2} and all(c.WaypointList for c in cmds)
    return scenario, cmds


def _fields(item) -> tuple:
    """What must come back unchanged: command, frame, params 1-4 (float32, NaN as a marker), x,
    y, z."""

    def f(v: float):
        return "nan" if math.isnan(v) else round(float(v), 3)

    return (
        item.command,
        item.frame,
        *(f(getattr(item, f"param{k}")) for k in range(1, 5)),
        item.x,
        item.y,
        f(item.z),
    )


def _distance_m(lat_e7: int, lon_e7: int, lat: float, lon: float) -> float:
    north = (lat_e7 / 1e7 - lat) * 111_320.0
    east = (lon_e7 / 1e7 - lon) * 111_320.0 * math.cos(math.radians(lat))
    return math.hypot(north, east)


@pytest.mark.timeout(60)
@pytest.mark.parametrize("autopilot", ["ardupilot", "px4"])
def test_assign_tasks_missions_download_back_item_by_item(assign, autopilot):
    scenario, cmds = assign
    specs = [replace(s, autopilot=autopilot) for s in sim_specs(scenario)]
    port = free_port()

    async def body():
        async with Fleet([f"udpin://127.0.0.1:{port}"], entity_ids=[1, 2]) as fleet:
            with flying(specs, port, SPEEDUP):
                await fleet.wait_for([1, 2], timeout_s=15)
                out = {}
                for cmd in cmds:
                    link = fleet.vehicle(cmd.VehicleID)
                    report = await fleet.fly(cmd)
                    out[cmd.VehicleID] = (
                        link.assembler.autopilot,
                        report,
                        await link.download(),
                        await link.verify(),
                        link.mission,
                    )
                return out

    got = run(body(), 50)
    for cmd in cmds:
        heard, report, downloaded, differences, uploaded = got[cmd.VehicleID]
        assert heard == AUTOPILOT_ID[autopilot], f"the sim's HEARTBEAT says autopilot {heard}"
        plan = mission_items(cmd).items  # what the MissionCommand translates to, on its own
        home = autopilot == "ardupilot"
        assert report.items == len(plan) + home and uploaded.home == home
        assert [i.seq for i in downloaded] == list(range(len(plan) + home))
        # every plan item back, in order, unchanged, from seq 1 on ArduPilot (0 on PX4)
        assert [_fields(i) for i in downloaded[home:]] == [_fields(i) for i in plan]
        assert plan[0].command == 178 and downloaded[int(home)].command == 178
        if home:  # item 0 is the vehicle's home (whatever it wrote there): at its start
            spec = next(s for s in specs if s.id == cmd.VehicleID)
            h = downloaded[0]
            assert h.command == 16
            assert _distance_m(h.x, h.y, spec.initial.lat_deg, spec.initial.lon_deg) < 500.0
        assert differences == []


@pytest.mark.timeout(60)
@pytest.mark.parametrize("autopilot", ["ardupilot", "px4"])
def test_flown_items_map_to_the_plan_and_modes_read_in_the_autopilots_words(autopilot):
    spec = replace(aircraft(5), autopilot=autopilot)
    port = free_port()
    states: list[cmasi.AirVehicleState] = []
    box = [(0.0, 700.0), (600.0, 700.0), (600.0, 0.0)]

    async def body():
        async with Fleet(
            [f"udpin://127.0.0.1:{port}"],
            entity_ids=[5],
            on_state=states.append,
            verify_uploads=True,  # what --verify-upload turns on
        ) as fleet:
            with flying([spec], port, SPEEDUP):
                (v,) = await fleet.wait_for([5], timeout_s=10)
                report = await fleet.fly(mission_command(5, box, [[], [31], [32]], command_id=3))
                mode = v.assembler.mode_name
                await until(lambda: v.progress.finished, 25, "the mission to finish")
                return v, mode, report

    v, mode, report = run(body(), 50)
    assert report.differences == [] and report.items == 4 + (autopilot == "ardupilot")
    first = v.mission.first_seq
    assert first == (1 if autopilot == "ardupilot" else 0)
    assert mode == MISSION_MODE[autopilot]
    assert v.progress.reached and min(v.progress.reached) >= first, v.progress.reached
    assert v.progress.waypoints_reached == [1, 2, 3]
    shown = [s.CurrentWaypoint for s in states if s.CurrentWaypoint]
    assert shown and shown[0] == 1 and set(shown) == {1, 2, 3}
