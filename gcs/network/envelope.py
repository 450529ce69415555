"""OpenUxAS's "addressed attributed message": the string every bridge and hub carries.

    address $ contentType | descriptor | sourceGroup | sourceEntityId | sourceServiceId $ payload

Parsing follows OpenUxAS's own rules (spec §2.2) so that we accept exactly what it accepts and
never look inside the LMCP payload, which may hold any byte, ``$`` and ``|`` included.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from services.messages.lmcp_binary import from_binary, to_binary
from services.messages.model import LmcpObject

MIN_LENGTH = 11  # OpenUxAS rejects anything shorter (its own check; the real minimum is 12)
MIN_ATTRIBUTES = 8  # "c|d||1|2"
ID_MAX = 2**63 - 1  # entity and service ids are int64 in OpenUxAS


class EnvelopeError(ValueError):
    """Bad envelope: the message names the envelope (its first bytes) and the problem."""


def _preview(data: bytes) -> str:
    head = bytes(data[:40])
    return repr(head) + ("..." if len(data) > 40 else "")


def _decimal_id(text: str, what: str, data: bytes) -> int:
    if not text:
        raise EnvelopeError(f"envelope {_preview(data)}: {what} is empty")
    if not all("0" <= c <= "9" for c in text):
        raise EnvelopeError(f"envelope {_preview(data)}: {what} {text!r} is not decimal")
    if len(text) > 19 or int(text) > ID_MAX:
        raise EnvelopeError(f"envelope {_preview(data)}: {what} {text!r} is beyond int64")
    return int(text)


def _ascii(raw: bytes, what: str, data: bytes) -> str:
    try:
        return raw.decode("ascii")
    except UnicodeDecodeError:
        raise EnvelopeError(f"envelope {_preview(data)}: {what} is not ASCII") from None


@dataclass(frozen=True, slots=True)
class WireMessage:
    """One envelope: where it goes, who sent it, and the LMCP message it carries (still binary,
    so a bridge can route and forward it without decoding)."""

    address: str
    descriptor: str
    group: str
    entity_id: int
    service_id: int
    payload: bytes
    content_type: str = "lmcp"

    def encode(self) -> bytes:
        """The envelope bytes; refuses anything OpenUxAS's parser would split differently."""
        where = f"envelope to {self.address!r} ({self.descriptor!r})"
        if not self.address:
            raise EnvelopeError(f"{where}: address is empty")
        if "$" in self.address:
            raise EnvelopeError(f"{where}: address contains '$'")
        for what, value in (("content type", self.content_type), ("descriptor", self.descriptor)):
            if not value:
                raise EnvelopeError(f"{where}: {what} is empty")
        for what, value in (
            ("content type", self.content_type),
            ("descriptor", self.descriptor),
            ("group", self.group),
        ):
            if "|" in value or "$" in value:
                raise EnvelopeError(f"{where}: {what} {value!r} contains '|' or '$'")
        for what, number in (("entity id", self.entity_id), ("service id", self.service_id)):
            if isinstance(number, bool) or not isinstance(number, int):
                raise EnvelopeError(f"{where}: {what} {number!r} is not an integer")
            if not 0 <= number <= ID_MAX:
                raise EnvelopeError(f"{where}: {what} {number} is outside 0..2^63-1")
        if not self.payload:
            raise EnvelopeError(f"{where}: payload is empty")
        head = (
            f"{self.address}${self.content_type}|{self.descriptor}|{self.group}"
            f"|{self.entity_id}|{self.service_id}$"
        )
        try:
            return head.encode("ascii") + bytes(self.payload)
        except UnicodeEncodeError:
            raise EnvelopeError(f"{where}: address or attributes are not ASCII") from None

    @classmethod
    def decode(cls, data: bytes | bytearray | memoryview) -> WireMessage:
        """Parse one envelope by OpenUxAS's rules: the first ``$`` ends the address, the next
        ends the attributes, and everything after is the payload, never scanned."""
        data = bytes(data)
        n = len(data)
        if n < MIN_LENGTH:
            raise EnvelopeError(f"envelope {_preview(data)}: {n} bytes, shorter than {MIN_LENGTH}")
        # The address's '$' must sit at index <= n-11, so search no further than that.
        first = data.find(b"$", 0, n - MIN_LENGTH + 1)
        if first < 0:
            raise EnvelopeError(
                f"envelope {_preview(data)}: no '$' ends the address "
                f"at or before byte {n - MIN_LENGTH}"
            )
        if first == 0:
            raise EnvelopeError(f"envelope {_preview(data)}: address is empty")
        second = data.find(b"$", first + 1)
        if second < 0:
            raise EnvelopeError(f"envelope {_preview(data)}: no '$' ends the attributes")
        if second == n - 1:
            raise EnvelopeError(f"envelope {_preview(data)}: payload is empty")
        address = _ascii(data[:first], "address", data)
        attributes = _ascii(data[first + 1 : second], "attributes", data)
        if len(attributes) < MIN_ATTRIBUTES:
            raise EnvelopeError(
                f"envelope {_preview(data)}: attributes {attributes!r} shorter than "
                f"{MIN_ATTRIBUTES} characters"
            )
        fields = attributes.split("|")
        if len(fields) != 5:
            raise EnvelopeError(
                f"envelope {_preview(data)}: attributes {attributes!r} have {len(fields)} "
                "'|' fields, not 5"
            )
        content_type, descriptor, group, entity, service = fields
        if not content_type:
            raise EnvelopeError(f"envelope {_preview(data)}: content type is empty")
        if not descriptor:
            raise EnvelopeError(f"envelope {_preview(data)}: descriptor is empty")
        return cls(
            address=address,
            descriptor=descriptor,
            group=group,
            entity_id=_decimal_id(entity, "entity id", data),
            service_id=_decimal_id(service, "service id", data),
            payload=data[second + 1 :],
            content_type=content_type,
        )

    def object(self) -> LmcpObject:
        """The carried LMCP object; raises LmcpBinaryError for a bad payload."""
        return from_binary(self.payload, name=self.descriptor)

    def restamped(self, group: str, entity_id: int, service_id: int) -> WireMessage:
        """The same message as if sent by (group, entity, service): what a bridge with
        ConsiderSelfGenerated does to what it imports."""
        return dataclasses.replace(self, group=group, entity_id=entity_id, service_id=service_id)


def wrap(
    obj: LmcpObject,
    *,
    address: str | None = None,
    group: str = "",
    entity_id: int = 0,
    service_id: int = 0,
) -> WireMessage:
    """Envelope an LMCP object; the address defaults to its type name (a broadcast)."""
    name = obj.LMCP_FULL_NAME
    return WireMessage(
        address=name if address is None else address,
        descriptor=name,
        group=group,
        entity_id=entity_id,
        service_id=service_id,
        payload=to_binary(obj),
    )
