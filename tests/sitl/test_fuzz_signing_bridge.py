"""Fuzzing the gcs's signing bridge (issue 7, items 5 and 6): 2000 seeded datagrams of random
bytes and mutated packets — signed with the key, with another key, and unsigned — sent to the
port the gcs listens on while a signed aircraft is connected. The bridge thread survives every
one, nothing it could not check reaches the gcs, and the aircraft is still flown afterwards."""

from __future__ import annotations

import asyncio
import random
import socket
import threading

import pytest
from gcs_link_support import aircraft, flying, free_port, mission_command, run, until
from test_fuzz_sim_endpoint import _mutate
from test_sim_client import mavlink

from gcs.link import Fleet
from vehicles.signing import MessageSigner, key_from_text

KEY = key_from_text("fuzzing the bridge")
DATAGRAMS = 2000
SEED = 11
FUZZ_SYSID = 77  # the fuzzer's own packets say they come from a system the gcs does not fly


def _pool() -> list[bytes]:
    """Packets to mutate: the same messages signed with the key, with another key, unsigned."""
    out = []
    for key in (KEY, key_from_text("another"), None):
        mav = mavlink.MAVLink(None, FUZZ_SYSID, 1)
        if key is not None:
            MessageSigner(key).install(mav)
        for msg in (
            mav.heartbeat_encode(1, 3, 217, 10, 4, 3),
            mav.global_position_int_encode(1, 0, 0, 500_000, 50_000, 0, 0, 0, 0),
            mav.mission_current_encode(3),
            mav.statustext_encode(6, b"fuzz"),
        ):
            out.append(msg.pack(mav))
            mav.seq = (mav.seq + 1) % 256
    return out


@pytest.mark.timeout(90)
def test_the_signing_bridge_survives_random_and_mutated_datagrams():
    port = free_port()
    states = []

    async def body():
        fleet = Fleet(
            [f"udpin://127.0.0.1:{port}"], entity_ids=[1], on_state=states.append, signing_key=KEY
        )
        async with fleet:
            with flying([aircraft(1)], port, 30.0, KEY):
                (v,) = await fleet.wait_for([1], timeout_s=10)
                (bridge,) = fleet.bridges
                rng = random.Random(SEED)
                pool = _pool()
                with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
                    for i in range(DATAGRAMS):
                        if i % 4 == 0:
                            data = rng.randbytes(rng.randint(1, 300))
                        else:
                            data = _mutate(rng, rng.choice(pool), pool)
                        sock.sendto(data, ("127.0.0.1", port))
                        if i % 50 == 0:
                            await asyncio.sleep(0.005)
                await asyncio.sleep(0.5)
                report = await fleet.fly(mission_command(1, [(0, 500), (400, 500)], [[], []]))
                await until(lambda: v.progress.finished, 25, "the mission after the fuzzing")
                alive = bridge._thread is not None and bridge._thread.is_alive()
                return bridge.stats, bridge.signer.stats, report, alive

    stats, signing, report, alive = run(body(), 80)
    assert alive and stats.errors == 0
    assert report.items == 4  # ArduPilot: home at 0, then the speed change and 2 waypoints
    rejected = sum(sum(c.values()) for c in stats.rejected.values())
    assert rejected + stats.bad > DATAGRAMS // 2  # most never got past the checks
    assert signing.bad_signature > 0 and signing.unsigned > 0
    assert all(s.ID == 1 and abs(s.Location.Latitude) > 1 for s in states)


@pytest.mark.timeout(20)
def test_a_failing_datagram_handler_does_not_end_the_bridge_thread(monkeypatch):
    from gcs.signing_bridge import SigningBridge

    port = free_port()
    bridge = SigningBridge(f"udpin://127.0.0.1:{port}", KEY)
    calls = []

    def broken(data: bytes) -> list[bytes]:
        calls.append(data)
        raise RuntimeError("a decoder bug")

    monkeypatch.setattr(bridge, "_verified", broken)
    bridge.open()
    bridge.start()
    try:
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
            for _ in range(3):
                sock.sendto(b"\xfd\x00", ("127.0.0.1", port))
        deadline = 50
        while bridge.stats.errors < 3 and deadline:
            deadline -= 1
            threading.Event().wait(0.05)
        assert bridge.stats.errors == 3 and len(calls) == 3
        assert bridge._thread is not None and bridge._thread.is_alive()
    finally:
        bridge.close()
