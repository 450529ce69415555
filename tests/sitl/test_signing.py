"""MAVLink 2 signing over UDP between the gcs (gcs.signing_bridge in front of mavsdk) and the sim:
the right key flies; unsigned and wrongly signed telemetry never reaches the gcs's states; an
unsigned gcs cannot upload to a signed aircraft; wrongly signed, replayed and stale commands are
ignored by the aircraft while fresh ones signed with its key are obeyed."""

from __future__ import annotations

import asyncio
import socket
import time

import pytest
from gcs_link_support import aircraft, flying, free_port, mission_command, run, until
from test_sim_client import Gcs, mavlink

from gcs.link import Fleet, LinkError
from sim.dialects.ardupilot import PLANE_LOITER, PLANE_RTL
from sim.modes import FlightMode
from vehicles.signing import MessageSigner, key_from_text

KEY = key_from_text("correct horse battery staple")
WRONG = key_from_text("not the key")
SPEEDUP = 40.0
BOX = [(0.0, 600.0), (500.0, 600.0), (500.0, 0.0)]
MAV_CMD_DO_SET_MODE = 176
MODE_FLAG = 1  # MAV_MODE_FLAG_CUSTOM_MODE_ENABLED


@pytest.mark.timeout(60)
def test_right_key_flies_and_unsigned_or_wrongly_signed_telemetry_is_ignored():
    """Vehicle 1 signs with the key, vehicle 2 does not sign, vehicle 3 has another key, and a
    spoofer sends unsigned and wrongly signed positions as vehicle 1: the gcs flies vehicle 1,
    never discovers 2 or 3, and no spoofed position reaches an AirVehicleState."""
    port = free_port()
    states = []

    async def body():
        fleet = Fleet(
            [f"udpin://127.0.0.1:{port}"],
            entity_ids=[1, 2, 3],
            on_state=states.append,
            signing_key=KEY,
        )
        async with fleet:
            with (
                flying([aircraft(1)], port, SPEEDUP, KEY) as signed,
                flying([aircraft(2, north_m=900.0)], port, SPEEDUP),
                flying([aircraft(3, north_m=1800.0)], port, SPEEDUP, WRONG),
            ):
                (v,) = await fleet.wait_for([1], timeout_s=10)
                stop = asyncio.Event()
                spoof = asyncio.get_running_loop().run_in_executor(None, _spoof, port, stop)
                try:
                    report = await fleet.fly(mission_command(1, BOX, [[5], [5], [5]]))
                    await until(lambda: v.progress.finished, 25, "the signed mission to finish")
                finally:
                    stop.set()
                    spoofed = await spoof
                with pytest.raises(LinkError) as missing:
                    await fleet.wait_for([2, 3], timeout_s=1.0)
                sim_link = signed.vehicles[0].link
                return report, v, spoofed, missing.value, sim_link, fleet.bridges[0]

    report, v, spoofed, missing, sim_link, bridge = run(body(), 50)
    # 4 plan items, plus ArduPilot's home at seq 0 once the gcs writes it (gcs.autopilot_dialect)
    assert report.items in (4, 5) and v.progress.waypoints_reached == [1, 2, 3]
    assert spoofed > 50
    assert states and all(s.ID == 1 for s in states)
    assert all(abs(s.Location.Latitude) > 1 for s in states)  # the spoofer claims (0, 0)
    assert "2 (sysid 2; dropped by MAVLink signing:" in str(missing) and "unsigned" in str(missing)
    assert "3 (sysid 3; dropped by MAVLink signing:" in str(missing) and "wrong key" in str(missing)
    rejected = bridge.stats.rejected
    # the spoofer alternates the two kinds; a loaded machine may drop a few datagrams
    assert rejected[1]["unsigned"] >= 0.4 * spoofed and rejected[1]["wrong key"] >= 0.4 * spoofed
    assert set(rejected[2]) == {"unsigned"} and set(rejected[3]) == {"wrong key"}
    # everything the signed aircraft took in (heartbeats, the upload, arm, start) was signed
    assert sim_link.stats.rx_rejected == 0
    assert sim_link.signer.stats.good == sim_link.stats.rx_messages >= 8


def _spoof(port: int, stop) -> int:
    """Unsigned and wrongly signed GLOBAL_POSITION_INT at (0, 0) as sysid 1, until stopped."""
    plain = mavlink.MAVLink(None, 1, 1)
    forged = mavlink.MAVLink(None, 1, 1)
    forger = MessageSigner(WRONG)
    forger.install(forged)
    sent = 0
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        while not stop.is_set() and sent < 2000:
            for mav in (plain, forged):
                forger.advance(forged)
                msg = mav.global_position_int_encode(sent, 0, 0, 500_000, 50_000, 0, 0, 0, 0)
                sock.sendto(msg.pack(mav), ("127.0.0.1", port))
                mav.seq = (mav.seq + 1) % 256
                sent += 1
            time.sleep(0.01)
    return sent


@pytest.mark.timeout(60)
def test_an_unsigned_gcs_sees_a_signed_aircraft_but_cannot_upload_to_it():
    port = free_port()

    async def body():
        async with Fleet([f"udpin://127.0.0.1:{port}"], entity_ids=[4]) as fleet:
            with flying([aircraft(4)], port, SPEEDUP, KEY) as runner:
                (v,) = await fleet.wait_for([4], timeout_s=10)  # signing is not encryption
                with pytest.raises(LinkError) as refused:
                    await fleet.fly(mission_command(4, BOX, [[5], [5], [5]]), timeout_s=1)
                sim = runner.vehicles[0]
                return refused.value, sim.autopilot.has_mission, sim.autopilot.mode, sim.link

    refused, mission, mode, link = run(body(), 50)
    assert "vehicle 4" in str(refused)
    assert not mission and mode is FlightMode.LOITER
    assert link.signer.stats.unsigned > 5 and link.signer.stats.good == 0
    assert link.stats.rx_messages == 0  # nothing unsigned got past the check


@pytest.fixture
def signed_sim():
    """A signed aircraft and a pymavlink client holding the key, connected to it."""
    gcs = Gcs()
    MessageSigner(KEY).install(gcs.mav)
    try:
        with flying([aircraft(6)], gcs.port, 30.0, KEY) as runner:
            gcs.connect()
            assert gcs.log[0].get_signed()
            yield gcs, runner.vehicles[0]
    finally:
        gcs.close()


def _mode_command(mav, mode: int):
    return mav.command_long_encode(6, 1, MAV_CMD_DO_SET_MODE, 0, MODE_FLAG, mode, 0, 0, 0, 0, 0)


def _settle(gcs, seconds: float = 0.6) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        gcs.recv(0.05)


@pytest.mark.timeout(60)
def test_wrongly_signed_commands_and_uploads_are_ignored_and_rightly_signed_ones_obeyed(
    signed_sim,
):
    gcs, sim = signed_sim
    wrong = mavlink.MAVLink(None, 255, 190)
    MessageSigner(WRONG).install(wrong)
    init = sim.spec.initial
    item = (6, 16, 0, 0, 0, 0, init.lat_deg + 0.01, init.lon_deg, 50.0)
    for msg in (
        _mode_command(wrong, PLANE_RTL),
        wrong.mission_count_encode(6, 1, 1, 0),
        wrong.mission_item_int_encode(6, 1, 0, *item[:2], 1, 1, *item[2:6], 0, 0, 50.0, 0),
        wrong.command_long_encode(6, 1, 300, 0, 0, 0, 0, 0, 0, 0, 0),  # MISSION_START
    ):
        gcs.send_raw(msg.pack(wrong))
    _settle(gcs)
    assert sim.autopilot.mode is FlightMode.LOITER and not sim.autopilot.has_mission
    assert sim.link.signer.stats.bad_signature == 4
    assert not [m for m in gcs.log if m.get_type() in ("COMMAND_ACK", "MISSION_REQUEST_INT")]
    # the same, signed with the key: obeyed
    assert gcs.upload([item]) == mavlink.MAV_MISSION_ACCEPTED
    assert gcs.command(MAV_CMD_DO_SET_MODE, MODE_FLAG, PLANE_RTL) == mavlink.MAV_RESULT_ACCEPTED
    assert len(sim.mission.lists[0]) == 1 and sim.autopilot.mode is FlightMode.RTL


@pytest.mark.timeout(60)
def test_replayed_and_stale_commands_are_ignored(signed_sim):
    gcs, sim = signed_sim
    rtl = _mode_command(gcs.mav, PLANE_RTL).pack(gcs.mav)
    gcs.send_raw(rtl)
    assert gcs.wait("COMMAND_ACK", 3.0) is not None and sim.autopilot.mode is FlightMode.RTL
    assert gcs.command(MAV_CMD_DO_SET_MODE, MODE_FLAG, PLANE_LOITER) == mavlink.MAV_RESULT_ACCEPTED
    assert sim.autopilot.mode is FlightMode.LOITER
    gcs.send_raw(rtl)  # a captured, genuinely signed command, sent again
    _settle(gcs)
    assert sim.autopilot.mode is FlightMode.LOITER and sim.link.signer.stats.replayed == 1
    # a new stream (another component) whose clock is two minutes behind
    stale = mavlink.MAVLink(None, 255, 191)
    MessageSigner(KEY, clock=lambda: time.time() - 120).install(stale)
    gcs.send_raw(_mode_command(stale, PLANE_RTL).pack(stale))
    _settle(gcs)
    assert sim.autopilot.mode is FlightMode.LOITER and sim.link.signer.stats.stale == 1
    # and the genuine client is not locked out by any of it
    assert gcs.command(MAV_CMD_DO_SET_MODE, MODE_FLAG, PLANE_RTL) == mavlink.MAV_RESULT_ACCEPTED


@pytest.mark.timeout(40)
def test_the_bridge_signs_only_for_its_own_mavsdk():
    """Another local process writing to the bridge's inner socket does not get its packets
    signed: it would be a way to command the aircraft without the key."""
    port = free_port()

    async def body():
        async with Fleet([f"udpin://127.0.0.1:{port}"], entity_ids=[5], signing_key=KEY) as fleet:
            with flying([aircraft(5)], port, SPEEDUP, KEY) as runner:
                await fleet.wait_for([5], timeout_s=10)
                (bridge,) = fleet.bridges
                (inner,) = bridge.inner.values()
                intruder = mavlink.MAVLink(None, 245, 190)
                with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
                    for _ in range(5):
                        cmd = _mode_command(intruder, PLANE_RTL)
                        cmd.target_system = 5
                        sock.sendto(cmd.pack(intruder), inner.getsockname())
                        await asyncio.sleep(0.1)
                await asyncio.sleep(0.5)
                return bridge.stats.foreign, runner.vehicles[0].autopilot.mode

    foreign, mode = run(body(), 30)
    assert foreign == 5 and mode is FlightMode.LOITER
