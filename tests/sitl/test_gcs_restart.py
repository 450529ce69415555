"""A restarted vehicle: the demo is flown with each aircraft in its own sim process; one process
is killed (mid-mission, or as its mission is accepted) and a new one started at the aircraft's
last position. The gcs sees the empty mission (or the outage across its upload), uploads the
vehicle's MissionCommand again (the rest, from the waypoint it was flying to), and every task
still completes."""

from __future__ import annotations

import asyncio
import time
from dataclasses import replace

import pytest

from gcs.scenario_vehicles import sim_specs
from gcs.station import Station
from gcs.telemetry import TelemetryAssembler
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


def _restarted(specs, vid: int, station) -> object:
    """A spec of vehicle ``vid`` that starts where the station last saw it, as it flew."""
    last = station.fleet.vehicle(vid).last_state
    _, lat, lon, alt = station.vehicles[vid].track[-1]
    init = replace(
        specs[vid].initial,
        lat_deg=lat,
        lon_deg=lon,
        alt_m=alt,
        heading_deg=last.Heading,
        airspeed_mps=max(last.Airspeed, specs[vid].min_speed_mps),
    )
    return replace(specs[vid], initial=init)


def _fly_demo(kill_when, procs: dict | None = None) -> tuple[Station, bool, dict]:
    """Fly the demo, one sim process per aircraft (put in ``procs``); kill the vehicle
    ``kill_when(station)`` names (None: not yet), start it again where it was once the gcs has
    it lost, fly on."""
    scenario = load_scenario(DEMO)
    specs = {s.id: s for s in sim_specs(scenario)}
    port = _free_port()
    station = Station(scenario, speedup=SPEEDUP, say=lambda _t: None)
    procs = {} if procs is None else procs
    procs.update({vid: SimProcess([s], gcs_port=port, speedup=SPEEDUP) for vid, s in specs.items()})
    seen: dict[str, object] = {}

    async def body() -> bool:
        flight = asyncio.create_task(station.fly([f"udpin://127.0.0.1:{port}"], timeout_s=100))
        await _wait(lambda: kill_when(station) is not None or flight.done(), 60, "the victim")
        vid = kill_when(station)
        assert vid is not None, "the flight ended before the vehicle to restart was found"
        link = station.fleet.vehicle(vid)
        seen["vid"] = vid
        seen["wp"] = link.last_state.CurrentWaypoint if link.last_state else None
        procs[vid].kill()
        procs[vid].stop()
        await _wait(lambda: link.lost, 5, "the killed vehicle reported lost")
        spec = _restarted(specs, vid, station)
        procs[vid] = await asyncio.to_thread(SimProcess, [spec], gcs_port=port, speedup=SPEEDUP)
        return await flight

    try:
        ok = asyncio.run(asyncio.wait_for(body(), 110))
    finally:
        for p in procs.values():
            p.stop()
    return station, ok, seen


@pytest.mark.timeout(120)
def test_a_vehicle_restarted_mid_mission_gets_the_rest_of_its_plan_and_its_tasks_complete():
    def mid_mission(station) -> int | None:
        fleet = station.fleet
        if fleet is None:
            return None
        for vid, link in fleet.vehicles.items():
            mine = [t for t, v in station.progress.assigned.items() if v == vid]
            open_tasks = [t for t in mine if t not in station.progress.completed]
            if link.mission and link.progress.current >= 3 and open_tasks:
                return vid
        return None

    station, ok, seen = _fly_demo(mid_mission)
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


@pytest.mark.timeout(120)
def test_a_vehicle_restarted_between_its_upload_and_its_start_is_sent_its_mission_again(
    monkeypatch,
):
    """The autopilot reboots as its mission is accepted: the start goes to a vehicle that no
    longer holds it (a real autopilot would refuse it, DENIED). The gcs notices the outage,
    uploads the mission again once the vehicle is back, starts it, and the tasks complete."""
    victim = 2
    accepted: list[int] = []
    procs: dict = {}
    set_mission = TelemetryAssembler.set_mission

    def and_reboot(self, mission) -> None:
        set_mission(self, mission)
        if self.entity_id == victim:
            accepted.append(mission.command_id)
            if len(accepted) == 1:
                procs[victim].kill()  # before the gcs can start it

    monkeypatch.setattr(TelemetryAssembler, "set_mission", and_reboot)
    station, ok, _seen = _fly_demo(lambda _station: victim if accepted else None, procs)
    prog = station.progress
    assert ok, (station.errors, station.resumed)
    assert set(prog.assigned) <= set(prog.completed)
    command_id = accepted[0]
    uploads = station.vehicles[victim].uploads
    assert [u.command_id for u in uploads] == [command_id], uploads  # one that went through
    assert len(accepted) == 2, accepted  # accepted by the vehicle before and after its restart
    texts = [e["text"] for e in station.events if e["vehicle"] == victim]
    assert any("fell silent during mission" in t for t in texts), texts


def _free_port() -> int:
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]
