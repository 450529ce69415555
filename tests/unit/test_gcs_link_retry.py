"""VehicleLink._retry: which mavsdk failures start a transfer over and which end it at once."""

from __future__ import annotations

import asyncio
from types import SimpleNamespace

import pytest

from gcs.vehicle_link import LinkError, LinkInterrupted, VehicleLink


class _Failure(Exception):
    def __init__(self, name: str):
        super().__init__(name)
        self.result = SimpleNamespace(name=name)  # as mavsdk's MissionRawError carries it


def _link() -> VehicleLink:
    link = VehicleLink.__new__(VehicleLink)  # no mavsdk system: only the retry logic
    link.sysid, link.entity_id, link.retries, link._in_flight = 2, 2, 0, {}
    return link


def _upload(failures: list[str]):
    """A fake upload that fails with each of ``failures`` in turn, then succeeds."""
    calls = []

    async def upload():
        calls.append(len(calls))
        if len(calls) <= len(failures):
            raise _Failure(failures[len(calls) - 1])
        return "uploaded"

    return upload, calls


@pytest.mark.parametrize("failure", ["PROTOCOL_ERROR", "TIMEOUT", "BUSY", "TRANSFER_CANCELLED"])
def test_a_transient_failure_starts_the_transfer_over(failure: str) -> None:
    link = _link()
    upload, calls = _upload([failure, failure])
    assert asyncio.run(link._retry("upload", upload, 1.0)) == "uploaded"
    assert len(calls) == 3 and link.retries == 2


@pytest.mark.parametrize("refusal", ["DENIED", "UNSUPPORTED", "INVALID_ARGUMENT"])
def test_a_refusal_ends_the_transfer_at_once(refusal: str) -> None:
    link = _link()
    upload, calls = _upload([refusal])
    with pytest.raises(LinkError, match=f"upload refused: {refusal}"):
        asyncio.run(link._retry("upload", upload, 1.0))
    assert len(calls) == 1 and link.retries == 0


def test_a_transient_failure_every_time_ends_after_the_attempts() -> None:
    link = _link()
    upload, calls = _upload(["PROTOCOL_ERROR"] * 10)
    with pytest.raises(LinkError, match="PROTOCOL_ERROR"):
        asyncio.run(link._retry("upload", upload, 1.0, attempts=3))
    assert len(calls) == 3


def test_no_retry_once_the_first_attempt_is_seen_to_have_worked() -> None:
    """A start whose answer went missing but whose effect the HEARTBEAT shows is not sent
    again: a second one could reach a vehicle that restarted since, and be refused."""
    link = _link()
    start, calls = _upload(["TIMEOUT", "TIMEOUT"])
    assert asyncio.run(link._retry("start mission", start, 1.0, done=lambda: True)) is None
    assert len(calls) == 1


def _fly_that_fails(link: VehicleLink, outage: bool):
    async def fly(mission, fence, timeout_s, respect_autopilot):
        if outage:
            link.outages += 1  # gcs.link.Fleet found the vehicle silent meanwhile
        raise LinkError(f"{link.name}: start mission refused: DENIED")

    return fly


@pytest.mark.parametrize("outage", [False, True])
def test_a_failure_across_an_outage_is_an_interruption(outage: bool) -> None:
    link = _link()
    link.outages = 0
    link._fly = _fly_that_fails(link, outage)
    mission = SimpleNamespace(items=[object()], command_id=7)
    with pytest.raises(LinkError) as raised:
        asyncio.run(link.fly(mission))
    assert isinstance(raised.value, LinkInterrupted) is outage
    if outage:
        assert "fell silent during mission 7's upload" in str(raised.value)
