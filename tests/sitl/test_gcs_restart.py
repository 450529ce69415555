"""A restarted vehicle: the demo is flown with each aircraft in its own sim process; mid-mission
one process is killed and a new one started at the aircraft's last position. The gcs sees the
empty mission, uploads the rest of the vehicle's MissionCommand from the waypoint it was flying
to, and every task still completes."""

from __future__ import annotations

import asyncio
import time
from dataclasses import replace

import pytest

from gcs.scenario_vehicles import sim_specs
from gcs.station import Station
from services.scenario import load_scenario
from sim.runner import SimProcess
from tests.conftest import ROOT

DEMO = ROOT / "gcs/demo/cfg_Demo.xml"
SPEEDUP = 30.0


async def _wait(predicate, timeout_s: float, what: str) -> None:
    end = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > end:
            raise AssertionError(f"timed out waiting for {what}")
        await asyncio.sleep(0.02)


@pytest.mark.timeout(120)
def test_a_vehicle_restarted_mid_mission_gets_the_rest_of_its_plan_and_its_tasks_complete():
    scenario = load_scenario(DEMO)
    specs = {s.id: s for s in sim_specs(scenario)}
    port = _free_port()
    station = Station(scenario, speedup=SPEEDUP, say=lambda _t: None)
    procs = {vid: SimProcess([spec], gcs_port=port, speedup=SPEEDUP) for vid, spec in specs.items()}
    seen: dict[str, object] = {}

    async def body() -> bool:
        flight = asyncio.create_task(station.fly([f"udpin://127.0.0.1:{port}"], timeout_s=100))

        def victim() -> int | None:
            fleet = station.fleet
            if fleet is None:
                return None
            for vid, link in fleet.vehicles.items():
                mine = [t for t, v in station.progress.assigned.items() if v == vid]
                open_tasks = [t for t in mine if t not in station.progress.completed]
                if link.mission and link.progress.current >= 3 and open_tasks:
                    return vid
            return None

        await _wait(lambda: victim() is not None or flight.done(), 60, "a vehicle mid-mission")
        vid = victim()
        assert vid is not None, "the flight ended before any vehicle was mid-mission"
        link = station.fleet.vehicle(vid)
        seen["vid"], seen["wp"] = vid, link.last_state.CurrentWaypoint
        procs[vid].kill()
        procs[vid].stop()
        await _wait(lambda: link.lost, 5, "the killed vehicle reported lost")
        last = link.last_state
        _, lat, lon, alt = station.vehicles[vid].track[-1]
        init = replace(
            specs[vid].initial,
            lat_deg=lat,
            lon_deg=lon,
            alt_m=alt,
            heading_deg=last.Heading,
            airspeed_mps=max(last.Airspeed, specs[vid].min_speed_mps),
        )
        spec = replace(specs[vid], initial=init)
        procs[vid] = await asyncio.to_thread(SimProcess, [spec], gcs_port=port, speedup=SPEEDUP)
        return await flight

    try:
        ok = asyncio.run(asyncio.wait_for(body(), 110))
    finally:
        for p in procs.values():
            p.stop()
    vid = seen["vid"]
    prog = station.progress
    assert ok, (station.errors, station.resumed)
    assert set(prog.assigned) <= set(prog.completed)
    assert [r[0] for r in station.resumed] == [vid], station.resumed
    _, command_id, first = station.resumed[0]
    assert first == seen["wp"], (first, seen)
    uploads = station.vehicles[vid].uploads
    assert uploads[-1].command_id == command_id and not uploads[-1].replaced
    kinds = [(e.kind, e.entity_id) for e in station.link_events if e.entity_id == vid]
    assert kinds[-2:] == [("lost", vid), ("recovered", vid)], kinds


def _free_port() -> int:
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]
