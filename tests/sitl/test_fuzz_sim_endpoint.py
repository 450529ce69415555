"""Fuzzing the sim's MAVLink endpoint over UDP loopback (issue 7, item 5): 2000 datagrams of
random bytes and mutated valid packets (bit flips, truncation, splices, junk tails, wrong
lengths), seeded. The vehicle counts them as bad, never crashes, and keeps answering."""

from __future__ import annotations

import random
import time

import pytest
from test_sim_client import Gcs, mavlink, square

DATAGRAMS = 2000
SEED = 7


def _valid_packets(gcs: Gcs) -> list[bytes]:
    """A few well-formed packets of the kinds a GCS sends, to mutate."""
    t, mav = gcs.target, gcs.mav
    msgs = [
        mav.heartbeat_encode(6, 8, 0, 0, 4),
        mav.mission_request_list_encode(t, 1, 0),
        mav.param_request_read_encode(t, 1, b"WP_RADIUS", -1),
        mav.param_request_list_encode(t, 1),
        mav.command_long_encode(t, 1, 520, 0, 1, 0, 0, 0, 0, 0, 0),
        mav.mission_request_int_encode(t, 1, 0, 0),
        mav.mission_ack_encode(t, 1, 0, 0),
        mav.system_time_encode(1_700_000_000_000_000, 0),
    ]
    return [m.pack(mav) for m in msgs]


def _mutate(rng: random.Random, packet: bytes, pool: list[bytes]) -> bytes:
    buf = bytearray(packet)
    op = rng.choice(["flip", "flips", "truncate", "splice", "tail", "length", "header", "double"])
    if op == "flip":
        buf[rng.randrange(len(buf))] ^= 1 << rng.randrange(8)
    elif op == "flips":
        for _ in range(rng.randint(2, 8)):
            buf[rng.randrange(len(buf))] = rng.randrange(256)
    elif op == "truncate":
        del buf[rng.randint(1, len(buf) - 1) :]
    elif op == "splice":
        other = rng.choice(pool)
        cut = rng.randint(1, len(buf) - 1)
        buf = buf[:cut] + other[rng.randint(0, len(other) - 1) :]
    elif op == "tail":
        buf += rng.randbytes(rng.randint(1, 40))
    elif op == "length":
        buf[1] = rng.randrange(256)  # payload length byte (v2: after the 0xFD magic)
    elif op == "header":
        at = rng.randint(2, 9)  # flags, seq, sysid, compid, msgid bytes
        buf[at] = rng.randrange(256)
    else:  # a good packet followed by a corrupt copy in one datagram
        bad = bytearray(packet)
        bad[-1] ^= 0xFF
        buf += bad
    return bytes(buf)


@pytest.mark.timeout(90)
def test_random_and_mutated_packets_are_counted_and_the_vehicle_keeps_answering(rig):
    runner, gcs, v = rig
    rng = random.Random(SEED)
    pool = _valid_packets(gcs)
    before = (v.link.stats.rx_datagrams, v.link.stats.rx_bad + v.link.stats.rx_truncated)
    for k in range(DATAGRAMS):
        if k % 2:
            gcs.send_raw(rng.randbytes(rng.randint(1, 300)))
        else:
            gcs.send_raw(_mutate(rng, rng.choice(pool), pool))
        if k % 25 == 24:
            time.sleep(0.002)  # stay within the socket buffer: measure the parser, not the kernel
            gcs.recv(0.0001)
    deadline = time.monotonic() + 10.0
    while v.link.stats.rx_datagrams - before[0] < DATAGRAMS * 0.95 and time.monotonic() < deadline:
        gcs.recv(0.05)

    stats = v.link.stats
    received = stats.rx_datagrams - before[0]
    rejected = stats.rx_bad + stats.rx_truncated - before[1]
    assert received >= DATAGRAMS * 0.95, (received, stats)
    assert rejected >= DATAGRAMS * 0.6, (rejected, stats)
    assert runner._thread is not None and runner._thread.is_alive()

    # Answers the barrage provoked (its good packets' replies) must not pass for new ones.
    drain_end = time.monotonic() + 1.0
    while time.monotonic() < drain_end:
        gcs.recv(0.05)
    # It still talks: a fresh heartbeat, a mission list, a parameter, a whole upload.
    gcs.log.clear()
    assert gcs.wait("HEARTBEAT", 5.0) is not None
    assert gcs.download() is not None  # MISSION_REQUEST_LIST answered, download completed
    gcs.send(gcs.mav.param_request_read_encode(gcs.target, 1, b"WP_RADIUS", -1))
    pv = gcs.wait("PARAM_VALUE", 5.0, lambda m: m.param_id == "WP_RADIUS")
    assert pv is not None
    init = v.spec.initial
    items = square(6, init.lat_deg, init.lon_deg)[:3]
    assert gcs.upload(items) == mavlink.MAV_MISSION_ACCEPTED
    assert len(gcs.download()) == 3
