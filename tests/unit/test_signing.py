"""MAVLink 2 signing (vehicles.signing) between two pymavlink endpoints, no network: the key file,
signed round trips, and every way a packet is turned away — unsigned, wrong key, altered,
replayed, stale — plus the forged-timestamp lock-out pymavlink's own check would allow."""

from __future__ import annotations

import hashlib
import os

import pytest

os.environ["MAVLINK20"] = "1"
from pymavlink.dialects.v20 import ardupilotmega as mavlink  # noqa: E402

from vehicles.signing import (  # noqa: E402
    NEW_STREAM_WINDOW,
    TICKS_PER_S,
    MessageSigner,
    SigningKeyError,
    key_from_text,
    read_key,
    timestamp_now,
)

KEY = key_from_text("correct horse battery staple")
OTHER = key_from_text("another key")
NOW = 1_800_000_000.0  # a fixed wall clock (2027)


class Clock:
    def __init__(self, t: float = NOW) -> None:
        self.t = t

    def __call__(self) -> float:
        return self.t


def endpoint(key: bytes | None, sysid: int = 1, compid: int = 1, clock=None, link_id: int = 0):
    """A pymavlink MAVLink with (or without) a signer on a given clock."""
    mav = mavlink.MAVLink(None, sysid, compid)
    mav.robust_parsing = True
    signer = None
    if key is not None:
        signer = MessageSigner(key, link_id, clock or Clock())
        signer.install(mav)
    return mav, signer


def packet(mav, signer, msg=None) -> bytes:
    if signer is not None:
        signer.advance(mav)
    msg = msg or mav.heartbeat_encode(6, 8, 0, 0, 0)
    data = msg.pack(mav)
    mav.seq = (mav.seq + 1) % 256
    return data


def received(mav, data: bytes) -> list:
    return [m for m in mav.parse_buffer(data) or [] if m.get_type() != "BAD_DATA"]


def test_key_file_hex_or_passphrase(tmp_path):
    hexkey = tmp_path / "hex.key"
    hexkey.write_text("ab" * 32 + "\n")
    assert read_key(hexkey) == bytes([0xAB] * 32)
    phrase = tmp_path / "phrase.key"
    phrase.write_text("correct horse battery staple\n")
    # the passphrase rule of MAVProxy's `signing setup` and QGroundControl: SHA-256 of the text
    assert read_key(phrase) == hashlib.sha256(b"correct horse battery staple").digest() == KEY


@pytest.mark.parametrize(
    ("content", "problem"),
    [(None, "No such file"), (b"", "empty"), (b" \n\t", "empty"), (b"\xff\xfe\x00", "not text")],
)
def test_bad_key_files_name_the_file_and_the_problem(tmp_path, content, problem):
    path = tmp_path / "signing.key"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(SigningKeyError) as err:
        read_key(path)
    assert str(path) in str(err.value) and problem in str(err.value)


def test_a_signer_needs_a_32_byte_key():
    with pytest.raises(SigningKeyError):
        MessageSigner(b"short")


def test_signed_packets_with_the_right_key_are_accepted_and_marked_signed():
    tx, tx_signer = endpoint(KEY)
    rx, rx_signer = endpoint(KEY, sysid=245)
    msgs = received(rx, packet(tx, tx_signer))
    assert [m.get_type() for m in msgs] == ["HEARTBEAT"] and msgs[0].get_signed()
    assert rx_signer.stats.good == 1 and rx_signer.stats.rejected == 0


def test_unsigned_packets_are_rejected_but_radio_status():
    tx, _ = endpoint(None)
    rx, signer = endpoint(KEY)
    assert received(rx, packet(tx, None)) == []
    radio = tx.radio_status_encode(200, 190, 50, 10, 5, 0, 0)
    assert [m.get_type() for m in received(rx, packet(tx, None, radio))] == ["RADIO_STATUS"]
    assert (signer.stats.unsigned, signer.stats.unsigned_allowed) == (1, 1)
    assert signer.last_rejection == "unsigned"


def test_a_wrong_key_is_rejected_even_for_radio_status():
    tx, tx_signer = endpoint(OTHER)
    rx, signer = endpoint(KEY)
    assert received(rx, packet(tx, tx_signer)) == []
    radio = tx.radio_status_encode(200, 190, 50, 10, 5, 0, 0)
    assert received(rx, packet(tx, tx_signer, radio)) == []
    assert signer.stats.bad_signature == 2 and signer.stats.unsigned_allowed == 0
    assert signer.last_rejection == "wrong key"


def test_an_altered_signature_is_rejected():
    tx, tx_signer = endpoint(KEY)
    rx, signer = endpoint(KEY)
    data = bytearray(packet(tx, tx_signer))
    data[-1] ^= 0x01
    assert received(rx, bytes(data)) == []
    assert signer.stats.bad_signature == 1


def test_a_replayed_packet_is_rejected_and_newer_ones_still_pass():
    tx, tx_signer = endpoint(KEY)
    rx, signer = endpoint(KEY)
    first = packet(tx, tx_signer)
    assert len(received(rx, first)) == 1
    assert received(rx, first) == []  # the very same bytes again
    assert signer.stats.replayed == 1 and signer.last_rejection == "replayed"
    assert len(received(rx, packet(tx, tx_signer))) == 1


def test_an_older_packet_of_a_known_stream_is_a_replay():
    tx, tx_signer = endpoint(KEY)
    rx, signer = endpoint(KEY)
    older, newer = packet(tx, tx_signer), packet(tx, tx_signer)
    assert len(received(rx, newer)) == 1
    assert received(rx, older) == []
    assert signer.stats.replayed == 1


def test_a_new_stream_more_than_a_minute_in_the_past_is_stale():
    rx, signer = endpoint(KEY)
    late, late_signer = endpoint(KEY, sysid=7, clock=Clock(NOW - 61))
    assert received(rx, packet(late, late_signer)) == []
    assert signer.stats.stale == 1 and signer.last_rejection == "stale"
    recent, recent_signer = endpoint(KEY, sysid=8, clock=Clock(NOW - 30))
    assert len(received(rx, packet(recent, recent_signer))) == 1


def test_streams_are_told_apart_by_link_system_and_component():
    rx, signer = endpoint(KEY)
    a, a_signer = endpoint(KEY, sysid=1, compid=1)
    b, b_signer = endpoint(KEY, sysid=1, compid=1, link_id=1, clock=Clock(NOW - 10))
    assert len(received(rx, packet(a, a_signer))) == 1
    # an older timestamp on another link of the same component is a stream of its own
    assert len(received(rx, packet(b, b_signer))) == 1
    assert len(signer.streams) == 2


def test_a_forged_future_timestamp_does_not_lock_out_the_real_sender():
    rx, signer = endpoint(KEY)
    real, real_signer = endpoint(KEY)
    forger, forger_signer = endpoint(OTHER, clock=Clock(NOW + 10 * 365 * 86400))
    assert received(rx, packet(forger, forger_signer)) == []
    assert len(received(rx, packet(real, real_signer))) == 1
    assert signer.stats.good == 1 and signer.stats.bad_signature == 1


def test_outgoing_timestamps_follow_the_wall_clock_and_always_increase():
    clock = Clock()
    tx, signer = endpoint(KEY, clock=clock)
    stamps = []
    for step in (0.0, 0.0, 5.0, 0.0):
        clock.t += step
        data = packet(tx, signer)
        stamps.append(int.from_bytes(data[-12:-6], "little"))
    assert stamps[0] >= timestamp_now(NOW) and stamps[1] == stamps[0] + 1
    assert stamps[2] >= timestamp_now(NOW + 5.0) and stamps[3] == stamps[2] + 1
    # a restarted sender starts from the wall clock, past anything it sent before
    again, again_signer = endpoint(KEY, clock=Clock(NOW + 6.0))
    assert int.from_bytes(packet(again, again_signer)[-12:-6], "little") > stamps[-1]
    assert TICKS_PER_S * 60 == NEW_STREAM_WINDOW
