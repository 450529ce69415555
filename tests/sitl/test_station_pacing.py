"""At a speed-up the station asks each vehicle for its streams at wall rates: a sim streaming in
sim time at 150x would otherwise send some 2,400 messages per wall second per aircraft, which
overloads the gcs's loop (and a signing bridge) until command ACKs arrive too late."""

from __future__ import annotations

import pytest
from gcs_link_support import aircraft, flying, free_port, run

from gcs.link import Fleet
from gcs.station import Station
from gcs.stream_pacing import PACED_STREAMS
from services.scenario import load_scenario
from sim.telemetry import DEFAULT_INTERVALS, EXTENDED_SYS_STATE
from tests.conftest import SCENARIOS

ASSIGN = SCENARIOS / "openuxas/05_AssignTasks/AssignTasks_cfg.xml"


def _paced(speedup: float) -> tuple[Station, dict[int, dict[int, float]]]:
    port = free_port()
    station = Station(load_scenario(ASSIGN), speedup=speedup, say=lambda text: None)
    specs = [aircraft(1), aircraft(2, north_m=500.0)]
    with flying(specs, port, speedup=speedup) as runner:

        async def go():
            station.fleet = Fleet([f"udpin://127.0.0.1:{port}"], entity_ids=[1, 2])
            await station.fleet.start()
            try:
                await station.fleet.wait_for([1, 2], 20)
                await station._pace_telemetry()
            finally:
                await station.fleet.close()

        run(go(), 60)
        return station, {v.sysid: dict(v.telemetry.intervals) for v in runner.vehicles}


@pytest.mark.timeout(120)
def test_every_streamed_message_is_paced_to_its_wall_rate_at_a_speedup():
    station, intervals = _paced(60.0)
    assert station.warnings == []
    streamed = {m for m, iv in DEFAULT_INTERVALS.items() if iv > 0}
    assert set(PACED_STREAMS) == streamed | {EXTENDED_SYS_STATE}  # mavsdk asks for it
    for sysid in (1, 2):
        for msg_id, (default_s, wall_hz) in PACED_STREAMS.items():
            assert msg_id == EXTENDED_SYS_STATE or DEFAULT_INTERVALS[msg_id] == default_s
            assert intervals[sysid][msg_id] == pytest.approx(60.0 / wall_hz), (sysid, msg_id)


@pytest.mark.timeout(120)
def test_nothing_is_paced_in_real_time():
    station, intervals = _paced(1.0)
    assert station.warnings == []
    for sysid in (1, 2):
        assert intervals[sysid] == DEFAULT_INTERVALS | {EXTENDED_SYS_STATE: 1.0}  # mavsdk's
