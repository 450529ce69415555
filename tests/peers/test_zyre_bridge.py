"""LmcpObjectNetworkZeroMqZyreBridge on loopback: two UxAS nodes in one process find each other
by ZRE beacons, announce each other (EntityJoin/EntityExit) and whisper what the other asked
for; stray ZRE peers (no, bad or our own EntityID; garbage whispers) are refused or dropped,
never fatal. Beacons and the inbox stay on the interface asked for, here lo."""

import asyncio
import functools
import socket
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from pyre.zhelper import get_ifaddrs

from gcs.network.bridge import BridgeError, BridgeOptions
from gcs.network.envelope import wrap
from gcs.network.node import UxasNode
from gcs.network.sentinel import frame
from gcs.network.zre_node import ZreNode, interface_address
from gcs.network.zyre_bridge import LmcpObjectNetworkZeroMqZyreBridge, subscribe_header
from services.bus import Bus
from services.messages import cmasi, uxnative, uxtask
from services.service import Service

ROOT = Path(__file__).resolve().parents[2]
CFG_1000 = ROOT / "tests" / "scenarios" / "distributed" / "cfg_1000.xml"
LO = BridgeOptions(network_device="lo")
STATE = "afrl.cmasi.AirVehicleState"
COORD = "uxas.messages.task.AssignmentCoordination"
WATCHED = (cmasi.AirVehicleState, cmasi.KeyValuePair, uxnative.EntityJoin, uxnative.EntityExit)


def in_loop(test):
    """Run an async test body in a fresh event loop (no pytest-asyncio here)."""

    @functools.wraps(test)
    def run(*args, **kwargs):
        asyncio.run(asyncio.wait_for(test(*args, **kwargs), 30))

    return run


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Recorder(Service):
    TYPE_NAME = "Recorder"

    def __init__(self, name, types=WATCHED):
        super().__init__(name=name)
        self.types, self.seen = types, []

    def start(self):
        for t in self.types:
            self.on(t, lambda m: self.seen.append((self.envelope.sender, m)))

    def of(self, cls):
        return [m for _s, m in self.seen if isinstance(m, cls)]


def zyre_element(port, *, external=(STATE, COORD), local=(), **attrs) -> ET.Element:
    el = ET.Element(
        "Bridge",
        {
            "Type": LmcpObjectNetworkZeroMqZyreBridge.TYPE_NAME,
            "NetworkDevice": "eth0",
            "BeaconPort": str(port),
            **attrs,
        },
    )
    for m in external:
        ET.SubElement(el, "SubscribeToExternalMessage", MessageType=m)
    for m in local:
        ET.SubElement(el, "SubscribeToMessage", MessageType=m)
    return el


class Entity:
    """One UxAS node in this process: bus, recorder, a talking service, node, Zyre bridge."""

    def __init__(self, entity_id, port, **kw):
        self.bus = Bus()
        self.rec = self.bus.add(Recorder("rec"))
        self.talker = self.bus.add(Recorder("talker", ()))
        self.said: list[str] = []
        self.node = UxasNode(self.bus, entity_id, "Aircraft", self.said.append)
        self.bridge = LmcpObjectNetworkZeroMqZyreBridge(self.node, zyre_element(port, **kw), LO)
        self.node.add_bridge(self.bridge)
        self.imported = []  # every WireMessage the bridge puts on the bus, as it does
        original = self.node.deliver

        def spy(bridge, wm):
            if not wm.descriptor.startswith("uxas.messages.uxnative.Entity"):
                self.imported.append(wm)
            original(bridge, wm)

        self.node.deliver = spy


async def pump(entities, until, timeout_s=5.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        for e in entities:
            e.bus.run_until_idle()
        if until():
            return True
        await asyncio.sleep(0.005)
    return False


def udp_sockets_on(port: int) -> list[str]:
    """Local IPv4 addresses of every UDP socket on ``port`` (Linux /proc/net/udp)."""
    out = []
    for line in Path("/proc/net/udp").read_text().splitlines()[1:]:
        local = line.split()[1]
        addr_hex, port_hex = local.split(":")
        if int(port_hex, 16) == port:
            out.append(socket.inet_ntoa(int(addr_hex, 16).to_bytes(4, "little")))
    return out


# -- configuration --------------------------------------------------------------------------
def test_interface_lookup_and_errors():
    lo = interface_address("lo")
    assert (lo.address, lo.broadcast, lo.is_loopback) == ("127.0.0.1", "127.255.255.255", True)
    node = UxasNode(Bus(), 1000, "Aircraft", lambda _t: None)
    with pytest.raises(BridgeError, match="'nosuchif0' does not exist"):
        LmcpObjectNetworkZeroMqZyreBridge(node, zyre_element(5670), BridgeOptions("", "nosuchif0"))
    without_ipv4 = [
        name
        for _i, name in socket.if_nameindex()
        if not any(socket.AF_INET in e.get(name, {}) for e in get_ifaddrs())
    ]
    if without_ipv4:
        with pytest.raises(BridgeError, match="has no IPv4 address"):
            LmcpObjectNetworkZeroMqZyreBridge(
                node, zyre_element(5670), BridgeOptions(network_device=without_ipv4[0])
            )
    gossip = zyre_element(5670, GossipEndpoint="tcp://127.0.0.1:39000")
    with pytest.raises(BridgeError, match="gossip discovery not supported"):
        LmcpObjectNetworkZeroMqZyreBridge(node, gossip, LO)
    with pytest.raises(BridgeError, match="BeaconPort"):
        LmcpObjectNetworkZeroMqZyreBridge(node, zyre_element("x"), LO)


def test_headers_and_defaults():
    assert subscribe_header([STATE, COORD, STATE], 1000) == f"{STATE};{COORD};eid1000"
    assert subscribe_header([], 7) == "eid7"
    node = UxasNode(Bus(), 1000, "Aircraft", lambda _t: None)
    b = LmcpObjectNetworkZeroMqZyreBridge(node, zyre_element(5670, external=(STATE, COORD)), LO)
    assert b.headers == {
        "EntityID": "1000",
        "EntityType": "Aircraft",
        "SubscribeToMessage": f"{STATE};{COORD};eid1000",
    }
    assert b.device == "lo" and b.interface.address == "127.0.0.1"  # the option wins over eth0
    assert b.consider_self_generated is False and b.LOCAL_ONLY and b.GROUP == "ZyreBridge"


# -- two nodes ------------------------------------------------------------------------------
@in_loop
async def test_two_nodes_discover_whisper_and_leave():
    port = free_udp_port()
    a = Entity(1000, port, local=("afrl.cmasi.KeyValuePair",))
    b = Entity(2000, port)
    await a.bridge.start()
    await b.bridge.start()
    try:
        t0 = time.monotonic()
        both = lambda: a.rec.of(uxnative.EntityJoin) and b.rec.of(uxnative.EntityJoin)  # noqa: E731
        assert await pump([a, b], both), (a.said, b.said)
        discovery_s = time.monotonic() - t0
        assert discovery_s < 3.0
        (join,) = a.rec.of(uxnative.EntityJoin)
        assert (join.EntityID, join.Label) == (2000, "Aircraft")
        assert a.rec.seen[0][0] == a.bridge.name  # put on the bus by the bridge
        (peer,) = a.bridge.peers.values()
        assert peer.prefixes == [STATE, COORD, "eid2000"] and peer.entity_id == 2000

        # a state of our own entity: one whisper to the peer, who gets it unchanged
        state = cmasi.AirVehicleState(ID=1000, Airspeed=22.0)
        a.bus.publish(state, sender="talker")
        assert await pump([a, b], lambda: b.rec.of(cmasi.AirVehicleState))
        assert b.rec.of(cmasi.AirVehicleState) == [state]
        wm = b.imported[0]
        assert (wm.address, wm.entity_id, wm.service_id, wm.group) == (
            STATE,
            1000,
            a.node.network_id("talker"),
            "",
        )
        assert a.bridge.stats["frames_out"] == 1 and b.bridge.stats["frames_in"] == 1
        # imported into b, so b never whispers it back (not ours, and imported by that bridge)
        await pump([a, b], lambda: False, 0.3)
        assert b.bridge.stats["frames_out"] == 0

        # KeyValuePair: our own SubscribeToMessage only, the peer never asked: no whisper
        a.bus.publish(cmasi.KeyValuePair(Key="k"), sender="talker")
        # addressed to eid2000, which the peer advertised: whispered though we never listed it
        a.bus.send(uxtask.AssignmentCoordination(CoordinatedAutomationRequestID=5), "eid2000")
        assert await pump([a, b], lambda: len(b.imported) == 2)
        assert b.imported[1].address == "eid2000"
        await pump([a, b], lambda: False, 0.3)
        assert a.bridge.stats["frames_out"] == 2 and not b.rec.of(cmasi.KeyValuePair)

        # a message of another entity (say imported over TCP) is not ours to whisper
        a.node.deliver(a.bridge, wrap(state, entity_id=7, service_id=3))
        a.bus.run_until_idle()
        assert a.bridge.stats["frames_out"] == 2

        # beacons and inbox on loopback only
        assert a.bridge.beacon_bound == ("127.255.255.255", port)
        assert a.bridge.beacon_destinations == {("127.255.255.255", port)}
        assert a.bridge.endpoint.startswith("tcp://127.0.0.1:")
        if Path("/proc/net/udp").exists():
            bound = udp_sockets_on(port)
            assert len(bound) == 2 and set(bound) == {"127.255.255.255"}

        # a stops: b hears at once (the port-0 beacon), and says EntityExit
        await a.bridge.stop()
        assert await pump([b], lambda: b.rec.of(uxnative.EntityExit), 3.0)
        (gone,) = b.rec.of(uxnative.EntityExit)
        assert gone.EntityID == 1000 and not b.bridge.peers
    finally:
        await a.bridge.stop()
        await b.bridge.stop()
    print(f"discovery {discovery_s * 1000:.0f} ms")


@in_loop
async def test_stray_peers_are_refused_and_bad_whispers_dropped():
    port = free_udp_port()
    us = Entity(1000, port, ConsiderSelfGenerated="true")
    await us.bridge.start()
    lo = interface_address("lo")
    strays = []
    try:
        for headers in ({}, {"EntityID": "abc"}, {"EntityID": "1000"}):
            z = ZreNode("stray", lo, port)
            for k, v in headers.items():
                z.set_header(k, v)
            z.start()
            strays.append(z)
        assert await pump([us], lambda: us.bridge.stats["peers_rejected"] == 3), us.said
        assert not us.bridge.peers and not us.rec.of(uxnative.EntityJoin)
        assert any("no EntityID header" in s for s in us.said)
        assert any("'abc', no number" in s for s in us.said)
        assert any("our own EntityID 1000" in s for s in us.said)

        peer = ZreNode("3000", lo, port)
        peer.set_header("EntityID", "3000")
        peer.set_header("SubscribeToMessage", "eid3000")
        peer.start()
        strays.append(peer)
        assert await pump([us], lambda: us.rec.of(uxnative.EntityJoin))
        target = None
        deadline = time.monotonic() + 3
        while target is None and time.monotonic() < deadline:
            ours = [
                e for e in peer.poll() if e.kind == "ENTER" and e.endpoint == us.bridge.endpoint
            ]
            target = ours[0].peer if ours else None
            await asyncio.sleep(0.01)
        assert target is not None
        state = cmasi.AirVehicleState(ID=3000, Airspeed=20.0)
        peer.whisper(target, b"garbage, no frame")
        peer.whisper(target, frame(wrap(state, entity_id=1000).encode()))  # our own entity
        peer.whisper(target, frame(wrap(state, address=us.bridge.unicast, entity_id=3000).encode()))
        peer.whisper(target, frame(b"not an envelope"))
        good = frame(wrap(state, entity_id=3000, service_id=12).encode())
        peer.whisper(target, good + good)  # two frames in one whisper: the first is taken
        assert await pump([us], lambda: us.rec.of(cmasi.AirVehicleState)), us.said
        await pump([us], lambda: False, 0.2)
        assert us.rec.of(cmasi.AirVehicleState) == [state]
        stats = us.bridge.stats
        assert stats["frames_in"] == 5 and stats["ignored"] == 2 and stats["dropped"] == 3
        # ConsiderSelfGenerated: re-stamped as ours (group ZyreBridge, our ids) on the bus
        (wm,) = us.imported
        assert (wm.group, wm.entity_id, wm.service_id) == ("ZyreBridge", 1000, us.bridge.network_id)
    finally:
        for z in strays:
            z.stop()
        await us.bridge.stop()


@in_loop
async def test_beacon_port_taken_is_a_bridge_error():
    port = free_udp_port()
    holder = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)  # no SO_REUSEADDR: exclusive
    holder.bind(("127.255.255.255", port))
    us = Entity(1000, port)
    try:
        with pytest.raises(BridgeError, match=f"beacon socket on 127.255.255.255:{port}"):
            await us.bridge.start()
        assert us.bridge.stopped
    finally:
        holder.close()
        await us.bridge.stop()


def test_gcs_run_names_a_missing_interface():
    done = subprocess.run(
        [sys.executable, "-m", "gcs.cli", "run", str(CFG_1000), "--network-device", "nosuchif0"],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=ROOT,
    )
    assert done.returncode == 2, done
    errors = [line for line in done.stderr.splitlines() if line.startswith("gcs run:")]
    assert len(errors) == 1 and "nosuchif0" in errors[0], done.stderr
    assert "Traceback" not in done.stderr
