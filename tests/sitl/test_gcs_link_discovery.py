"""gcs.link against the sim: two aircraft on one UDP port told apart by sysid (one with an ID
above 250, so through vehicles.sysid_for), one URL per vehicle, the telemetry they give as
AirVehicleStates, the gcs's own 1 Hz HEARTBEAT seen on the wire, and clear errors for bad input."""

from __future__ import annotations

import asyncio
import os
import socket
import time

import pytest
from gcs_link_support import ALT_MSL, SPEED, aircraft, flying, free_port, run, until

import vehicles
from gcs.link import Fleet, LinkError, check_url
from services.messages import cmasi

os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import common as mav  # noqa: E402

SPEEDUP = 20.0


@pytest.mark.timeout(30)
def test_two_aircraft_on_one_port_are_discovered_with_their_entity_ids_and_report_state():
    port = free_port()
    ids = [3, 400]  # 400 does not fit a sysid: it flies as vehicles.sysid_for(400) = 150
    states: dict[int, list[cmasi.AirVehicleState]] = {i: [] for i in ids}
    events = []

    async def body():
        async with Fleet(
            [f"udpin://127.0.0.1:{port}"],
            entity_ids=ids,
            on_state=lambda s: states[s.ID].append(s),
            on_event=events.append,
        ) as fleet:
            with flying([aircraft(3), aircraft(400, north_m=3000)], port, SPEEDUP):
                links = await fleet.wait_for(timeout_s=10)
                assert {(v.entity_id, v.sysid) for v in links} == {(3, 3), (400, 150)}
                assert sorted((e.kind, e.entity_id, e.sysid) for e in events) == [
                    ("found", 3, 3),
                    ("found", 400, 150),
                ]
                t0 = time.monotonic()
                await until(lambda: all(len(states[i]) >= 40 for i in ids), 5, "40 states each")
                return fleet, time.monotonic() - t0

    fleet, wall = run(body(), 25)
    assert max(fleet.found_after.values()) < 3.0
    for i in ids:
        s = states[i]
        times = [x.Time for x in s]
        assert times == sorted(times) and len(set(times)) == len(times), "Time must increase"
        # 4 position samples per sim second at 20x: Time steps of ~250 sim ms.
        steps = [b - a for a, b in zip(times, times[1:], strict=False)]
        assert 200 <= sorted(steps)[len(steps) // 2] <= 300
        rate = (len(s) - 1) / ((times[-1] - times[0]) / 1000.0)
        assert 3.5 <= rate <= 4.5, f"{rate} states per sim second"
        last = s[-1]
        assert last.ID == i
        assert last.Location.AltitudeType == cmasi.AltitudeType.MSL
        assert abs(last.Location.Altitude - ALT_MSL) < 30
        assert (
            abs(last.Location.Latitude - 45.3) < 0.05
            and abs(last.Location.Longitude + 121.0) < 0.05
        )
        assert last.Mode == cmasi.NavigationMode.Loiter  # the sim starts circling in LOITER
        assert abs(last.Airspeed - SPEED) < 4 and abs(last.Groundspeed - SPEED) < 6
        assert 0 <= last.Heading < 360 and 0 <= last.Course < 360
        assert abs(last.u - last.Groundspeed) < 6 and abs(last.v) < 6  # body frame, no wind
        assert 0 < last.EnergyAvailable <= 100
        assert abs(last.Roll) > 5  # banked in the loiter circle
        assert last.CurrentWaypoint == 0 and last.AssociatedTasks == []
    assert len(states[3]) / wall > 20  # at 20x, ~80 per wall second


@pytest.mark.timeout(30)
def test_one_url_per_vehicle():
    ports = [free_port(), free_port()]

    async def body():
        urls = [f"udpin://127.0.0.1:{p}" for p in ports]
        async with Fleet(urls, entity_ids=[5, 6]) as fleet:
            with (
                flying([aircraft(5)], ports[0], SPEEDUP),
                flying([aircraft(6, north_m=2000)], ports[1], SPEEDUP),
            ):
                links = await fleet.wait_for([5, 6], timeout_s=10)
                await until(lambda: all(v.states > 5 for v in links), 5, "states from both")
                return [(v.entity_id, v.sysid, v.last_state.ID) for v in links]

    assert run(body(), 25) == [(5, 5, 5), (6, 6, 6)]


@pytest.mark.timeout(30)
def test_the_gcs_sends_its_own_1hz_heartbeat_and_names_a_vehicle_that_never_answers():
    """A bare pymavlink vehicle (sysid 9) talks to the gcs; it hears the gcs's HEARTBEAT (MAV_TYPE_GCS,
    sysid 245) about once a second. Waiting for a vehicle that is not there ends in LinkError."""
    port = free_port()
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.settimeout(0.05)
    vehicle = mav.MAVLink(None, srcSystem=9, srcComponent=1)
    heard: list[tuple[float, int, int, int]] = []

    def beat() -> None:
        msg = vehicle.heartbeat_encode(mav.MAV_TYPE_FIXED_WING, mav.MAV_AUTOPILOT_GENERIC, 0, 0, 0)
        sock.sendto(msg.pack(vehicle), ("127.0.0.1", port))

    async def body():
        async with Fleet([f"udpin://127.0.0.1:{port}"], entity_ids=[9]) as fleet:
            parser = mavutil.mavlink.MAVLink(None)
            parser.robust_parsing = True
            t_end = time.monotonic() + 3.2
            next_beat = 0.0
            while time.monotonic() < t_end:
                if time.monotonic() >= next_beat:
                    beat()
                    next_beat = time.monotonic() + 0.2
                try:
                    data = sock.recv(65535)
                except TimeoutError:
                    data = b""
                for m in parser.parse_buffer(data) or []:
                    if m.get_type() == "HEARTBEAT":
                        heard.append(
                            (time.monotonic(), m.get_srcSystem(), m.get_srcComponent(), m.type)
                        )
                await asyncio.sleep(0)
            assert fleet.vehicle(9).sysid == 9
            with pytest.raises(LinkError, match=r"vehicle 77 \(sysid 77\)"):
                await fleet.wait_for([77], timeout_s=0.5)
            with pytest.raises(LinkError, match="vehicle 78 .* has not been discovered"):
                fleet.vehicle(78)

    try:
        run(body(), 20)
    finally:
        sock.close()
    gcs = [h for h in heard if h[1:] == (245, 190, mav.MAV_TYPE_GCS)]
    assert 2 <= len(gcs) <= 4, heard
    gaps = [b[0] - a[0] for a, b in zip(gcs, gcs[1:], strict=False)]
    assert all(0.7 < g < 1.3 for g in gaps), gaps


@pytest.mark.parametrize(
    "url",
    [
        "udp:/127.0.0.1:5",
        "udpin://127.0.0.1",
        "udpin://127.0.0.1:99999",
        "http://x:1",
        "tcpout://:5760",
    ],
)
def test_a_malformed_url_is_refused_with_its_name(url):
    with pytest.raises(ValueError, match="URL"):
        check_url(url)
    with pytest.raises(ValueError, match="URL"):
        Fleet([url])


@pytest.mark.parametrize("seconds", [0.0, -1.0, 61.0, float("nan")])
def test_a_message_timeout_out_of_range_is_refused(seconds):
    with pytest.raises(ValueError, match="message timeout"):
        Fleet(message_timeout_s=seconds)


@pytest.mark.parametrize("url", ["tcpout://127.0.0.1:5760", "serial:///dev/ttyUSB0:57600"])
def test_signing_on_a_link_the_bridge_cannot_carry_is_refused(url):
    with pytest.raises(ValueError, match="signing works on udpin:// and udpout://"):
        Fleet([url], signing_key=bytes(32))


def test_entity_ids_whose_sysids_collide_are_moved_to_free_ones():
    assert vehicles.sysid_for(251) == 1
    assert Fleet(entity_ids=[1, 251]).entity_of_sysid == {1: 1, 2: 251}
    # OpenUxAS's 1000 and 2000 both reduce to 250: the second takes the next free one
    assert vehicles.sysid_map([2000, 1000, 1]) == {1: 1, 1000: 250, 2000: 2}
    assert sorted(vehicles.sysid_map(range(300, 550)).values()) == list(range(1, 251))
    with pytest.raises(ValueError, match="251 vehicles"):
        vehicles.sysid_map(range(1, 252))


@pytest.mark.timeout(20)
def test_a_port_already_taken_is_a_link_error_naming_the_url():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as taken:
        taken.bind(("127.0.0.1", 0))
        url = f"udpin://127.0.0.1:{taken.getsockname()[1]}"

        async def body():
            async with Fleet([url]):
                pass

        with pytest.raises(LinkError, match=f"MAVLink URL {url}: .*BIND_ERROR"):
            run(body(), 10)
