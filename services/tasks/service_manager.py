"""ServiceManager (§2.3): creates services on CreateNewService and removes them on KillService.

It is the one service that holds the bus on behalf of others, so that the TaskManager stays a
plain message transformer, as in UxAS.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from services.messages import LmcpError, LmcpObject, uxnative
from services.service import SERVICE_TYPES, ConfigError, Service, register

Error = uxnative.cmasi.ServiceStatusType.Error


@register
class ServiceManager(Service):
    """Builds the service a CreateNewService names (by ``Type``) and kills it by ServiceID."""

    TYPE_NAME = "ServiceManager"
    KILL_ALL = -1

    def __init__(self, context=None, name: str | None = None):
        super().__init__(context, name)
        self.created: dict[int, Service] = {}

    def start(self) -> None:
        self.on(uxnative.CreateNewService, self._on_create)
        self.on(uxnative.KillService, self._on_kill)
        self.publish(uxnative.StartupComplete())

    def _on_create(self, msg: uxnative.CreateNewService) -> None:
        text = msg.XmlConfiguration
        if text.lstrip().startswith("&lt;"):
            import html  # an escaped configuration is rare; html costs 3 ms to import

            text = html.unescape(text)
        try:
            element = ET.fromstring(text)
        except ET.ParseError as exc:
            self._fail(msg.ServiceID, f"XmlConfiguration is not XML: {exc}")
            return
        type_name = element.get("Type", "")
        cls = SERVICE_TYPES.get(type_name)
        if cls is None:
            self._fail(msg.ServiceID, f"no service of type '{type_name}'")
            return
        if msg.ServiceID in self.created:
            self._remove(msg.ServiceID)
        service = cls(self.context)
        try:
            service.configure(element)
        except (ConfigError, LmcpError, ValueError) as exc:
            self._fail(msg.ServiceID, str(exc))
            return
        seed = getattr(service, "seed", None)
        if seed is not None:
            seed(self._bundle(msg))
        self.created[msg.ServiceID] = service
        self.bus.add(service)

    @staticmethod
    def _bundle(msg: uxnative.CreateNewService) -> list[LmcpObject]:
        """Bundled objects in the order the original appends them to the configuration."""
        return [
            *msg.EntityConfigurations,
            *msg.EntityStates,
            *msg.MissionCommands,
            *msg.Areas,
            *msg.Lines,
            *msg.Points,
            *msg.KeepInZones,
            *msg.KeepOutZones,
            *msg.OperatingRegions,
        ]

    def _on_kill(self, msg: uxnative.KillService) -> None:
        if msg.ServiceID == self.KILL_ALL:
            for sid in sorted(self.created):
                self._remove(sid)
        elif msg.ServiceID in self.created:
            self._remove(msg.ServiceID)

    def _remove(self, service_id: int) -> None:
        self.bus.remove(self.created.pop(service_id))

    def _fail(self, service_id: int, why: str) -> None:
        self.status(Error, "ServiceManager", f"service {service_id} not created: {why}")
