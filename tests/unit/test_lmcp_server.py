"""The AMASE-role LMCP server without aircraft (gcs.network.lmcp_server over loopback sockets,
with a fake flight), the --lmcp-server value and port, and the rule of who commands which vehicle
(gcs.external_planner, with the station over a fake fleet)."""

from __future__ import annotations

import asyncio
import socket
import time

import pytest

from gcs import cli
from gcs.external_planner import ExternalPlanner, ServedStation
from gcs.network.lmcp_server import (
    LMCP_SERVER,
    LmcpServer,
    LmcpServerError,
    amase_frame,
    listen,
    parse_server_address,
)
from services.bus import BROADCAST, Envelope
from services.messages import cmasi, to_binary, uxnative
from services.scenario import load_scenario
from tests.conftest import ROOT
from tests.peers.lmcp_client import AsyncLmcpPeer as Peer
from tests.peers.lmcp_client import envelope_of, frame_of, next_payload, read_envelope
from tests.unit.test_gcs_vehicle_commands import FakeFleet, _mission, _scenario, _uploads_done

# spec §7 V8: the frame AMASE sends for SessionStatus with all defaults
V8 = (
    "2b3d2b3d2b3d2b3d31313323402340234023406166726c2e636d6173692e53657373696f6e537461747573246c"
    "6d63707c6166726c2e636d6173692e53657373696f6e5374617475737c7c307c30244c4d43500000002901434d"
    "4153490000000000002e00030000000000000000000000000000000000000000000000000000000002f4212521"
    "2521252125363933383f5e3f5e3f5e3f5e"
)


class FakeFlight:
    """What the server asks of a flight, recorded."""

    speedup = 7.0

    def __init__(self) -> None:
        self.now = 1234
        self.initial = [
            cmasi.AirVehicleConfiguration(ID=1, Label="UAV1"),
            cmasi.KeepInZone(ZoneID=3),
            cmasi.OperatingRegion(ID=9, KeepInAreas=[3]),
            cmasi.LoiterTask(TaskID=4),
        ]
        self.states = [cmasi.AirVehicleState(ID=1, Time=1200, CurrentWaypoint=101)]
        self.missions: list[tuple[cmasi.MissionCommand, str]] = []
        self.actions: list[tuple[cmasi.VehicleActionCommand, str]] = []
        self.published: list = []
        self.events: list[tuple[str, str]] = []

    def scenario_ms(self) -> int:
        return self.now

    def initial_objects(self):
        return self.initial

    def latest_states(self):
        return self.states

    def flown(self, vehicle_id: int) -> bool:
        return vehicle_id == 1

    def take_mission(self, command, client):
        self.missions.append((command, client))

    def take_action(self, command, client):
        self.actions.append((command, client))

    def publish(self, obj):
        self.published.append(obj)

    def event(self, text, level="INFO", vehicle=None):
        self.events.append((text, level))

    def said(self, part: str) -> list[str]:
        return [t for t, _ in self.events if part in t]


async def _served(flight: FakeFlight, **kwargs) -> tuple[LmcpServer, int]:
    sock = listen(f"127.0.0.1:{_free_port()}")
    server = LmcpServer(sock, flight, period_s=kwargs.pop("period_s", 3600.0), **kwargs)
    await server.start()
    return server, sock.getsockname()[1]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


async def _settle(condition, timeout: float = 5.0) -> None:
    end = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < end, "condition not reached"
        await asyncio.sleep(0.01)


# -- what is sent -----------------------------------------------------------------------------
def test_amase_frame_is_byte_identical_to_amases():
    assert amase_frame(cmasi.SessionStatus()).hex() == V8


def test_on_connect_the_scenario_then_at_each_tick_session_status_and_the_states():
    flight = FakeFlight()

    async def body():
        server, port = await _served(flight)
        peer = await Peer.connect(port)
        first = await peer.take(4)
        server.tick()
        ticked = await peer.take(2)
        await server.close()
        return first, ticked, await peer.reader.read()

    first, ticked, rest = asyncio.run(body())
    assert [r.obj for r in first] == flight.initial
    status = cmasi.SessionStatus(
        State=cmasi.SimulationStatusType.Running, StartTime=0, ScenarioTime=1234,
        RealTimeMultiple=7.0,
    )  # fmt: skip
    assert [r.obj for r in ticked] == [status, flight.states[0]]
    for r in first + ticked:  # AMASE's envelope: type-name address, no group, 0|0, real checksum
        name = r.obj.LMCP_FULL_NAME
        assert (r.address, r.content_type, r.descriptor, r.group) == (name, "lmcp", name, "")
        assert (r.entity_id, r.service_id) == ("0", "0")
        assert r.lmcp == to_binary(r.obj) and int.from_bytes(r.lmcp[-4:], "big") != 0
    stopped = read_envelope(next_payload(bytearray(rest))[0]).obj  # then the socket closes
    assert stopped.State == cmasi.SimulationStatusType.Stopped and stopped.ScenarioTime == 1234
    assert flight.said("connected") and flight.said("disconnected")


# -- what is taken ----------------------------------------------------------------------------
def test_commands_are_taken_published_and_relayed_to_the_other_clients_only():
    flight = FakeFlight()
    mc = _mission(1, 7, 101, 102, 103)
    vac = cmasi.VehicleActionCommand(
        CommandID=8, VehicleID=1, VehicleActionList=[uxnative.SpeedOverrideAction(Speed=20.0)]
    )
    in_mc, away = _mission(1, 9, 201), _mission(77, 10, 1)
    in_vac = cmasi.VehicleActionCommand(CommandID=11, VehicleID=1)
    response = cmasi.AutomationResponse(
        MissionCommandList=[in_mc, away], VehicleCommandList=[in_vac]
    )

    async def body():
        server, port = await _served(flight)
        a, b = await Peer.connect(port), await Peer.connect(port)
        await a.take(4), await b.take(4)
        for obj in (mc, vac, response):
            a.send(obj)
        relayed = await b.take(3)
        echoed = await a.quiet()
        await server.close()
        return relayed, echoed, server.stats

    relayed, echoed, stats = asyncio.run(body())
    name = "127.0.0.1:"
    assert [m for m, _ in flight.missions] == [mc, in_mc]
    assert [c for c, _ in flight.actions] == [vac, in_vac]
    assert all(client.startswith(name) for _, client in flight.missions + flight.actions)
    assert len(flight.said("MissionCommand 10: vehicle 77 is not flown here")) == 1
    assert flight.said("MissionCommand 7 for vehicle 1, 3 waypoints")
    assert flight.published == [mc, vac, response]  # on our bus, sender lmcp-server
    assert [r.obj for r in relayed] == [mc, vac, response] and echoed == []
    assert all((r.entity_id, r.service_id) == ("0", "0") for r in relayed)  # re-enveloped
    assert (stats["commands"], stats["relayed"]) == (4, 3)


def test_states_and_session_status_from_a_client_are_ignored_with_one_event_per_kind():
    flight = FakeFlight()

    async def body():
        server, port = await _served(flight)
        a, b = await Peer.connect(port), await Peer.connect(port)
        await a.take(4), await b.take(4)
        for obj in (
            cmasi.AirVehicleState(ID=1),
            cmasi.AirVehicleState(ID=2),
            cmasi.EntityState(ID=3),
            cmasi.SessionStatus(State=cmasi.SimulationStatusType.Reset),
            cmasi.KeyValuePair(Key="after"),
        ):
            a.send(obj)
        got = await b.take(1)
        await server.close()
        return got

    got = asyncio.run(body())
    assert [r.obj for r in got] == [cmasi.KeyValuePair(Key="after")]  # the rest never relayed
    assert flight.published == [cmasi.KeyValuePair(Key="after")]
    ignored = flight.said("ignored")
    assert len(ignored) == 3 and all("teleport" in t for t in ignored)
    assert flight.missions == [] and flight.actions == []


def test_bad_frames_envelopes_and_objects_are_dropped_with_an_event_the_connection_stays():
    flight = FakeFlight()
    good = envelope_of(cmasi.KeyValuePair(Key="k"), 100, 10)
    bad_sum = frame_of(good).replace(b"%d?^" % sum(good), b"%d?^" % (sum(good) + 1))
    unknown = good.replace(b"\x00\x00\x00\x02\x00\x03", b"\x00\x00\x00\x02\x00\x09")  # v9 KVP

    async def body():
        server, port = await _served(flight)
        a = await Peer.connect(port)
        await a.take(4)
        a.send_raw(b"\x00garbage+=+=#@" * 10)
        a.send_raw(bad_sum)
        a.send_raw(frame_of(b"no dollar in this envelope"))
        a.send_raw(frame_of(unknown))
        a.send_raw(frame_of(good[:-3]))
        a.send(cmasi.KeyValuePair(Key="still here"))
        await _settle(lambda: flight.published)
        clients = len(server.clients)
        await server.close()
        return clients

    assert asyncio.run(body()) == 1
    assert flight.published == [cmasi.KeyValuePair(Key="still here")]
    assert len(flight.said("frame dropped")) == 1
    assert flight.said("garbage skipped")
    assert len(flight.said("message dropped")) == 3


def test_a_client_that_stops_reading_is_dropped_and_the_others_keep_getting_everything():
    flight = FakeFlight()
    big = cmasi.KeyValuePair(Key="pad", Value="x" * 60_000)
    flight.states = [cmasi.AirVehicleState(ID=1, Info=[big])]
    ticks = 200  # 12 MB: more than the kernel buffers of a connection that nobody reads

    async def body():
        server, port = await _served(flight, max_queued_bytes=512 * 1024)
        reader = await Peer.connect(port)
        stalled = socket.socket()
        stalled.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        stalled.connect(("127.0.0.1", port))
        await reader.take(4)
        await _settle(lambda: len(server.clients) == 2)
        reading = asyncio.get_running_loop().create_task(reader.take(2 * ticks, timeout=30))
        slowest = 0.0
        for _ in range(ticks):
            t = time.perf_counter()
            server.tick()
            slowest = max(slowest, time.perf_counter() - t)
            await asyncio.sleep(0.001)
        got = await reading
        await server.close()
        stalled.close()
        return got, slowest

    got, slowest = asyncio.run(body())
    assert len(flight.said("is not reading")) == 1 and flight.said("dropped")
    assert len(flight.said("more than an OpenUxAS TcpBridge reads at once")) == 1
    assert [type(r.obj).__name__ for r in got] == ["SessionStatus", "AirVehicleState"] * ticks
    print(f"slowest tick with a stalled client: {slowest * 1000:.1f} ms")
    assert slowest < 0.5


# -- the --lmcp-server value and port ---------------------------------------------------------
@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("5555", ("127.0.0.1", 5555)),
        ("127.0.0.1:5555", ("127.0.0.1", 5555)),
        (" 0.0.0.0:9999 ", ("0.0.0.0", 9999)),
        ("[::1]:5555", ("::1", 5555)),
        ("localhost:1", ("localhost", 1)),
    ],
)
def test_server_addresses(text, expected):
    assert parse_server_address(text) == expected


@pytest.mark.parametrize("text", ["", "abc", "0", "65536", "-1", "1.2.3.4:", ":5555", "::1:5555",
                                  "５５５５", "host:port"])  # fmt: skip
def test_bad_server_addresses_are_one_line(text):
    with pytest.raises(LmcpServerError) as err:
        parse_server_address(text)
    assert "--lmcp-server" in str(err.value) and "\n" not in str(err.value)


def test_a_port_in_use_is_one_line_and_exit_2(capsys):
    held = socket.create_server(("127.0.0.1", 0))
    port = held.getsockname()[1]
    try:
        with pytest.raises(LmcpServerError, match="cannot listen on 127.0.0.1"):
            listen(str(port))
        scenario = str(ROOT / "tests/scenarios/lmcp_server")
        code = cli.main(["fly", scenario, "--lmcp-server", f"127.0.0.1:{port}", "--timeout", "5"])
        err = capsys.readouterr().err
        assert code == 2 and err.count("\n") == 1 and "cannot listen" in err
        assert cli.main(["fly", scenario, "--lmcp-server", "x:y"]) == 2
        assert capsys.readouterr().err.count("\n") == 1
    finally:
        held.close()


# -- who commands which vehicle ---------------------------------------------------------------
def test_the_ownership_rule():
    events = []
    planner = ExternalPlanner(lambda text, level, vehicle: events.append((text, vehicle)))
    ours = _mission(1, 50, 1, 2)
    assert planner.allows(ours) and planner.ours(1)
    planner.take(1, "peer:1", 7)
    planner.take(1, "peer:2", 8)  # the latest client wins; the vehicle stays theirs
    assert not planner.ours(1) and planner.owner[1] == "peer:2" and planner.ours(2)
    assert planner.allows(_mission(1, 7, 101)) and planner.allows(_mission(1, 8, 1))
    assert not planner.allows(ours) and not planner.allows(_mission(1, 51, 1))
    assert not planner.allows_action(cmasi.VehicleActionCommand(VehicleID=1))
    assert planner.allows(_mission(2, 50, 1))
    planner.adopt(1, 1_000_000_005)  # a LoiterAction's mission, made here for a client
    assert planner.allows(_mission(1, 1_000_000_005, 1))
    assert planner.suppressed == {1: 3}
    assert [v for _, v in events] == [1, 1]  # taken once, suppression said once


def _served_station(tmp_path) -> ServedStation:
    sock = listen(str(_free_port()))
    station = ServedStation(
        load_scenario(_scenario(tmp_path)), server_socket=sock, say=lambda _t: None
    )
    station.fleet = FakeFleet(station.vehicles)
    return station


def test_a_clients_vehicle_flies_only_the_clients_commands_the_others_stay_ours(tmp_path):
    station = _served_station(tmp_path)
    speeds = []
    station.commands.handle = speeds.append  # our services' VehicleActionCommands

    async def body():
        bus = station.bus
        bus.publish(_mission(1, 50, 1, 2), sender="EscortTask-11")  # ours, before any client
        await _uploads_done(station)
        for vid, cid, client in ((1, 7, "peer:1"), (3, 70, "peer:2")):
            station.take_mission(_mission(vid, cid, 101, 102), client)
            bus.publish(_mission(vid, cid, 101, 102), sender=LMCP_SERVER)  # as the server does
            await _uploads_done(station)
        bus.run_until(3000)  # vehicle 3's WPM serves the client's mission: its segments wait
        await _uploads_done(station)
        bus.publish(_mission(1, 51, 1, 2), sender="EscortTask-11")  # now held back
        bus.publish(_mission(2, 52, 1, 2), sender="EscortTask-11")  # vehicle 2 is still ours
        bus.publish(cmasi.AutomationResponse(MissionCommandList=[_mission(1, 53, 1)]))
        slow = cmasi.VehicleActionCommand(CommandID=54, VehicleID=1)
        bus.publish(slow, sender="RendezvousTask-41")
        bus.publish(cmasi.VehicleActionCommand(CommandID=55, VehicleID=2), sender="Rendezvous")
        bus.publish(cmasi.AutomationResponse(MissionCommandList=[_mission(2, 56, 1)]),
                    sender=LMCP_SERVER)  # fmt: skip
        await _uploads_done(station)
        station.take_action(
            cmasi.VehicleActionCommand(
                VehicleID=1,
                VehicleActionList=[cmasi.LoiterAction(Radius=300.0, Location=cmasi.Location3D())],
            ),
            "peer:1",
        )
        await _uploads_done(station)
        await station.client_commands.close()

    asyncio.run(body())
    flown = [(c.VehicleID, c.CommandID) for c in station.fleet.flown]
    assert flown[:4] == [(1, 50), (1, 7), (3, 70), (2, 52)]
    loiter = flown[4]
    assert loiter[0] == 1 and loiter[1] >= 1_000_000_001 and len(flown) == 5
    assert [c.CommandID for c in speeds] == [55]  # vehicle 1's speed override held back
    suppressed = station.external.suppressed
    assert suppressed[1] == 3 and suppressed[3] >= 1  # 51, 53, speed 54; the WPM's segments
    texts = [e["text"] for e in station.events]
    for client in ("peer:1", "peer:2"):
        assert sum(f"is commanded by lmcp client {client}" in t for t in texts) == 1
        assert sum(f"not flown: the vehicle is lmcp client {client}'s" in t for t in texts) == 1
    station.server.sock.close()


def test_the_served_scenario_is_the_flown_vehicles_configurations_zones_regions_tasks():
    scenario = load_scenario(ROOT / "tests/scenarios/tasks/watch/cfg_watch.xml")
    sock = listen(str(_free_port()))
    try:
        station = ServedStation(scenario, server_socket=sock, say=lambda _t: None,
                                vehicle_ids=[1, 3])  # fmt: skip
        kinds = [type(o).__name__ for o in station.initial_objects()]
    finally:
        sock.close()
    assert kinds[:2] == ["AirVehicleConfiguration"] * 2
    assert [o.ID for o in station.initial_objects()[:2]] == [1, 3]
    assert kinds[2:] == ["KeepInZone", "KeepOutZone", "OperatingRegion", "WatchTask",
                         "MultiVehicleWatchTask"]  # fmt: skip
    assert station.speedup == 1.0 and station.flown(3) and not station.flown(10)
    env = Envelope(0, LMCP_SERVER, BROADCAST, cmasi.AutomationResponse())
    station._see(env)  # what a client sent is the server's to fly: no "plan ready"
    assert not [e for e in station.events if "plan ready" in e["text"]]
