"""A vehicle that falls silent is reported lost once silent for more than 3 s while the others keep
reporting, and is picked up again when it comes back (here: its sim process is SIGKILLed, then a
new one is started with the same aircraft)."""

from __future__ import annotations

import time

import pytest
from gcs_link_support import aircraft, flying, free_port, run, until

from gcs.link import Fleet, LinkEvent, link_status
from services.messages import cmasi
from sim.runner import SimProcess

SPEEDUP = 20.0


@pytest.mark.timeout(60)
def test_a_killed_vehicle_is_reported_lost_the_other_keeps_reporting_and_a_restart_recovers_it():
    port = free_port()
    events: list[tuple[float, LinkEvent]] = []
    counts = {1: 0, 2: 0}
    marks: dict[str, float] = {}

    def on_state(s: cmasi.AirVehicleState) -> None:
        counts[s.ID] += 1

    async def body():
        async with Fleet(
            [f"udpin://127.0.0.1:{port}"],
            entity_ids=[1, 2],
            on_state=on_state,
            on_event=lambda e: events.append((time.monotonic(), e)),
        ) as fleet:
            with flying([aircraft(1)], port, SPEEDUP):
                proc = SimProcess([aircraft(2, north_m=2000)], gcs_port=port, speedup=SPEEDUP)
                try:
                    await fleet.wait_for([1, 2], timeout_s=15)
                    await until(lambda: counts[2] > 10, 5, "states from vehicle 2")
                    marks["killed"] = time.monotonic()
                    proc.kill()
                    await until(lambda: fleet.vehicle(2).lost, 6, "vehicle 2 reported lost")
                    before = dict(counts)
                    await until(lambda: counts[1] > before[1] + 40, 5, "vehicle 1 reporting on")
                    assert counts[2] == before[2], "no states from a lost vehicle"
                    assert not fleet.vehicle(1).lost
                finally:
                    proc.stop()
                proc = SimProcess([aircraft(2, north_m=2000)], gcs_port=port, speedup=SPEEDUP)
                try:
                    marks["restarted"] = time.monotonic()
                    await until(lambda: not fleet.vehicle(2).lost, 10, "vehicle 2 recovered")
                    n = counts[2]
                    await until(lambda: counts[2] > n + 10, 5, "states from vehicle 2 again")
                    last = fleet.vehicle(2).last_state
                finally:
                    proc.stop()
                return last

    last = run(body(), 50)
    kinds = [(e.kind, e.entity_id) for _, e in events]
    assert kinds == [("found", 1), ("found", 2), ("lost", 2), ("recovered", 2)], kinds
    t_lost, lost = events[2]
    detection = t_lost - marks["killed"]
    assert 3.0 <= lost.silent_s <= 3.5
    assert detection <= 3.5, f"lost reported {detection:.2f} s after the kill"
    status = link_status(lost)
    assert status.StatusType == cmasi.ServiceStatusType.Warning
    assert status.Info[0].Key == "vehicle 2" and "link lost" in status.Info[0].Value
    t_back, back = events[3]
    assert back.silent_s > 3.0 and t_back > marks["restarted"]
    assert link_status(back).StatusType == cmasi.ServiceStatusType.Information
    assert last.ID == 2 and last.Time < 60_000  # the new process's clock started again at 0
