"""Mission-protocol robustness and command handling of a live simulated aircraft, through UDP:
out-of-order and duplicate items, MISSION_COUNT mid-upload, a timeout mid-upload (old mission
kept), error ACKs, garbage and truncated packets, fence breach, commands and parameters."""

from __future__ import annotations

import math
import os
import random
import time

import pytest
from test_sim_client import mavlink, square

ACCEPTED = mavlink.MAV_MISSION_ACCEPTED


def _items(v, n=4):
    init = v.spec.initial
    return square(6, init.lat_deg, init.lon_deg)[:n]


def _request(gcs, seq=None, timeout=2.0):
    m = gcs.wait({"MISSION_REQUEST_INT", "MISSION_ACK"}, timeout)
    assert m is not None and m.get_type() == "MISSION_REQUEST_INT", m
    if seq is not None:
        assert m.seq == seq
    return m


@pytest.mark.timeout(60)
def test_an_item_ahead_is_re_requested_and_a_duplicate_ignored(rig):
    _, gcs, v = rig
    items = _items(v, 3)
    gcs.send(gcs.mav.mission_count_encode(gcs.target, 1, 3, 0))
    _request(gcs, 0)
    gcs.send(gcs.item(1, items[1]))  # out of order: item 0 is still wanted, at once
    _request(gcs, 0, timeout=0.2)
    gcs.send(gcs.item(0, items[0]))
    _request(gcs, 1)
    gcs.send(gcs.item(0, items[0]))  # duplicate: no answer; item 1 is asked for on the timeout
    assert gcs.wait({"MISSION_REQUEST_INT", "MISSION_ACK"}, 0.15) is None
    _request(gcs, 1)
    gcs.send(gcs.item(1, items[1]))
    _request(gcs, 2)
    gcs.send(gcs.item(2, items[2]))
    ack = gcs.wait("MISSION_ACK")
    assert ack.type == ACCEPTED
    assert [m.seq for m in gcs.download()] == [0, 1, 2]
    assert v.mission.stats.out_of_order == 1 and v.mission.stats.duplicates == 1


@pytest.mark.timeout(60)
def test_a_gcs_answering_every_request_twice_uploads_without_an_echo(rig):
    """A GCS that sends each item twice (as one answers a re-request that crossed the item):
    each item is still asked for once, so the duplicates do not multiply (they used to draw a
    second request each, which MAVSDK counted as retries until it gave the upload up)."""
    _, gcs, v = rig
    items = _items(v, 6)
    gcs.send(gcs.mav.mission_count_encode(gcs.target, 1, len(items), 0))
    asked: list[int] = []
    while True:
        m = gcs.wait({"MISSION_REQUEST_INT", "MISSION_ACK"}, 2.0)
        assert m is not None, "the vehicle stopped answering"
        if m.get_type() == "MISSION_ACK":
            break
        asked.append(m.seq)
        gcs.send(gcs.item(m.seq, items[m.seq]))
        gcs.send(gcs.item(m.seq, items[m.seq]))
    assert m.type == ACCEPTED
    assert asked == list(range(len(items)))
    assert v.mission.stats.duplicates == len(items) - 1  # the last one's arrives after the ACK


@pytest.mark.timeout(60)
def test_mission_count_mid_upload_restarts_the_upload(rig):
    _, gcs, v = rig
    items = _items(v, 4)
    gcs.send(gcs.mav.mission_count_encode(gcs.target, 1, 4, 0))
    _request(gcs, 0)
    gcs.send(gcs.item(0, items[0]))
    _request(gcs, 1)
    assert gcs.upload(items[:2]) == ACCEPTED  # a new MISSION_COUNT(2) restarts from 0
    assert len(gcs.download()) == 2


@pytest.mark.timeout(60)
def test_timeout_mid_upload_keeps_the_old_mission(rig):
    _, gcs, v = rig
    old = _items(v, 3)
    assert gcs.upload(old) == ACCEPTED
    gcs.send(gcs.mav.mission_count_encode(gcs.target, 1, 4, 0))
    _request(gcs, 0)
    gcs.send(gcs.item(0, _items(v, 4)[3]))
    _request(gcs, 1)
    t0 = time.monotonic()
    # Silence: the vehicle re-requests item 1 (250 ms timeout, 5 retries), then gives up.
    rerequests = 0
    while True:
        m = gcs.wait({"MISSION_REQUEST_INT", "MISSION_ACK"}, 3.0)
        assert m is not None, "vehicle neither re-requested nor cancelled"
        if m.get_type() == "MISSION_ACK":
            break
        assert m.seq == 1
        rerequests += 1
    assert rerequests == 5
    assert m.type == mavlink.MAV_MISSION_OPERATION_CANCELLED
    assert 1.0 < time.monotonic() - t0 < 3.0
    got = gcs.download()
    first = v.dialect.first_item  # 1 where item 0 is ArduPilot's home (sim.dialects)
    kept = [(round(i[6] * 1e7), round(i[7] * 1e7)) for i in old]
    assert len(got) == 3 and [(x.x, x.y) for x in got][first:] == kept[first:]


@pytest.mark.timeout(60)
def test_bad_item_gets_an_error_ack_and_the_old_mission_stays(rig):
    _, gcs, v = rig
    old = _items(v, 2)
    assert gcs.upload(old) == ACCEPTED
    bad = [old[0], (21, 16, 0, 30, 0, 0, old[1][6], old[1][7], 0.0)]  # frame 21: unsupported
    assert gcs.upload(bad) == mavlink.MAV_MISSION_UNSUPPORTED_FRAME
    unknown = [(6, 31000, 0, 0, 0, 0, old[0][6], old[0][7], 0.0)]
    assert gcs.upload(unknown) == mavlink.MAV_MISSION_UNSUPPORTED
    assert len(gcs.download()) == 2


@pytest.mark.timeout(60)
def test_garbage_and_truncated_packets_are_ignored_and_counted(rig):
    runner, gcs, v = rig
    rng = random.Random(5)
    good = gcs.mav.param_request_read_encode(gcs.target, 1, b"WP_RADIUS", -1).pack(gcs.mav)
    for _ in range(200):
        gcs.send_raw(rng.randbytes(rng.randint(1, 300)))
    for cut in range(1, len(good)):
        gcs.send_raw(good[:cut])  # truncated packets
    corrupt = bytearray(good)
    corrupt[-1] ^= 0xFF  # bad CRC
    gcs.send_raw(bytes(corrupt))
    gcs.send_raw(b"\xfd" + os.urandom(40))  # a v2 start byte with a nonsense header
    gcs.send_raw(good)
    pv = gcs.wait("PARAM_VALUE", 5.0)
    assert pv is not None and pv.param_id == "WP_RADIUS"
    assert gcs.upload(_items(v, 2)) == ACCEPTED  # the protocol still works
    stats = v.link.stats
    assert stats.rx_bad > 0 and stats.rx_truncated > 0
    assert runner._thread is not None and runner._thread.is_alive()


@pytest.mark.timeout(60)
def test_fence_exclusion_breach_is_reported_and_triggers_rtl(rig):
    _, gcs, v = rig
    init = v.spec.initial
    from sim.geo import LocalFrame

    f = LocalFrame(init.lat_deg, init.lon_deg)
    # A keep-out box straddling the aircraft's start: breached at once.
    box = [(-600, -600), (-600, 600), (600, 600), (600, -600)]
    fence = [(6, 5002, 4, 0, 0, 0, *f.to_latlon(n, e), 0.0) for n, e in box]
    gcs.send(gcs.mav.param_set_encode(gcs.target, 1, b"FENCE_ACTION", 1.0, 9))
    pv = gcs.wait("PARAM_VALUE", 3.0, lambda m: m.param_id == "FENCE_ACTION")
    assert pv is not None and pv.param_value == 1.0
    assert gcs.upload(fence, mission_type=1) == ACCEPTED
    fs = gcs.wait("FENCE_STATUS", 10.0, lambda m: m.breach_status == 1)
    assert fs is not None and fs.breach_count >= 1 and fs.breach_type == 3
    hb = gcs.wait("HEARTBEAT", 5.0, lambda m: m.custom_mode == 11)
    assert hb is not None, "fence action RTL not taken"
    got = gcs.download(mission_type=1)
    assert [m.command for m in got] == [5002] * 4
    # A malformed polygon (vertex count 5 with 4 vertices) is refused; the old fence stays.
    bad = [(6, 5002, 5, 0, 0, 0, *f.to_latlon(n, e), 0.0) for n, e in box]
    assert gcs.upload(bad, mission_type=1) == mavlink.MAV_MISSION_INVALID_PARAM1
    assert len(gcs.download(mission_type=1)) == 4


@pytest.mark.timeout(60)
def test_commands_are_acknowledged_and_take_effect(rig):
    runner, gcs, v = rig
    assert gcs.command(176, 1, 10) == mavlink.MAV_RESULT_DENIED  # AUTO without a mission
    assert gcs.command(400, 0) == mavlink.MAV_RESULT_DENIED  # no normal disarm in flight
    assert gcs.command(400, 1) == mavlink.MAV_RESULT_ACCEPTED
    assert gcs.command(31999) == mavlink.MAV_RESULT_UNSUPPORTED
    assert gcs.command(512, 242) == mavlink.MAV_RESULT_ACCEPTED  # REQUEST_MESSAGE HOME
    home = gcs.wait("HOME_POSITION", 3.0)
    assert home is not None and abs(home.latitude - v.spec.initial.lat_deg * 1e7) < 2
    assert gcs.command(511, 2, -1) == mavlink.MAV_RESULT_ACCEPTED  # SYSTEM_TIME off
    assert gcs.command(511, 2, 200_000) == mavlink.MAV_RESULT_ACCEPTED  # 5 Hz sim
    st1 = gcs.wait("SYSTEM_TIME", 3.0)
    st2 = gcs.wait("SYSTEM_TIME", 3.0)
    assert 150 <= st2.time_boot_ms - st1.time_boot_ms <= 250  # interval in sim time
    assert gcs.command(178, 0, 28.0) == mavlink.MAV_RESULT_ACCEPTED
    assert v.autopilot.speed_cmd == 28.0
    # DO_REPOSITION as COMMAND_INT: GUIDED, circling the target 2 km east.
    from sim.geo import LocalFrame

    lat, lon = LocalFrame(v.spec.initial.lat_deg, v.spec.initial.lon_deg).to_latlon(0, 2000)
    gcs.send(
        gcs.mav.command_int_encode(
            gcs.target, 1, 6, 192, 0, 0, -1, 1, 0, 0, int(lat * 1e7), int(lon * 1e7), 50.0
        )
    )
    ack = gcs.wait("COMMAND_ACK", 3.0, lambda m: m.command == 192)
    assert ack.result == mavlink.MAV_RESULT_ACCEPTED
    hb = gcs.wait("HEARTBEAT", 3.0, lambda m: m.custom_mode == 15)
    assert hb is not None
    end = time.monotonic() + 30
    while time.monotonic() < end:
        p = gcs.wait("GLOBAL_POSITION_INT", 2.0)
        n, e = v.frame.to_ne(p.lat * 1e-7, p.lon * 1e-7)
        if math.hypot(n, e - 2000) < 250:
            break
    else:
        pytest.fail("GUIDED never brought the aircraft to the target")
    assert gcs.command(20) == mavlink.MAV_RESULT_ACCEPTED  # NAV_RETURN_TO_LAUNCH
    assert gcs.wait("HEARTBEAT", 3.0, lambda m: m.custom_mode == 11) is not None


@pytest.mark.timeout(60)
def test_parameter_fetch_and_set(rig):
    _, gcs, v = rig
    gcs.send(gcs.mav.param_request_list_encode(gcs.target, 1))
    names = set()
    count = None
    end = time.monotonic() + 5
    while time.monotonic() < end and (count is None or len(names) < count):
        pv = gcs.wait("PARAM_VALUE", 1.0)
        if pv is not None:
            names.add(pv.param_id)
            count = pv.param_count
    assert count == len(names) and {"FENCE_ACTION", "WP_RADIUS", "SYSID_THISMAV"} <= names
    gcs.send(gcs.mav.param_set_encode(gcs.target, 1, b"SYSID_THISMAV", 77.0, 9))
    pv = gcs.wait("PARAM_VALUE", 3.0, lambda m: m.param_id == "SYSID_THISMAV")
    assert pv.param_value == 4.0  # read-only: the reply carries the unchanged value
