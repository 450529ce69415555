"""A vehicle that stops talking for 10 s (the impairment proxy black-holes it both ways): the gcs
reports it lost within ~3 s, the other vehicle keeps flying its mission and reporting, and the
silent one is recovered when it speaks again. The silent vehicle has the sim's GCS-loss failsafe
on (RTL after 5 s), so the gcs finds it returning home when it comes back."""

from __future__ import annotations

import time

import pytest
from gcs_link_support import aircraft, flying, free_port, mission_command, run, until

from gcs.link import Fleet, LinkEvent, link_status
from gcs.network.udp_impairment import ImpairmentProxy
from services.messages import cmasi

SPEEDUP = 20.0
BLACKOUT_S = 10.0
LEG = [(0.0, 3000.0), (3000.0, 3000.0), (3000.0, 0.0), (0.0, 0.0)] * 3


@pytest.mark.timeout(60)
def test_a_silent_vehicle_is_lost_within_3_s_the_other_flies_on_and_it_recovers():
    p, p2 = free_port(), free_port()
    events: list[tuple[float, LinkEvent]] = []
    states: dict[int, list[cmasi.AirVehicleState]] = {1: [], 2: []}
    marks: dict[str, float] = {}

    async def body():
        with ImpairmentProxy(p, p2, max_seconds=55) as proxy:
            async with Fleet(
                [f"udpin://127.0.0.1:{p2}"],
                entity_ids=[1, 2],
                on_state=lambda s: states[s.ID].append(s),
                on_event=lambda e: events.append((time.monotonic(), e)),
            ) as fleet:
                with flying([aircraft(1), aircraft(2, north_m=5000)], p, SPEEDUP) as runner:
                    sim2 = runner.vehicle(2)
                    for name, value in (
                        ("FS_GCS_ENABL", 1),
                        ("FS_LONG_TIMEOUT", 5),
                        ("FS_LONG_ACTN", 1),
                    ):
                        assert sim2.params.set(name, value)
                    await fleet.wait_for([1, 2], timeout_s=15)
                    for vid, north in ((1, 0.0), (2, 5000.0)):
                        tasks = [[]] * len(LEG)
                        await fleet.fly(mission_command(vid, LEG, tasks, north0_m=north))
                    await until(
                        lambda: states[2] and states[2][-1].CurrentWaypoint > 1, 10, "v2 flying"
                    )
                    marks["silent"] = time.monotonic()
                    proxy.blackhole(runner.ports[2], BLACKOUT_S)
                    await until(lambda: fleet.vehicle(2).lost, 5, "vehicle 2 reported lost")
                    n1, n2 = len(states[1]), len(states[2])
                    wp1 = states[1][-1].CurrentWaypoint
                    await until(
                        lambda: time.monotonic() > marks["silent"] + BLACKOUT_S - 0.5,
                        BLACKOUT_S,
                        "the blackout",
                    )
                    during = (len(states[1]) - n1, len(states[2]) - n2)
                    wp1_after = states[1][-1].CurrentWaypoint
                    assert not fleet.vehicle(1).lost
                    await until(lambda: not fleet.vehicle(2).lost, 5, "vehicle 2 recovered")
                    marks["back"] = time.monotonic()
                    await until(lambda: len(states[2]) > n2 + 5, 5, "states from vehicle 2")
                    await until(lambda: not sim2.gcs_failsafe, 3, "failsafe cleared")
                    return during, wp1, wp1_after, sim2.gcs_failsafe, states[2][-1].Mode

    during, wp1, wp1_after, failsafe_on, mode2 = run(body(), 55)
    kinds = [(e.kind, e.entity_id) for _, e in events]
    assert kinds == [("found", 1), ("found", 2), ("lost", 2), ("recovered", 2)], kinds
    t_lost, lost = events[2]
    detection = t_lost - marks["silent"]
    print(f"lost reported {detection:.2f} s after the vehicle fell silent")
    assert detection <= 3.5
    assert link_status(lost).StatusType == cmasi.ServiceStatusType.Warning
    t_back, back = events[3]
    assert BLACKOUT_S - 0.5 < back.silent_s < BLACKOUT_S + 1.5
    assert link_status(back).StatusType == cmasi.ServiceStatusType.Information
    assert during[0] > 100 and during[1] == 0, during  # vehicle 1 reported on; 2 was silent
    assert wp1_after > wp1, "vehicle 1 kept flying its mission"
    assert not failsafe_on  # the gcs's heartbeats cleared it
    assert mode2 == cmasi.NavigationMode.Loiter  # it had RTLed on its own failsafe
