"""Lossy links: the seeded impairment proxy (gcs/network/udp_impairment.py) between the gcs
and the sim. Mission and fence uploads complete at 30 % loss each way, and 05_AssignTasks is
flown to all tasks complete at 20 % loss each way (250x: ~45 s wall)."""

from __future__ import annotations

import asyncio
import socket
import time

import pytest
from gcs_link_support import aircraft, flying, free_port, mission_command, run
from test_gcs_link_mission import BOX, TASKS, zones

from gcs.link import Fleet
from gcs.network.udp_impairment import Impairment, ImpairmentProxy
from gcs.scenario_vehicles import sim_specs
from gcs.station import Station
from services.scenario import load_scenario
from sim.runner import SimProcess
from tests.conftest import SCENARIOS

ASSIGN = SCENARIOS / "openuxas/05_AssignTasks/AssignTasks_cfg.xml"
SPEEDUP = 250.0


def _pump(loss: float, seed: int, n: int = 2000) -> tuple[int, int, int]:
    """Send n datagrams vehicle → gcs through a proxy; (received by the gcs, dropped, duplicated)."""
    p, p2 = free_port(), free_port()
    gcs = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    gcs.bind(("127.0.0.1", p2))
    veh = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    veh.bind(("127.0.0.1", 0))
    imp = Impairment(drop=loss, duplicate=0.1, reorder=0.1, delay_s=0.001)
    got = 0

    def drain(wait_s: float) -> int:
        gcs.settimeout(wait_s)
        k = 0
        try:
            while True:
                gcs.recvfrom(100)
                k += 1
        except TimeoutError:
            return k

    with ImpairmentProxy(p, p2, down=imp, seed=seed, max_seconds=20) as proxy:
        for i in range(n):
            veh.sendto(i.to_bytes(4, "big"), ("127.0.0.1", p))
            if i % 20 == 19:
                got += drain(0.003)  # a loopback socket buffers only a few hundred datagrams
        got += drain(0.3)
        st = proxy.stats.down
    gcs.close()
    veh.close()
    assert st.received == n, "the proxy read every datagram"
    return got, st.dropped, st.duplicated


@pytest.mark.timeout(30)
def test_proxy_drops_and_duplicates_as_seeded_and_stops_by_itself():
    a, b = _pump(0.3, seed=5), _pump(0.3, seed=5)
    assert a[1:] == b[1:], "same seed, same decisions"
    got, dropped, duplicated = a
    assert 0.25 < dropped / 2000 < 0.35
    assert got == 2000 - dropped + duplicated
    proxy = ImpairmentProxy(free_port(), free_port(), max_packets=10, max_seconds=0.3)
    proxy.start()
    time.sleep(0.6)
    assert proxy._thread is not None and not proxy._thread.is_alive()
    assert proxy.finished_by == "max_seconds"
    proxy.stop()


@pytest.mark.timeout(120)
def test_mission_and_fence_uploads_complete_at_30_percent_loss_each_way():
    p, p2 = free_port(), free_port()
    lossy = Impairment(drop=0.3)

    async def body():
        with ImpairmentProxy(p, p2, down=lossy, up=lossy, seed=7, max_seconds=100) as proxy:
            async with Fleet([f"udpin://127.0.0.1:{p2}"], entity_ids=[3]) as fleet:
                with flying([aircraft(3)], p, 20.0) as runner:
                    await fleet.wait_for([3], timeout_s=20)
                    reports = []
                    for k in range(1):
                        cmd = mission_command(3, BOX * 2, TASKS * 2, command_id=20 + k)
                        reports.append(await fleet.fly(cmd, zones(), timeout_s=10))
                    v = runner.vehicles[0]
                    return reports, len(v.autopilot.mission), len(v.fence.zones), proxy.stats

    reports, items, zones_loaded, stats = run(body(), 110)
    assert [r.items for r in reports] == [items] and items == 10  # the ArduPilot home + 9
    assert all(r.fence_items == 5 for r in reports) and zones_loaded == 2
    assert stats.down.dropped > 0 and stats.up.dropped > 0
    assert 0.25 < stats.down.dropped / stats.down.received < 0.35  # thousands: near 30 %
    print("uploads at 30 % loss:", [f"{r.seconds:.1f} s" for r in reports])


@pytest.mark.timeout(180)
def test_assign_tasks_flown_to_all_tasks_complete_at_20_percent_loss_each_way():
    scenario = load_scenario(ASSIGN)
    p, p2 = free_port(), free_port()
    lossy = Impairment(drop=0.2, duplicate=0.02, reorder=0.02)
    station = Station(scenario, speedup=SPEEDUP, say=lambda _t: None)
    with (
        ImpairmentProxy(p, p2, down=lossy, up=lossy, seed=11, max_seconds=170) as proxy,
        SimProcess(sim_specs(scenario), gcs_port=p, speedup=SPEEDUP),
    ):
        ok = asyncio.run(station.fly([f"udpin://127.0.0.1:{p2}"], timeout_s=120))
    prog = station.progress
    assert ok and prog.assigned and set(prog.assigned) <= set(prog.completed), station.errors
    assert len(prog.completed) == 5
    assert station.errors == [] or all("refused payload" in e for e in station.errors)
    assert proxy.stats.down.dropped > 1000 and proxy.stats.up.dropped > 10
