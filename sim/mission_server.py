"""The vehicle half of the MAVLink mission protocol, for mission, fence and rally lists: upload
with re-requests, timeouts and retries (1500 ms default, 250 ms per item, 5 retries, as the spec
recommends), download, clear and set-current. A new list replaces the old one only once it is
complete and accepted; any failure leaves the old list in place."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from sim import items as it
from sim.link import mavlink

ITEM_TIMEOUT_S = 0.25
DEFAULT_TIMEOUT_S = 1.5
MAX_RETRIES = 5
MAX_ITEMS = {it.MISSION: 2000, it.FENCE: 500, it.RALLY: 50}

RESULT = {
    name: getattr(mavlink, name)
    for name in (
        "MAV_MISSION_ACCEPTED",
        "MAV_MISSION_ERROR",
        "MAV_MISSION_UNSUPPORTED_FRAME",
        "MAV_MISSION_UNSUPPORTED",
        "MAV_MISSION_NO_SPACE",
        "MAV_MISSION_INVALID",
        "MAV_MISSION_INVALID_PARAM1",
        "MAV_MISSION_INVALID_PARAM5_X",
        "MAV_MISSION_INVALID_PARAM7",
        "MAV_MISSION_INVALID_SEQUENCE",
        "MAV_MISSION_DENIED",
        "MAV_MISSION_OPERATION_CANCELLED",
    )
}


@dataclass
class _Upload:
    mission_type: int
    count: int
    partner: tuple[int, int]  # GCS sysid, compid
    items: list[it.Item] = field(default_factory=list)
    deadline: float = 0.0
    retries: int = 0


@dataclass
class MissionStats:
    """What happened, for tests and logs."""

    uploads_accepted: int = 0
    uploads_failed: int = 0
    uploads_timed_out: int = 0
    rerequests: int = 0
    duplicates: int = 0
    out_of_order: int = 0


class MissionServer:
    """Stores the lists and runs transfers. send() emits a message; commit(type, items) is told
    about each accepted list; validate_list(type, items) may veto a complete list (result name);
    store(type, items) turns an accepted (or cleared) list into the one kept, downloaded and
    committed (ArduPilot: home replaces item 0, which is still checked like any item first, as
    AP_Mission converts every uploaded item before storing it)."""

    def __init__(
        self,
        send: Callable[[mavlink.MAVLink_message], None],
        commit: Callable[[int, list[it.Item]], None],
        validate_list: Callable[[int, list[it.Item]], str | None] | None = None,
        store: Callable[[int, list[it.Item]], list[it.Item]] | None = None,
    ) -> None:
        self._send = send
        self._commit = commit
        self._validate_list = validate_list or (lambda t, i: None)
        self._store = store or (lambda t, i: list(i))
        self.lists: dict[int, list[it.Item]] = {it.MISSION: [], it.FENCE: [], it.RALLY: []}
        self.upload: _Upload | None = None
        self._last_accepted: tuple[int, int, tuple[int, int]] | None = None
        self.stats = MissionStats()
        self._m = mavlink.MAVLink(None)

    # ---- incoming messages ------------------------------------------------------------------
    def handle(self, msg, now: float) -> bool:
        """Process one mission-protocol message; False if it is not one."""
        kind = msg.get_type()
        handler = {
            "MISSION_COUNT": self._on_count,
            "MISSION_ITEM_INT": self._on_item,
            "MISSION_ITEM": self._on_item,
            "MISSION_REQUEST_LIST": self._on_request_list,
            "MISSION_REQUEST_INT": self._on_request,
            "MISSION_REQUEST": self._on_request,
            "MISSION_CLEAR_ALL": self._on_clear,
            "MISSION_ACK": self._on_ack,
        }.get(kind)
        if handler is None:
            return False
        handler(msg, now)
        return True

    def _ack(self, partner: tuple[int, int], mission_type: int, result: str) -> None:
        self._send(self._m.mission_ack_encode(partner[0], partner[1], RESULT[result], mission_type))

    def _request(self, up: _Upload, now: float) -> None:
        seq = len(up.items)
        self._send(self._m.mission_request_int_encode(*up.partner, seq, up.mission_type))
        up.deadline = now + (DEFAULT_TIMEOUT_S if seq == 0 else ITEM_TIMEOUT_S)

    def _on_count(self, msg, now: float) -> None:
        mtype, partner = (
            int(getattr(msg, "mission_type", 0)),
            (msg.get_srcSystem(), msg.get_srcComponent()),
        )
        if mtype not in self.lists:
            self._ack(partner, mtype, "MAV_MISSION_UNSUPPORTED")
            return
        if self.upload is not None and self.upload.partner != partner:
            self._ack(partner, mtype, "MAV_MISSION_DENIED")  # someone else is uploading
            return
        # A MISSION_COUNT during an upload from the same partner restarts the upload.
        self.upload = None
        if msg.count == 0:
            self._accept(mtype, [], partner)
            return
        if msg.count > MAX_ITEMS[mtype]:
            self._ack(partner, mtype, "MAV_MISSION_NO_SPACE")
            return
        self.upload = _Upload(mtype, int(msg.count), partner)
        self._request(self.upload, now)

    def _on_item(self, msg, now: float) -> None:
        up = self.upload
        mtype = int(getattr(msg, "mission_type", 0))
        partner = (msg.get_srcSystem(), msg.get_srcComponent())
        if up is None or up.partner != partner or up.mission_type != mtype:
            last = self._last_accepted
            if last is not None and last == (mtype, msg.seq + 1, partner):
                self._ack(partner, mtype, "MAV_MISSION_ACCEPTED")  # our final ACK was lost
            return
        expected = len(up.items)
        if msg.seq < expected:
            # A duplicate (an answer to a re-request that crossed the item): ignored, as PX4
            # and mavros do. Re-requesting here would echo: the GCS answers that request too,
            # its duplicate draws another request, and every later item goes twice, until a
            # GCS that counts resends (MAVSDK) gives up the upload.
            self.stats.duplicates += 1
            return
        if msg.seq > expected:
            self.stats.out_of_order += 1
            self.stats.rerequests += 1
            self._request(up, now)  # items were lost: re-request the one we need
            return
        item = it.Item.from_msg(msg, msg.get_type() == "MISSION_ITEM_INT")
        problem = it.validate(item, mtype)
        if problem is not None:
            self._fail(problem)
            return
        up.items.append(item)
        up.retries = 0
        if len(up.items) < up.count:
            self._request(up, now)
            return
        problem = self._validate_list(mtype, up.items)
        if problem is not None:
            self._fail(problem)
            return
        self.upload = None
        self._accept(mtype, up.items, partner)

    def _accept(self, mtype: int, items: list[it.Item], partner: tuple[int, int]) -> None:
        self._last_accepted = (mtype, len(items), partner)
        items = self._store(mtype, items)
        self.lists[mtype] = list(items)
        self.stats.uploads_accepted += 1
        self._commit(mtype, list(items))
        self._ack(partner, mtype, "MAV_MISSION_ACCEPTED")

    def _fail(self, result: str) -> None:
        up, self.upload = self.upload, None
        self.stats.uploads_failed += 1
        if up is not None:
            self._ack(up.partner, up.mission_type, result)

    def _on_ack(self, msg, now: float) -> None:
        # A GCS cancelling our upload request sends an error ACK; the old list stays.
        up = self.upload
        partner = (msg.get_srcSystem(), msg.get_srcComponent())
        if up is not None and up.partner == partner and msg.type != RESULT["MAV_MISSION_ACCEPTED"]:
            self.upload = None
            self.stats.uploads_failed += 1

    def _on_request_list(self, msg, now: float) -> None:
        mtype = int(getattr(msg, "mission_type", 0))
        src = (msg.get_srcSystem(), msg.get_srcComponent())
        if mtype not in self.lists:
            self._ack(src, mtype, "MAV_MISSION_UNSUPPORTED")
            return
        self._send(self._m.mission_count_encode(*src, len(self.lists[mtype]), mtype))

    def _on_request(self, msg, now: float) -> None:
        mtype = int(getattr(msg, "mission_type", 0))
        src = (msg.get_srcSystem(), msg.get_srcComponent())
        items = self.lists.get(mtype)
        if items is None or not 0 <= msg.seq < len(items):
            self._ack(src, mtype, "MAV_MISSION_INVALID_SEQUENCE")
            return
        i = items[msg.seq]
        # MISSION_ITEM_INT carries degE7 integers; the legacy MISSION_ITEM, degrees
        is_int = msg.get_type() == "MISSION_REQUEST_INT"
        encode = self._m.mission_item_int_encode if is_int else self._m.mission_item_encode
        x, y = (i.x, i.y) if is_int else (i.x * 1e-7, i.y * 1e-7)
        out = encode(
            *src, i.seq, i.frame, i.command, i.current, i.autocontinue,
            i.param1, i.param2, i.param3, i.param4, x, y, i.z, mtype,
        )  # fmt: skip
        self._send(out)

    def _on_clear(self, msg, now: float) -> None:
        mtype = int(getattr(msg, "mission_type", 0))
        src = (msg.get_srcSystem(), msg.get_srcComponent())
        types = list(self.lists) if mtype == it.ALL else [mtype]
        if any(t not in self.lists for t in types):
            self._ack(src, mtype, "MAV_MISSION_UNSUPPORTED")
            return
        for t in types:
            self.lists[t] = self._store(t, [])
            self._commit(t, list(self.lists[t]))
        self._ack(src, mtype, "MAV_MISSION_ACCEPTED")

    # ---- timers -----------------------------------------------------------------------------
    def poll(self, now: float) -> None:
        """Re-request on timeout; give up after MAX_RETRIES, keeping the old list."""
        up = self.upload
        if up is None or now < up.deadline:
            return
        if up.retries >= MAX_RETRIES:
            self.stats.uploads_timed_out += 1
            self._fail("MAV_MISSION_OPERATION_CANCELLED")
            return
        up.retries += 1
        self.stats.rerequests += 1
        self._request(up, now)
