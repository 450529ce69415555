"""LmcpObjectNetworkPublishPullBridge against plain pyzmq peers, as OpenUxAS's own Python tests
talk to it (tests/cpp/pylmcp): a SUB (connect, subscribe "") hears our entity's messages as
one-frame envelopes, a PUSH (connect) puts envelopes on our bus. In-process with a Bus and a
UxasNode, and once through ``gcs run`` of a cfg."""

import asyncio
import functools
import json
import re
import socket
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import zmq

from gcs.network.bridge import BridgeError, BridgeOptions
from gcs.network.envelope import WireMessage, wrap
from gcs.network.node import UxasNode
from gcs.network.publish_pull_bridge import (
    HIGH_WATER_MARK,
    LmcpObjectNetworkPublishPullBridge,
    bind_endpoint,
)
from services.bus import Bus
from services.messages import cmasi, write_xml
from services.service import Service

ROOT = Path(__file__).resolve().parents[2]
E = 400
LOOPBACK = BridgeOptions(bind_address="127.0.0.1")


class Recorder(Service):
    TYPE_NAME = "Recorder"

    def __init__(self, name, types):
        super().__init__(name=name)
        self.types, self.seen = types, []

    def start(self):
        for t in self.types:
            self.on(t, lambda m: self.seen.append((self.envelope.sender, m)))


def bridge_element(*subscriptions, **attrs) -> ET.Element:
    attrs = {"AddressPUB": "tcp://*:*", "AddressPULL": "tcp://*:*", **attrs}
    el = ET.Element("Bridge", {"Type": LmcpObjectNetworkPublishPullBridge.TYPE_NAME, **attrs})
    for s in subscriptions:
        ET.SubElement(el, "SubscribeToMessage", MessageType=s)
    return el


class Rig:
    """A bus, a node, a Recorder and Publish/Pull bridges, with pyzmq SUB and PUSH peers."""

    def __init__(self, *elements):
        self.bus = Bus()
        self.said: list[str] = []
        self.rec = self.bus.add(
            Recorder("rec", (cmasi.AirVehicleState, cmasi.KeyValuePair, cmasi.SessionStatus))
        )
        self.talker = self.bus.add(Recorder("talker", ()))
        self.node = UxasNode(self.bus, E, "Aircraft", self.said.append)
        self.bridges = []
        for el in elements:
            b = LmcpObjectNetworkPublishPullBridge(self.node, el, LOOPBACK)
            self.node.add_bridge(b)
            self.bridges.append(b)
        self.ctx = zmq.Context()
        self.subs, self.pushes = [], []

    async def start(self):
        for b in self.bridges:
            await b.start()
        for b in self.bridges:
            sub = self.ctx.socket(zmq.SUB)
            sub.setsockopt(zmq.LINGER, 0)
            sub.setsockopt_string(zmq.SUBSCRIBE, "")
            sub.connect(b.pub_endpoint)
            push = self.ctx.socket(zmq.PUSH)
            push.setsockopt(zmq.LINGER, 0)
            push.connect(b.pull_endpoint)
            self.subs.append(sub)
            self.pushes.append(push)

    async def stop(self):
        await self.node.stop()
        for s in self.subs + self.pushes:
            s.close(linger=0)
        self.ctx.term()

    async def pump(self, until, timeout_s=3.0, publish=None):
        """Advance the loop and the bus until ``until()`` holds (``publish()`` each round)."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if publish is not None:
                publish()
            self.bus.run_until_idle()
            await asyncio.sleep(0.01)
            if until():
                return True
        return False


def in_loop(test):
    """Run an async test body in a fresh event loop (no pytest-asyncio here)."""

    @functools.wraps(test)
    def run(*args, **kwargs):
        asyncio.run(asyncio.wait_for(test(*args, **kwargs), 20))

    return run


def received(sub: zmq.Socket) -> list[list[bytes]]:
    out = []
    while True:
        try:
            out.append(sub.recv_multipart(flags=zmq.NOBLOCK))
        except zmq.Again:
            return out


def test_bind_endpoint_rules():
    assert bind_endpoint("tcp://*:5556", "AddressPUB", "127.0.0.1") == "tcp://127.0.0.1:5556"
    assert bind_endpoint("tcp://*:5556", "AddressPUB", None) == "tcp://*:5556"
    assert bind_endpoint("tcp://10.0.0.1:5556", "AddressPUB", "127.0.0.1") == (
        "tcp://10.0.0.1:5556"
    )
    assert bind_endpoint("ipc:///tmp/x", "AddressPUB", None) == "ipc:///tmp/x"
    for bad in ("5556", "tcp://*", "tcp://host:99999", "udp://*:1", ""):
        with pytest.raises(BridgeError, match="AddressPULL"):
            bind_endpoint(bad, "AddressPULL", None)


def test_defaults_and_class_constants():
    node = UxasNode(Bus(), E, "Aircraft", lambda _t: None)
    el = ET.Element("Bridge", {"Type": LmcpObjectNetworkPublishPullBridge.TYPE_NAME})
    b = LmcpObjectNetworkPublishPullBridge(node, el, BridgeOptions())
    assert (b.address_pub, b.address_pull) == ("tcp://*:5556", "tcp://*:5555")
    assert b.consider_self_generated is False and b.LOCAL_ONLY
    assert b.GROUP == "PublishPullBridge" and HIGH_WATER_MARK == 100_000


@in_loop
async def test_sub_hears_our_messages_as_one_frame_envelopes():
    rig = Rig(bridge_element("afrl.cmasi.KeyValuePair"))
    await rig.start()
    try:
        got = []
        sent = cmasi.KeyValuePair(Key="source", Value="x")

        def publish():  # until the SUB has joined (ZeroMQ's slow joiner), say it again
            rig.bus.publish(sent, sender="talker")
            rig.bus.publish(cmasi.SessionStatus(), sender="talker")  # not subscribed
            got.extend(received(rig.subs[0]))

        assert await rig.pump(lambda: got, publish=publish), "the SUB heard nothing"
        assert all(len(frames) == 1 for frames in got)
        wm = WireMessage.decode(got[0][0])
        assert wm.address == "afrl.cmasi.KeyValuePair"
        assert wm.descriptor == "afrl.cmasi.KeyValuePair" and wm.group == ""
        assert (wm.entity_id, wm.service_id) == (E, rig.node.network_id("talker"))
        assert wm.object() == sent
        # the frame is the bare envelope: no sentinel markers around it
        assert got[0][0] == wm.encode() and not got[0][0].startswith(b"+=+=+=+=")
        assert all(WireMessage.decode(f[0]).descriptor.endswith("KeyValuePair") for f in got)
        assert rig.bridges[0].stats["frames_out"] >= len(got)
    finally:
        await rig.stop()


@in_loop
async def test_push_reaches_the_bus_and_bad_envelopes_are_counted():
    rig = Rig(bridge_element("afrl.cmasi.AirVehicleState"))
    await rig.start()
    bridge = rig.bridges[0]
    push = rig.pushes[0]
    try:
        state = cmasi.AirVehicleState(ID=400, Airspeed=22.0, Heading=90.0)
        good = wrap(state, entity_id=E, service_id=0).encode()
        bad_lmcp = wrap(cmasi.KeyValuePair(Key="k"), entity_id=E).encode()[:-6] + b"broken"
        push.send(b"no envelope at all")
        push.send_multipart([b"afrl.cmasi.AirVehicleState", good])  # two frames
        push.send(bad_lmcp)  # a valid envelope, LMCP checksum wrong
        push.send(good)
        assert await rig.pump(lambda: rig.rec.seen), "the PUSHed state never reached the bus"
        sender, msg = rig.rec.seen[0]
        assert sender == bridge.name and msg == state
        assert bridge.stats["frames_in"] == 4
        assert bridge.stats["dropped"] == 3
        assert any("2-frame" in s for s in rig.said)
        # imported from entity E, service 0: not ours, but imported by this bridge, so the SUB
        # hears nothing back (no echo)
        await asyncio.sleep(0.2)
        assert [WireMessage.decode(f[0]).descriptor for f in received(rig.subs[0])] == []
        # ids equal to (entity, this bridge's id): our own, dropped as ignored
        push.send(wrap(state, entity_id=E, service_id=bridge.network_id).encode())
        assert await rig.pump(lambda: bridge.stats.get("ignored", 0) == 1)
        assert len(rig.rec.seen) == 1
    finally:
        await rig.stop()


@in_loop
async def test_local_only_and_self_generated_restamp():
    """Two Publish/Pull bridges: what the first imports from entity 7 is not ours, so the second
    does not publish it; with ConsiderSelfGenerated it becomes ours (group PublishPullBridge, our
    ids) and the second publishes it."""
    plain = bridge_element("afrl.cmasi.KeyValuePair")
    restamp = bridge_element("afrl.cmasi.KeyValuePair", ConsiderSelfGenerated="true")
    out = bridge_element("afrl.cmasi.KeyValuePair")
    rig = Rig(plain, restamp, out)
    await rig.start()
    try:
        kv = cmasi.KeyValuePair(Key="from", Value="seven")
        foreign = wrap(kv, entity_id=7, service_id=3).encode()
        got = []

        def publish():
            rig.pushes[1].send(foreign)
            got.extend(received(rig.subs[2]))

        assert await rig.pump(lambda: got, publish=publish)
        wm = WireMessage.decode(got[0][0])
        assert (wm.group, wm.entity_id, wm.service_id) == (
            "PublishPullBridge",
            E,
            rig.bridges[1].network_id,
        )
        rig.pushes[0].send(foreign)  # not re-stamped: entity 7, never exported
        n_seen = len(rig.rec.seen)
        assert await rig.pump(lambda: len(rig.rec.seen) > n_seen)
        await asyncio.sleep(0.2)
        rig.bus.run_until_idle()
        later = [WireMessage.decode(f[0]) for f in received(rig.subs[2])]
        assert all(w.entity_id == E for w in later)
    finally:
        await rig.stop()


@in_loop
async def test_port_in_use_is_a_bridge_error():
    holder = socket.socket()
    holder.bind(("127.0.0.1", 0))
    holder.listen()
    port = holder.getsockname()[1]
    node = UxasNode(Bus(), E, "Aircraft", lambda _t: None)
    el = bridge_element(AddressPUB=f"tcp://*:{port}")
    b = LmcpObjectNetworkPublishPullBridge(node, el, LOOPBACK)
    try:
        with pytest.raises(BridgeError, match=f"AddressPUB=tcp://127.0.0.1:{port}"):
            await b.start()
    finally:
        holder.close()


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_gcs_run_with_a_publish_pull_bridge(tmp_path):
    pub_port, pull_port = free_port(), free_port()
    msgs = tmp_path / "MessagesToSend"
    msgs.mkdir()
    lines = []
    for i in range(12):  # one KeyValuePair every 250 ms from 0.5 s: the SUB joins meanwhile
        name = f"KeyValuePair_{i}.xml"
        (msgs / name).write_text(write_xml(cmasi.KeyValuePair(Key="tick", Value=str(i))))
        lines.append(f'        <Message MessageFileName="{name}" SendTime_ms="{500 + 250 * i}"/>')
    cfg = tmp_path / "cfg_pubpull.xml"
    cfg.write_text(
        f'<UxAS EntityID="{E}" FormatVersion="1.0" EntityType="Aircraft">\n'
        '    <Service Type="SendMessagesService" PathToMessageFiles="MessagesToSend/">\n'
        + "\n".join(lines)
        + "\n    </Service>\n"
        f'    <Bridge Type="LmcpObjectNetworkPublishPullBridge" AddressPUB="tcp://*:{pub_port}"'
        f' AddressPULL="tcp://*:{pull_port}">\n'
        '        <SubscribeToMessage MessageType="afrl.cmasi.KeyValuePair"/>\n'
        "    </Bridge>\n</UxAS>\n"
    )
    log = tmp_path / "bus.jsonl"
    cmd = [sys.executable, "-m", "gcs.cli", "run", str(cfg), "--duration", "4"]
    cmd += ["--log", str(log), "--bind-address", "127.0.0.1"]
    proc = subprocess.Popen(
        cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    ctx = zmq.Context()
    sub, push = ctx.socket(zmq.SUB), ctx.socket(zmq.PUSH)
    got = []
    try:
        sub.setsockopt_string(zmq.SUBSCRIBE, "")
        sub.connect(f"tcp://127.0.0.1:{pub_port}")
        push.connect(f"tcp://127.0.0.1:{pull_port}")
        state = cmasi.AirVehicleState(ID=E, Airspeed=21.0)
        push.send(wrap(state, entity_id=E, service_id=0).encode())
        push.send(b"garbage")
        poller = zmq.Poller()
        poller.register(sub, zmq.POLLIN)
        deadline = time.monotonic() + 8
        while proc.poll() is None and time.monotonic() < deadline:
            if poller.poll(100):
                got.append(sub.recv_multipart())
        out, err = proc.communicate(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        sub.close(linger=0)
        push.close(linger=0)
        ctx.term()
    assert proc.returncode == 0, err
    values = [WireMessage.decode(f[0]).object().Value for f in got]
    assert values and values == sorted(values, key=int), values
    assert all(WireMessage.decode(f[0]).entity_id == E for f in got)
    bus = [json.loads(line) for line in log.read_text().splitlines()]
    states = [b for b in bus if b["msg"]["LmcpType"] == "afrl.cmasi.AirVehicleState"]
    assert states and states[0]["from"] == "LmcpObjectNetworkPublishPullBridge"
    assert states[0]["msg"]["Airspeed"] == 21.0
    summary = [line for line in out.splitlines() if "PublishPullBridge" in line]
    assert summary and re.search(r"frames in 2\b.*, dropped 1\b", summary[0]), out
    assert "Traceback" not in err
