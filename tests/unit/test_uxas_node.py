"""The UxAS node and the bridge base, without sockets: OpenUxAS addresses and network ids of our
bus's messages, prefix subscriptions, the import filters and re-stamp, no echo, KillService."""

import asyncio
import io
import json
import xml.etree.ElementTree as ET
from types import SimpleNamespace

import pytest

import gcs.network.node as node_module
import gcs.network.tcp_bridge as tcp_bridge
from gcs.network.bridge import BRIDGE_TYPES, Bridge, BridgeError, BridgeOptions, xml_bool
from gcs.network.envelope import WireMessage, wrap
from gcs.network.node import UxasNode
from gcs.network.sentinel import SentinelReader, frame
from gcs.network.tcp_bridge import LmcpObjectNetworkTcpBridge
from gcs.run_command import build_bridges
from services.bus import Bus
from services.messages import cmasi, uxnative
from services.messages.lmcp_binary import to_binary
from services.service import Service

E = 100


class Recorder(Service):
    TYPE_NAME = "Recorder"

    def __init__(self, name, types=(cmasi.KeyValuePair,), group=None):
        super().__init__(name=name)
        self.types, self.seen = types, []
        if group:
            self.configure(MessageGroup=group)

    def start(self):
        for t in self.types:
            self.on(t, lambda m: self.seen.append((self.envelope.sender, m)))


class FakeBridge(Bridge):
    """A bridge with no network: what it exports is kept, what it stops is counted."""

    TYPE_NAME = "FakeBridge"
    GROUP = "FakeGroup"
    CONSIDER_SELF_GENERATED_DEFAULT = False
    LOCAL_ONLY = False

    def __init__(self, node, element, options=None):
        super().__init__(node, element, options or BridgeOptions())
        self.out: list[WireMessage] = []
        self.stops = 0

    def export(self, wm):
        self.out.append(wm)

    async def stop(self):
        self.stops += 1
        await super().stop()


def bridge_xml(*subscriptions, **attrs) -> ET.Element:
    el = ET.Element("Bridge", {"Type": "FakeBridge", **attrs})
    for s in subscriptions:
        ET.SubElement(el, "SubscribeToMessage", MessageType=s)
    return el


EVERYTHING = [chr(c) for c in range(ord("a"), ord("z") + 1)] + [
    chr(c) for c in range(ord("A"), ord("Z") + 1)
]


def make(*bridges, services=("A", "B"), say=None):
    """A bus with Recorder services, a node, and FakeBridges built from (subscriptions, attrs)."""
    log = io.StringIO()
    bus = Bus(log=log)
    recs = [bus.add(Recorder(n)) for n in services]
    node = UxasNode(bus, E, "Aircraft", say or (lambda _t: None))
    built = []
    for subs, attrs in bridges:
        b = FakeBridge(node, bridge_xml(*subs, **attrs))
        node.add_bridge(b)
        built.append(b)
    return bus, node, recs, built, log


def test_local_messages_get_openuxas_addresses_and_network_ids():
    bus, node, (a, b), (bridge,), _ = make((EVERYTHING, {}))
    bus.add(Recorder("C", group="Planners"))
    assert [node.network_id(n) for n in ("A", "B", "FakeBridge", "C")] == [10, 11, 12, 13]
    assert node.network_id("gcs") == 0 and bridge.unicast == "eid100.sid12"
    a.publish(cmasi.KeyValuePair(Key="k"))  # broadcast -> the type name
    b.send(cmasi.KeyValuePair(Key="u"), to="A")  # one of ours -> its unicast
    bus.send(cmasi.KeyValuePair(Key="g"), to="AircraftPathPlanner", sender="gcs")  # a group
    bus.services["C"].publish(cmasi.KeyValuePair(Key="c"))
    got = [(w.address, w.descriptor, w.group, w.entity_id, w.service_id) for w in bridge.out]
    assert got == [
        ("afrl.cmasi.KeyValuePair", "afrl.cmasi.KeyValuePair", "", E, 10),
        ("eid100.sid10", "afrl.cmasi.KeyValuePair", "", E, 11),
        ("AircraftPathPlanner", "afrl.cmasi.KeyValuePair", "", E, 0),
        ("afrl.cmasi.KeyValuePair", "afrl.cmasi.KeyValuePair", "Planners", E, 13),
    ]
    assert bridge.out[0].payload == to_binary(cmasi.KeyValuePair(Key="k"))
    assert bridge.out[0].object() == cmasi.KeyValuePair(Key="k")


def test_prefix_subscriptions_match_the_start_of_the_wire_string():
    bus, node, (a, _), bridges, _ = make(
        (["a"], {}),  # one letter: every afrl.* message
        (["e"], {}),  # ...and unicasts eid…
        (["afrl.cmasi.AirVehicle"], {}),  # quirk: a prefix of several type names
        (["afrl.cmasi.MissionCommand"], {}),
    )
    letter_a, letter_e, prefix, exact = bridges
    a.publish(cmasi.AirVehicleState(ID=1))
    a.publish(cmasi.AirVehicleConfiguration(ID=1))
    a.send(cmasi.KeyValuePair(Key="x"), to="B")
    a.publish(cmasi.MissionCommand(VehicleID=1))
    a.publish(uxnative.EntityJoin(EntityID=7))
    names = [[w.descriptor.split(".")[-1] for w in b.out] for b in bridges]
    assert names[0] == ["AirVehicleState", "AirVehicleConfiguration", "MissionCommand"]
    assert names[1] == ["KeyValuePair"] and letter_e.out[0].address == "eid100.sid11"
    assert names[2] == ["AirVehicleState", "AirVehicleConfiguration"]
    assert names[3] == ["MissionCommand"]
    assert letter_a and prefix and exact  # every bridge was offered every message


def test_a_message_is_packed_once_and_only_when_a_bridge_wants_it(monkeypatch):
    calls = []
    real = node_module.to_binary
    monkeypatch.setattr(node_module, "to_binary", lambda obj: calls.append(obj) or real(obj))
    bus, node, (a, _), (one, two), _ = make((["afrl"], {}), (["a"], {}))
    a.publish(uxnative.EntityJoin(EntityID=1))  # nobody wants it
    assert calls == []
    a.publish(cmasi.KeyValuePair(Key="k"))
    assert len(calls) == 1 and one.out[0] is two.out[0]  # one packing, shared


def test_import_self_filter_and_own_unicast_are_dropped():
    bus, node, (a, b), (bridge,), _ = make((["z"], {}))
    kvp = cmasi.KeyValuePair(Key="self")
    bridge.received(wrap(kvp, entity_id=E, service_id=bridge.network_id))  # our own ids
    bridge.received(wrap(kvp, address=bridge.unicast, entity_id=7, service_id=3))
    bus.run_until_idle()
    assert a.seen == [] and b.seen == [] and bridge.stats["ignored"] == 2
    bridge.received(wrap(kvp, entity_id=E, service_id=0))  # our entity, another id: fine
    bus.run_until_idle()
    assert len(a.seen) == 1 and a.seen[0][0] == bridge.name


def test_consider_self_generated_restamps_with_the_bridge_group_and_ids():
    bus, node, (a, _), (viewer,), log = make((EVERYTHING, {}))
    tcp = LmcpObjectNetworkTcpBridge(
        node,
        ET.Element("Bridge", TcpAddress="tcp://127.0.0.1:5555", Server="FALSE"),
        BridgeOptions(),
    )
    node.add_bridge(tcp)
    assert tcp.consider_self_generated and tcp.GROUP == "TcpBridge"
    sent = wrap(cmasi.AirVehicleState(ID=400), entity_id=0, service_id=0)
    tcp.received(sent)
    (out,) = viewer.out
    assert (out.group, out.entity_id, out.service_id) == ("TcpBridge", E, tcp.network_id)
    assert (out.address, out.descriptor, out.payload) == (
        sent.address,
        sent.descriptor,
        sent.payload,
    )
    assert json.loads(log.getvalue().splitlines()[-1])["from"] == tcp.name


def test_without_consider_self_generated_the_peer_ids_are_kept():
    bus, node, _, (viewer, plain), _ = make(
        (EVERYTHING, {}), (["q"], {"ConsiderSelfGenerated": "no"})
    )
    sent = wrap(cmasi.KeyValuePair(Key="p"), group="G", entity_id=400, service_id=12)
    plain.received(sent)
    assert viewer.out == [sent]  # exported unchanged, no re-pack


def test_transform_received_message_readdresses_but_keeps_the_descriptor():
    el = bridge_xml("q")
    ET.SubElement(
        el, "TransformReceivedMessage", MessageType="afrl.cmasi.KeyValuePair", Alias="Mailbox"
    )
    bus, node, (a, _), (viewer,), _ = make((EVERYTHING, {}))
    b = FakeBridge(node, el)
    node.add_bridge(b)
    group = bus.add(Recorder("M", group="Mailbox"))
    b.received(wrap(cmasi.KeyValuePair(Key="t"), entity_id=5, service_id=1))
    bus.run_until_idle()
    assert [w.address for w in viewer.out] == ["Mailbox"]
    assert viewer.out[0].descriptor == "afrl.cmasi.KeyValuePair"
    assert a.seen == [] and [m.Key for _, m in group.seen] == ["t"]


def test_an_import_is_never_exported_back_through_its_own_bridge():
    bus, node, _, (amase, viewer), _ = make(
        (EVERYTHING, {"ConsiderSelfGenerated": "false"}), (EVERYTHING, {})
    )
    state = wrap(cmasi.AirVehicleState(ID=400))  # AMASE's 0/0
    status = wrap(cmasi.SessionStatus(ScenarioTime=500))
    amase.received(state)
    amase.received(status)
    assert amase.out == []  # no echo, even subscribed to everything and not re-stamped
    assert viewer.out == [state, status]


def test_unicast_imports_reach_one_service_sidall_reaches_all_others_nobody():
    bus, node, (a, b), (src, viewer), _ = make((["q"], {}), (EVERYTHING, {}))
    kvp = cmasi.KeyValuePair(Key="u")
    src.received(wrap(kvp, address="eid100.sid11", entity_id=7, service_id=1))
    bus.run_until_idle()
    assert a.seen == [] and len(b.seen) == 1
    src.received(wrap(kvp, address="eid100.sidall", entity_id=7, service_id=1))
    bus.run_until_idle()
    assert len(a.seen) == 1 and len(b.seen) == 2
    src.received(wrap(kvp, address="eid400.sid11", entity_id=7, service_id=1))
    src.received(wrap(kvp, address="eid400", entity_id=7, service_id=1))
    bus.run_until_idle()
    assert len(a.seen) == 1 and len(b.seen) == 2  # for nobody here...
    assert [w.address for w in viewer.out][-2:] == ["eid400.sid11", "eid400"]  # ...but passed on


def test_a_reply_to_an_imported_request_goes_back_to_its_source():
    bus, node, _, (src,), _ = make((["e"], {}), services=())

    class Answerer(Service):
        TYPE_NAME = "Answerer"

        def start(self):
            self.on(cmasi.KeyValuePair, lambda m: self.reply(cmasi.KeyValuePair(Key="re")))

    bus.add(Answerer())
    src.received(wrap(cmasi.KeyValuePair(Key="q"), entity_id=400, service_id=21))
    bus.run_until_idle()
    assert [(w.address, w.service_id) for w in src.out] == [
        ("eid400.sid21", node.network_id("Answerer"))
    ]


def test_kill_service_stops_a_bridge_and_removes_a_service_and_is_never_exported():
    said = []
    bus, node, (a, b), (viewer, doomed), _ = make((EVERYTHING, {}), (["a"], {}), say=said.append)

    async def scenario():
        a.publish(uxnative.KillService(ServiceID=doomed.network_id))
        await asyncio.sleep(0)
        await asyncio.sleep(0)

    asyncio.run(scenario())
    assert doomed not in node.bridges and doomed.stops == 1 and doomed.stopped
    a.publish(cmasi.KeyValuePair(Key="after"))
    assert doomed.out == [] and len(viewer.out) == 1  # KillService itself never went out
    viewer.received(wrap(uxnative.KillService(ServiceID=11), address="eid100.sid11", entity_id=9))
    assert "B" not in bus.services and any("removed" in t for t in said)
    viewer.received(wrap(uxnative.KillService(ServiceID=10), address="eid100.sid11", entity_id=9))
    assert "A" in bus.services  # addressed to another service's unicast: not for A
    assert [w.descriptor for w in viewer.out] == ["afrl.cmasi.KeyValuePair"]


def test_a_bad_payload_is_dropped_and_counted_never_raised():
    said = []
    bus, node, (a, _), (bridge,), _ = make((["q"], {}), say=said.append)
    good = wrap(cmasi.KeyValuePair(Key="x"))
    bridge.received(WireMessage(good.address, good.descriptor, "", 0, 0, b"LMCP garbage"))
    assert bridge.stats["dropped"] == 1 and "dropped" in said[0]
    bridge.received(good)
    bus.run_until_idle()
    assert len(a.seen) == 1


def test_unknown_bridge_types_are_a_warning_and_get_no_id(monkeypatch):
    monkeypatch.setitem(BRIDGE_TYPES, "FakeBridge", FakeBridge)
    bus = Bus()
    bus.add(Recorder("A"))
    node = UxasNode(bus, E, "Aircraft", lambda _t: None)
    warnings = []
    cfg = SimpleNamespace(bridges=[ET.Element("Bridge", Type="NoSuchBridge"), bridge_xml("a")])
    (built,) = build_bridges(cfg, node, BridgeOptions(), warnings.append)
    assert warnings == ["gcs run: warning: bridge type NoSuchBridge not implemented (skipped)"]
    assert built.network_id == 11 and node.bridges == [built]


@pytest.mark.parametrize(
    "attrs, problem",
    [
        ({}, "TcpAddress is required"),
        ({"TcpAddress": "127.0.0.1:5555"}, "is not tcp://HOST:PORT"),
        ({"TcpAddress": "tcp://127.0.0.1:99999"}, "beyond 65535"),
        ({"TcpAddress": "tcp://*:5555", "Server": "false"}, "cannot connect to '*'"),
    ],
)
def test_tcp_bridge_configuration_errors_name_the_attribute(attrs, problem):
    node = UxasNode(Bus(), E, "Aircraft", lambda _t: None)
    with pytest.raises(BridgeError, match="TcpAddress") as err:
        LmcpObjectNetworkTcpBridge(node, ET.Element("Bridge", attrs), BridgeOptions())
    assert problem in str(err.value)


def test_tcp_bridge_defaults_and_bind_address():
    node = UxasNode(Bus(), E, "Aircraft", lambda _t: None)
    opts = BridgeOptions(bind_address="127.0.0.1")
    server = LmcpObjectNetworkTcpBridge(node, ET.Element("Bridge", TcpAddress="tcp://*:9999"), opts)
    assert server.server and server.consider_self_generated and server.endpoint == "127.0.0.1:9999"
    wild = LmcpObjectNetworkTcpBridge(
        node, ET.Element("Bridge", TcpAddress="tcp://*:9"), BridgeOptions()
    )
    assert wild.host == "0.0.0.0"


def test_pugixml_booleans():
    el = ET.Element("B", a="TRUE", b="FALSE", c="yes", d="0", e="", f="1")
    assert [xml_bool(el, k, None) for k in "abcdef"] == [True, False, True, False, False, True]
    assert xml_bool(el, "missing", True) is True


# -- the TCP bridge on loopback (ports chosen by the OS) --------------------------------------


async def _read_frames(reader, n, timeout=5.0):
    frames, got = SentinelReader(), []
    while len(got) < n:
        chunk = await asyncio.wait_for(reader.read(65536), timeout)
        assert chunk, f"stream ended after {len(got)} of {n} frames"
        got += [WireMessage.decode(p) for p in frames.feed(chunk)]
    return got


def test_tcp_server_reads_each_client_apart_and_sends_to_all():
    async def scenario():
        said = []
        bus, node, (a, _), _, _ = make(say=said.append)
        el = ET.Element("Bridge", TcpAddress="tcp://*:0")
        ET.SubElement(el, "SubscribeToMessage", MessageType="afrl")
        server = LmcpObjectNetworkTcpBridge(node, el, BridgeOptions(bind_address="127.0.0.1"))
        node.add_bridge(server)
        await server.start()
        (r1, w1), (r2, w2) = [await asyncio.open_connection("127.0.0.1", server.port) for _ in "12"]
        while len(server.clients) < 2:
            await asyncio.sleep(0.01)
        f1 = frame(wrap(cmasi.KeyValuePair(Key="one"), entity_id=1).encode())
        f2 = frame(wrap(cmasi.KeyValuePair(Key="two"), entity_id=2).encode())
        for writer, part in ((w1, f1[:30]), (w2, f2[:50]), (w1, f1[30:]), (w2, f2[50:])):
            writer.write(part)  # the two clients' frames arrive interleaved
            await asyncio.sleep(0.02)
        bus.run_until_idle()
        assert sorted(m.Key for _, m in a.seen) == ["one", "two"]
        a.publish(cmasi.KeyValuePair(Key="out"))
        got1, got2 = await _read_frames(r1, 1), await _read_frames(r2, 1)
        assert [w.object().Key for w in got1 + got2] == ["out", "out"]
        w2.close()  # a client vanishing is no problem for the sends
        await asyncio.sleep(0.05)
        for k in range(3):
            a.publish(cmasi.KeyValuePair(Key=f"after{k}"))
        assert [w.object().Key for w in await _read_frames(r1, 3)] == ["after0", "after1", "after2"]
        for _ in range(2):  # above OpenUxAS's 8 KiB chunk: sent anyway, said once
            a.publish(cmasi.KeyValuePair(Key="big", Value="x" * 9000))
        assert [w.object().Key for w in await _read_frames(r1, 2)] == ["big", "big"]
        assert server.stats["oversize"] == 2 and sum(">= 8192" in t for t in said) == 1
        w1.close()
        await server.stop()
        assert server.stats["frames_in"] == 2 and server.stats["dropped"] == 0

    asyncio.run(scenario())


def test_tcp_client_queues_a_bounded_outage_and_delivers_it_on_connect(monkeypatch):
    monkeypatch.setattr(tcp_bridge, "QUEUE_LIMIT", 3)

    async def scenario():
        got = asyncio.Queue()

        async def serve(reader, writer):
            for w in await _read_frames(reader, 3):
                await got.put(w.object().Key)
            writer.close()

        plain = await asyncio.start_server(serve, "127.0.0.1", 0)
        port = plain.sockets[0].getsockname()[1]
        bus, node, (a, _), _, _ = make()
        el = ET.Element("Bridge", TcpAddress=f"tcp://127.0.0.1:{port}", Server="0")
        ET.SubElement(el, "SubscribeToMessage", MessageType="a")
        client = LmcpObjectNetworkTcpBridge(node, el, BridgeOptions())
        node.add_bridge(client)
        for k in range(5):  # before start: nobody connected yet
            a.publish(cmasi.KeyValuePair(Key=str(k)))
        assert client.stats["queue_dropped"] == 2
        await client.start()
        keys = [await asyncio.wait_for(got.get(), 5.0) for _ in range(3)]
        assert keys == ["2", "3", "4"]  # the oldest went first
        await client.stop()
        plain.close()
        await plain.wait_closed()

    asyncio.run(scenario())
