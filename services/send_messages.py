"""SendMessagesService: puts the scenario's messages on the bus at their send times."""

from __future__ import annotations

from services.context import ScenarioContext
from services.scenario import ScheduledMessage
from services.service import Service, register


@register
class SendMessagesService(Service):
    """Broadcasts each scheduled message at ``SendTime_ms`` (then every ``SendPeriod_ms``)."""

    TYPE_NAME = "SendMessagesService"

    def __init__(
        self, context: ScenarioContext | None = None, messages=(), name: str | None = None
    ):
        super().__init__(context, name)
        self.messages: list[ScheduledMessage] = list(messages)
        self.sent = 0

    def start(self) -> None:
        for m in self.messages:
            for k in range(m.times):
                self.call_at(m.t_ms + k * m.period_ms, lambda msg=m.msg: self._send(msg))

    def _send(self, msg) -> None:
        self.sent += 1
        self.publish(msg)
