"""The shape every service shares, as in OpenUxAS: built by name from a cfg ``<Service>``
element, configured from its attributes, subscribed in ``start``, then only reacting to messages
and timers."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Callable
from typing import TYPE_CHECKING, ClassVar, TypeVar

from services.context import ScenarioContext
from services.messages import LmcpObject, ancestry, cmasi

if TYPE_CHECKING:
    from services.bus import Bus, Envelope
    from services.clock import Timer

M = TypeVar("M", bound=LmcpObject)


class ServiceTypes(dict):
    """UxAS type name → service class, filled as modules register; a name not registered yet
    has its module imported on first lookup (services/catalog.py says which)."""

    def _load(self, type_name: object) -> bool:
        from services import catalog

        return isinstance(type_name, str) and catalog.import_for(type_name)

    def __missing__(self, type_name: str) -> type[Service]:
        if self._load(type_name) and dict.__contains__(self, type_name):
            return dict.__getitem__(self, type_name)
        raise KeyError(type_name)

    def __contains__(self, type_name: object) -> bool:
        return dict.__contains__(self, type_name) or (
            self._load(type_name) and dict.__contains__(self, type_name)
        )

    def get(self, type_name: str, default=None):
        return self[type_name] if type_name in self else default


SERVICE_TYPES: ServiceTypes = ServiceTypes()


class ConfigError(ValueError):
    """A cfg ``<Service>`` element that cannot configure its service."""


def register(cls: type[Service]) -> type[Service]:
    """Class decorator: make a service buildable by its UxAS type name from a cfg file."""
    SERVICE_TYPES[cls.TYPE_NAME] = cls
    return cls


class Service:
    """Base class: subclasses set ``TYPE_NAME``, read parameters in ``configure`` and subscribe
    with :meth:`on` in ``start``."""

    TYPE_NAME: ClassVar[str] = "Service"

    def __init__(self, context: ScenarioContext | None = None, name: str | None = None):
        self.context = context or ScenarioContext()
        self.name = name or self.TYPE_NAME
        self.bus: Bus | None = None
        self.config: dict[str, str] = {}
        self.groups: list[str] = []
        self._handlers: dict[type, Callable[[LmcpObject], None]] = {}
        self._timers: list[Timer] = []
        self.envelope: Envelope | None = None  # the message being handled

    # -- life cycle ---------------------------------------------------------------------------
    def configure(self, element: ET.Element | None = None, **attrs: str) -> None:
        """Take the cfg element's attributes (and any keyword overrides) as configuration."""
        self.config = dict(element.attrib if element is not None else {})
        self.config.update(attrs)
        group = self.config.get("MessageGroup")
        if group:
            self.groups.append(group)

    def bind(self, bus: Bus) -> None:
        self.bus = bus
        for group in self.groups:
            bus.join_group(self, group)

    def start(self) -> None:
        """Subscribe here; called once when the service joins the bus."""

    def stop(self) -> None:
        for timer in self._timers:
            timer.cancel()
        self._timers.clear()

    # -- configuration helpers --------------------------------------------------------------
    def param(self, key: str, default: object, kind: type = str) -> object:
        """A typed cfg attribute; a malformed value is a ConfigError naming the attribute."""
        raw = self.config.get(key)
        if raw is None or raw.strip() == "":
            return default
        text = raw.strip()
        try:
            if kind is bool:
                if text.lower() in ("true", "1", "yes"):
                    return True
                if text.lower() in ("false", "0", "no"):
                    return False
                raise ValueError(text)
            if kind is int:
                return int(float(text))
            return kind(text)
        except ValueError:
            raise ConfigError(
                f"{self.TYPE_NAME}: attribute {key}='{raw}' is not a {kind.__name__}"
            ) from None

    # -- messaging ----------------------------------------------------------------------------
    def on(self, msg_type: type[M], handler: Callable[[M], None]) -> None:
        """Handle ``msg_type`` and its descendants with ``handler``."""
        self._handlers[msg_type] = handler
        if self.bus is not None:
            self.bus.subscribe(self, msg_type)

    def join(self, group: str) -> None:
        """Also receive whatever is sent to the group mailbox ``group``."""
        if group not in self.groups:
            self.groups.append(group)
        if self.bus is not None:
            self.bus.join_group(self, group)

    def receive(self, env: Envelope) -> None:
        for cls in ancestry(type(env.msg)):
            handler = self._handlers.get(cls)
            if handler is not None:
                self.envelope = env
                try:
                    handler(env.msg)
                finally:
                    self.envelope = None
                return

    def publish(self, msg: LmcpObject) -> None:
        self.bus.publish(msg, sender=self.name)

    def send(self, msg: LmcpObject, to: str) -> None:
        self.bus.send(msg, to=to, sender=self.name)

    def reply(self, msg: LmcpObject) -> None:
        """Return-to-sender: address the service whose message is being handled."""
        if self.envelope is None:
            raise RuntimeError("reply() outside a message handler")
        self.bus.send(msg, to=self.envelope.sender, sender=self.name)

    def status(self, kind: cmasi.ServiceStatusType, key: str, value: str = "") -> None:
        """Publish a ServiceStatus with one key/value pair."""
        self.publish(
            cmasi.ServiceStatus(StatusType=kind, Info=[cmasi.KeyValuePair(Key=key, Value=value)])
        )

    # -- time -------------------------------------------------------------------------------
    def now_ms(self) -> int:
        return self.bus.clock.now_ms()

    def call_later(self, delay_ms: int, callback: Callable[[], None]) -> Timer:
        return self._keep(self.bus.clock.call_later(delay_ms, self._guarded(callback)))

    def call_at(self, t_ms: int, callback: Callable[[], None]) -> Timer:
        return self._keep(self.bus.clock.call_at(t_ms, self._guarded(callback)))

    def call_every(self, period_ms: int, callback: Callable[[], None]) -> Timer:
        return self._keep(self.bus.clock.call_every(period_ms, self._guarded(callback)))

    def _keep(self, timer: Timer) -> Timer:
        self._timers = [t for t in self._timers if not t.cancelled]
        self._timers.append(timer)
        return timer

    def _guarded(self, callback: Callable[[], None]) -> Callable[[], None]:
        def run() -> None:
            if self.bus is not None:
                self.bus.guarded(self, "timer", callback)

        return run

    def busy(self) -> bool:
        """True while the service has work in flight that later timers will finish."""
        return False
