"""The in-process LMCP bus: publish/subscribe by type, group mailboxes, return-to-sender.

Delivery is one global FIFO queue, drained in order; each message goes to its recipients in the
order they joined the bus, so a run depends only on its inputs. Every message put on the bus can be
written to the ▶ bus log as one JSON line, whether or not anyone handles it.
"""

from __future__ import annotations

import json
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, TextIO

from services.clock import Clock
from services.messages import LmcpObject, ancestry, cmasi, to_json

if TYPE_CHECKING:
    from services.service import Service

BROADCAST = "broadcast"


@dataclass(frozen=True, slots=True)
class Envelope:
    """A message on the bus with its sender and address (``broadcast``, a group or a service)."""

    t_ms: int
    sender: str
    to: str
    msg: LmcpObject


@dataclass(frozen=True, slots=True)
class ServiceFault:
    """An exception a service raised while handling a message or a timer."""

    service: str
    what: str
    error: str
    trace: str


class Bus:
    """Message queue, subscriptions and groups shared by every service of one scenario."""

    def __init__(self, clock: Clock | None = None, log: TextIO | None = None):
        self.clock = clock or Clock()
        self.log = log
        self.services: dict[str, Service] = {}
        self.faults: list[ServiceFault] = []
        self._queue: deque[Envelope] = deque()
        self._subs: dict[type, list[Service]] = {}
        self._groups: dict[str, list[Service]] = {}
        self._route_cache: dict[type, list[Service]] = {}
        self._order: dict[str, int] = {}
        self._next_order = 0
        self.delivered = 0
        self.observers: list[Callable[[Envelope], None]] = []

    # -- membership -------------------------------------------------------------------------
    def add(self, service: Service) -> Service:
        """Attach a service under a unique name and start it (it subscribes in ``start``)."""
        base = service.name
        name, n = base, 1
        while name in self.services:
            n += 1
            name = f"{base}#{n}"
        service.name = name
        self.services[name] = service
        self._order[name] = self._next_order
        self._next_order += 1
        service.bind(self)
        self._guard(service, "start", service.start)
        return service

    def remove(self, service: Service) -> None:
        """Detach a service: it receives nothing more, and its timers are cancelled."""
        if self.services.get(service.name) is not service:
            return
        self._guard(service, "stop", service.stop)
        del self.services[service.name]
        for subs in self._subs.values():
            if service in subs:
                subs.remove(service)
        for members in self._groups.values():
            if service in members:
                members.remove(service)
        self._route_cache.clear()

    def subscribe(self, service: Service, msg_type: type[LmcpObject]) -> None:
        subs = self._subs.setdefault(msg_type, [])
        if service not in subs:
            subs.append(service)
            self._route_cache.clear()

    def join_group(self, service: Service, group: str) -> None:
        members = self._groups.setdefault(group, [])
        if service not in members:
            members.append(service)

    # -- sending ----------------------------------------------------------------------------
    def publish(self, msg: LmcpObject, sender: str = "bus") -> None:
        """Broadcast to every subscriber of the message's type or of one of its base types."""
        self._put(Envelope(self.clock.now_ms(), sender, BROADCAST, msg))

    def send(self, msg: LmcpObject, to: str, sender: str = "bus") -> None:
        """Address a group mailbox or one service by name."""
        self._put(Envelope(self.clock.now_ms(), sender, to, msg))

    def _put(self, env: Envelope) -> None:
        self._queue.append(env)
        if self.log is not None:
            line = {"t_ms": env.t_ms, "from": env.sender, "to": env.to, "msg": to_json(env.msg)}
            self.log.write(json.dumps(line, separators=(",", ":")) + "\n")
        for observe in self.observers:
            observe(env)

    # -- delivery ---------------------------------------------------------------------------
    def recipients(self, env: Envelope) -> list[Service]:
        if env.to == BROADCAST:
            found = self._subscribers(type(env.msg))
        elif env.to in self._groups:
            found = list(self._groups[env.to])
        elif env.to in self.services:
            found = [self.services[env.to]]
        else:
            found = []
        return [s for s in found if s.name != env.sender]

    def _subscribers(self, msg_type: type) -> list[Service]:
        cached = self._route_cache.get(msg_type)
        if cached is None:
            seen: dict[str, Service] = {}
            for cls in ancestry(msg_type):
                for s in self._subs.get(cls, ()):
                    seen.setdefault(s.name, s)
            cached = sorted(seen.values(), key=lambda s: self._order[s.name])
            self._route_cache[msg_type] = cached
        return cached

    def pending(self) -> int:
        return len(self._queue)

    def step(self) -> bool:
        """Deliver the oldest queued message; False if the queue is empty."""
        if not self._queue:
            return False
        env = self._queue.popleft()
        what = type(env.msg).__name__
        for service in self.recipients(env):
            self.delivered += 1
            try:  # _guard inlined: a plan delivers thousands of messages
                service.receive(env)
            except Exception as exc:  # a faulty service must not take the bus down
                self._fault(service, what, exc)
        return True

    def run_until_idle(self, max_messages: int | None = None) -> int:
        """Deliver until the queue is empty (or ``max_messages``); returns how many were taken."""
        n = 0
        while (max_messages is None or n < max_messages) and self.step():
            n += 1
        return n

    def run_until(self, t_ms: int) -> None:
        """Drain the queue, then fire timers in time order up to ``t_ms``, draining after each."""
        self.run_until_idle()
        while (due := self.clock.next_due()) is not None and due <= t_ms:
            self.clock.fire_next()
            self.run_until_idle()
        self.clock.set_now(t_ms)

    def run_while(self, busy: Callable[[], bool], limit_ms: int) -> bool:
        """Fire timers while ``busy()`` holds and time stays within ``limit_ms``; True if done."""
        self.run_until_idle()
        while busy():
            due = self.clock.next_due()
            if due is None or due > limit_ms:
                return False
            self.clock.fire_next()
            self.run_until_idle()
        return True

    # -- faults -----------------------------------------------------------------------------
    def _guard(self, service: Service, what: str, call: Callable[[], object]) -> None:
        """Run service code; an exception becomes a ServiceStatus error instead of escaping."""
        try:
            call()
        except Exception as exc:  # a faulty service must not take the bus down
            self._fault(service, what, exc)

    def _fault(self, service: Service, what: str, exc: Exception) -> None:
        """Record a service's exception (inside its except block) and publish the error."""
        error = f"{type(exc).__name__}: {exc}"
        import traceback  # only for a fault: its import (linecache, tokenize) costs 2 ms

        self.faults.append(ServiceFault(service.name, what, error, traceback.format_exc()))
        status = cmasi.ServiceStatus(
            StatusType=cmasi.ServiceStatusType.Error,
            Info=[cmasi.KeyValuePair(Key=f"{service.name} failed on {what}", Value=error)],
        )
        self.publish(status, sender=service.name)

    def guarded(self, service: Service, what: str, call: Callable[[], object]) -> None:
        """Public form of the fault guard, for timers and other callbacks of a service."""
        self._guard(service, what, call)
