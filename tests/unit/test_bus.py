"""The bus: type and base-type subscription, groups, return-to-sender, FIFO, timers, the log."""

import io
import json

from services.bus import Bus
from services.clock import Clock
from services.messages import cmasi, from_json, uxtask
from services.service import Service


class Recorder(Service):
    TYPE_NAME = "Recorder"

    def __init__(self, name, types=(), groups=()):
        super().__init__(name=name)
        self.types, self.seen = types, []
        for g in groups:
            self.join(g)

    def start(self):
        for t in self.types:
            self.on(t, lambda m, t=t: self.seen.append((self.now_ms(), self.envelope.sender, m)))


def test_base_type_subscription_receives_descendants_once():
    bus = Bus()
    states = bus.add(Recorder("states", [cmasi.EntityState]))
    both = bus.add(Recorder("both", [cmasi.EntityState, cmasi.AirVehicleState]))
    air = bus.add(Recorder("air", [cmasi.AirVehicleState]))
    bus.publish(cmasi.AirVehicleState(ID=1))
    bus.publish(cmasi.EntityState(ID=2))
    bus.run_until_idle()
    assert [m.ID for _, _, m in states.seen] == [1, 2]
    assert [m.ID for _, _, m in both.seen] == [1, 2]
    assert [m.ID for _, _, m in air.seen] == [1]
    assert bus.faults == []


def test_group_mailbox_and_return_to_sender():
    bus = Bus()

    class Planner(Service):
        TYPE_NAME = "Planner"

        def start(self):
            self.join("AircraftPathPlanner")
            self.on(cmasi.KeyValuePair, lambda m: self.reply(cmasi.KeyValuePair(Key="re:" + m.Key)))

    asker = bus.add(Recorder("asker", [cmasi.KeyValuePair]))
    other = bus.add(Recorder("other", [cmasi.KeyValuePair]))
    bus.add(Planner())
    outsider = bus.add(Recorder("outsider", []))
    bus.send(cmasi.KeyValuePair(Key="q"), to="AircraftPathPlanner", sender="asker")
    bus.run_until_idle()
    assert [m.Key for _, _, m in asker.seen] == ["re:q"]  # the reply went back to the asker only
    assert other.seen == [] and outsider.seen == []


def test_a_service_does_not_receive_its_own_broadcast():
    bus = Bus()
    a = bus.add(Recorder("a", [cmasi.KeyValuePair]))
    b = bus.add(Recorder("b", [cmasi.KeyValuePair]))
    a.publish(cmasi.KeyValuePair(Key="x"))
    bus.run_until_idle()
    assert a.seen == [] and len(b.seen) == 1 and b.seen[0][1] == "a"


def test_fifo_across_services_and_messages_published_while_handling():
    bus = Bus()
    order = []

    class Echo(Service):
        TYPE_NAME = "Echo"

        def start(self):
            self.on(cmasi.KeyValuePair, self.handle)

        def handle(self, m):
            order.append(m.Key)
            if m.Key.startswith("in"):
                self.publish(cmasi.KeyValuePair(Key="echo-" + m.Key))

    bus.add(Echo())
    bus.add(Recorder("r", [cmasi.KeyValuePair]))
    for k in ("in1", "in2", "in3"):
        bus.publish(cmasi.KeyValuePair(Key=k))
    bus.run_until_idle()
    # breadth first: the three inputs, then the echoes in the order they were published
    assert order == ["in1", "in2", "in3"]
    assert [m.Key for _, _, m in bus.services["r"].seen] == [
        "in1",
        "in2",
        "in3",
        "echo-in1",
        "echo-in2",
        "echo-in3",
    ]


def test_unique_names_for_services_of_one_type():
    bus = Bus()
    a, b = bus.add(Recorder("task", [])), bus.add(Recorder("task", []))
    assert (a.name, b.name) == ("task", "task#2")


def test_timers_on_a_manual_clock():
    clock = Clock()
    bus = Bus(clock)
    fired = []

    class Ticker(Service):
        TYPE_NAME = "Ticker"

        def start(self):
            self.periodic = self.call_every(1000, lambda: fired.append(("tick", self.now_ms())))
            self.call_later(2500, lambda: fired.append(("once", self.now_ms())))
            self.call_at(200, lambda: self.publish(cmasi.KeyValuePair(Key="at200")))

    r = bus.add(Recorder("r", [cmasi.KeyValuePair]))
    t = bus.add(Ticker())
    bus.run_until(3000)
    assert fired == [("tick", 1000), ("tick", 2000), ("once", 2500), ("tick", 3000)]
    assert [(ts, m.Key) for ts, _, m in r.seen] == [(200, "at200")]
    t.periodic.cancel()
    bus.run_until(6000)
    assert len(fired) == 4 and clock.now_ms() == 6000
    bus.remove(r)
    bus.publish(cmasi.KeyValuePair(Key="late"))
    bus.run_until_idle()
    assert len(r.seen) == 1


def test_removed_service_timers_stop():
    bus = Bus()
    fired = []

    class Ticker(Service):
        TYPE_NAME = "Ticker"

        def start(self):
            self.call_every(100, lambda: fired.append(self.now_ms()))

    t = bus.add(Ticker())
    bus.run_until(250)
    bus.remove(t)
    bus.run_until(1000)
    assert fired == [100, 200]


def test_a_failing_handler_becomes_a_service_status_and_the_bus_goes_on():
    bus = Bus()

    class Broken(Service):
        TYPE_NAME = "Broken"

        def start(self):
            self.on(cmasi.KeyValuePair, lambda m: 1 / 0)

    bus.add(Broken())
    watcher = bus.add(Recorder("w", [cmasi.ServiceStatus, cmasi.KeyValuePair]))
    bus.publish(cmasi.KeyValuePair(Key="boom"))
    bus.publish(cmasi.KeyValuePair(Key="after"))
    bus.run_until_idle()
    kinds = [type(m).__name__ for _, _, m in watcher.seen]
    assert kinds == ["KeyValuePair", "KeyValuePair", "ServiceStatus", "ServiceStatus"]
    status = watcher.seen[2][2]
    assert status.StatusType is cmasi.ServiceStatusType.Error
    assert "ZeroDivisionError" in status.Info[0].Value
    assert [f.service for f in bus.faults] == ["Broken", "Broken"]


def test_bus_log_has_one_json_line_per_message_in_delivery_order():
    log = io.StringIO()
    clock = Clock(start_ms=40)
    bus = Bus(clock, log=log)
    bus.add(Recorder("r", [cmasi.KeyValuePair]))
    bus.publish(cmasi.KeyValuePair(Key="a"), sender="me")
    bus.send(uxtask.TaskInitialized(TaskID=3), to="NobodyListens", sender="me")
    bus.run_until_idle()
    lines = [json.loads(x) for x in log.getvalue().splitlines()]
    assert [sorted(x) for x in lines] == [["from", "msg", "t_ms", "to"]] * 2
    assert lines[0]["t_ms"] == 40 and lines[0]["from"] == "me" and lines[0]["to"] == "broadcast"
    assert lines[1]["to"] == "NobodyListens"  # logged although no one handles it
    assert from_json(lines[1]["msg"]) == uxtask.TaskInitialized(TaskID=3)
    assert lines[0]["msg"]["LmcpType"] == "afrl.cmasi.KeyValuePair"
