"""The mission-protocol server state machine with a manual clock and captured output."""

from __future__ import annotations

import os

os.environ["MAVLINK20"] = "1"
from pymavlink.dialects.v20 import ardupilotmega as mavlink  # noqa: E402

from sim import items as it  # noqa: E402
from sim.mission_server import MAX_RETRIES, MissionServer  # noqa: E402

GCS = mavlink.MAVLink(None, 255, 190)
OTHER = mavlink.MAVLink(None, 254, 190)


def _decode(msg, src=GCS):
    """Round-trip through the wire so the message carries its source ids."""
    return mavlink.MAVLink(None).decode(bytearray(msg.pack(src)))


class Rig:
    def __init__(self) -> None:
        self.out: list = []
        self.commits: list[tuple[int, int]] = []
        self.server = MissionServer(self.out.append, lambda t, i: self.commits.append((t, len(i))))
        self.now = 0.0

    def feed(self, msg, src=GCS) -> None:
        self.server.handle(_decode(msg, src), self.now)

    def count(self, n, mtype=0, src=GCS):
        self.feed(src.mission_count_encode(1, 1, n, mtype), src)

    def item(self, seq, cmd=16, frame=6, mtype=0, src=GCS):
        self.feed(
            src.mission_item_int_encode(
                1, 1, seq, frame, cmd, 0, 1, 0, 30, 0, 0, 250_000_000, -800_000_000, 10.0, mtype
            ),
            src,
        )

    def last(self):
        return self.out[-1]

    def requested(self):
        m = self.last()
        assert m.get_type() == "MISSION_REQUEST_INT"
        return m.seq


def test_upload_in_order_commits_once_accepted():
    r = Rig()
    r.count(2)
    assert r.requested() == 0
    r.item(0)
    assert r.requested() == 1 and r.commits == []
    r.item(1)
    assert r.last().get_type() == "MISSION_ACK" and r.last().type == 0
    assert r.commits == [(0, 2)]


def test_item_timeouts_re_request_then_cancel_keeping_the_old_list():
    r = Rig()
    r.count(1)
    r.item(0)
    r.count(3)
    r.item(0)
    for _ in range(MAX_RETRIES):
        r.now += 0.24
        r.server.poll(r.now)
        assert r.requested() == 1  # the item timeout (250 ms) has not passed yet
        r.now += 0.02
        r.server.poll(r.now)
        assert r.requested() == 1
    r.now += 0.3
    r.server.poll(r.now)
    assert r.last().get_type() == "MISSION_ACK"
    assert r.last().type == mavlink.MAV_MISSION_OPERATION_CANCELLED
    assert len(r.server.lists[0]) == 1 and r.commits == [(0, 1)]
    assert r.server.stats.uploads_timed_out == 1


def test_first_item_waits_the_default_timeout():
    r = Rig()
    r.count(2)
    sent = len(r.out)
    r.now = 1.0
    r.server.poll(r.now)
    assert len(r.out) == sent  # 1500 ms for the first item, not 250 ms
    r.now = 1.6
    r.server.poll(r.now)
    assert r.requested() == 0 and len(r.out) == sent + 1


def test_lost_final_ack_is_re_sent_when_the_last_item_repeats():
    r = Rig()
    r.count(1)
    r.item(0)
    r.item(0)
    assert r.last().get_type() == "MISSION_ACK" and r.last().type == 0
    assert r.commits == [(0, 1)]


def test_second_gcs_is_denied_during_an_upload():
    r = Rig()
    r.count(2)
    r.count(2, src=OTHER)
    assert r.last().type == mavlink.MAV_MISSION_DENIED and r.last().target_system == 254
    r.item(0)
    assert r.requested() == 1


def test_wrong_command_for_the_type_is_refused():
    r = Rig()
    r.count(1, mtype=it.FENCE)
    r.item(0, cmd=16, mtype=it.FENCE)
    assert r.last().type == mavlink.MAV_MISSION_UNSUPPORTED and r.server.upload is None


def test_clear_all_and_count_zero_clear():
    r = Rig()
    r.count(1)
    r.item(0)
    r.feed(GCS.mission_clear_all_encode(1, 1, it.ALL))
    assert r.last().type == 0 and all(not v for v in r.server.lists.values())
    r.count(0, mtype=it.RALLY)
    assert r.last().type == 0 and r.commits[-1] == (it.RALLY, 0)


def test_download_answers_requests_and_rejects_bad_seq():
    r = Rig()
    r.count(1)
    r.item(0)
    r.feed(GCS.mission_request_list_encode(1, 1, 0))
    assert r.last().get_type() == "MISSION_COUNT" and r.last().count == 1
    r.feed(GCS.mission_request_int_encode(1, 1, 0, 0))
    assert r.last().get_type() == "MISSION_ITEM_INT" and r.last().x == 250_000_000
    r.feed(GCS.mission_request_encode(1, 1, 0, 0))
    assert r.last().get_type() == "MISSION_ITEM" and abs(r.last().x - 25.0) < 1e-6
    r.feed(GCS.mission_request_int_encode(1, 1, 5, 0))
    assert r.last().type == mavlink.MAV_MISSION_INVALID_SEQUENCE


def test_gcs_error_ack_cancels_the_upload():
    r = Rig()
    r.count(3)
    r.feed(GCS.mission_ack_encode(1, 1, mavlink.MAV_MISSION_OPERATION_CANCELLED, 0))
    assert r.server.upload is None and r.commits == []


def test_payload_items_are_accepted_in_missions_only():
    for cmd in (it.DO_GIMBAL_MANAGER_PITCHYAW, it.DO_SET_ROI_LOCATION, it.DO_MOUNT_CONTROL):
        item = it.Item(0, it.FRAME_MISSION, cmd, 0, 1, -60.0, 0, 0, 0, 0, 0, 0.0, it.MISSION)
        assert it.validate(item, it.MISSION) is None
        assert it.validate(item, it.FENCE) == "MAV_MISSION_UNSUPPORTED"
