"""LMCP on the wire: the envelope (spec §2) and the sentinel-framed stream (spec §3), checked
against the spec's byte vectors (§7) and its negative tests, then fuzzed."""

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from gcs.network.envelope import EnvelopeError, WireMessage, wrap
from gcs.network.sentinel import (
    FRAME_END,
    PAYLOAD_END,
    SIZE_END,
    START,
    SentinelReader,
    frame,
)
from services.messages import LmcpError, cmasi, uxnative

V8 = bytes.fromhex(
    "2b3d2b3d2b3d2b3d31313323402340234023406166726c2e636d6173692e53657373696f6e537461747573246c6d63707c6166726c2e636d6173692e53657373696f6e5374617475737c7c307c30244c4d43500000002901434d4153490000000000002e00030000000000000000000000000000000000000000000000000000000002f42125212521252125363933383f5e3f5e3f5e3f5e"
)
V9 = bytes.fromhex(
    "2b3d2b3d2b3d2b3d393923402340234023406166726c2e636d6173692e4b657956616c756550616972246c6d63707c6166726c2e636d6173692e4b657956616c7565506169727c7c3130307c3132244c4d43500000001a01434d4153490000000000000200030006736f75726365000178000005c92125212521252125373430373f5e3f5e3f5e3f5e"
)
V10 = bytes.fromhex(
    "2b3d2b3d2b3d2b3d393623402340234023406569643130302e7369643132246c6d63707c757861732e6d657373616765732e75786e61746976652e4b696c6c536572766963657c7c3130307c3130244c4d4350000000170155584e4154495645000000040009000000000000000c000003d12125212521252125363738373f5e3f5e3f5e3f5e"
)
# (frame, size, checksum, address, descriptor, entity, service) as the spec states them
VECTORS = [
    (V8, 113, 6938, "afrl.cmasi.SessionStatus", "afrl.cmasi.SessionStatus", 0, 0),
    (V9, 99, 7407, "afrl.cmasi.KeyValuePair", "afrl.cmasi.KeyValuePair", 100, 12),
    (V10, 96, 6787, "eid100.sid12", "uxas.messages.uxnative.KillService", 100, 10),
]
IDS = ["V8", "V9", "V10"]


def payload_of(vector: bytes) -> bytes:
    return vector[vector.index(SIZE_END) + 8 : vector.rindex(PAYLOAD_END)]


def feed_all(reader: SentinelReader, chunks) -> list[bytes]:
    return [p for c in chunks for p in reader.feed(c)]


# -- frame() and the reader on the spec's vectors -----------------------------------------------


NAMES = "vector,size,checksum,address,descriptor,eid,sid"


@pytest.mark.parametrize(NAMES, VECTORS, ids=IDS)
def test_frame_reproduces_vector(vector, size, checksum, address, descriptor, eid, sid):
    payload = payload_of(vector)
    assert len(payload) == size and sum(payload) == checksum
    assert frame(payload) == vector
    assert frame(bytearray(payload)) == frame(memoryview(payload)) == vector


@pytest.mark.parametrize(NAMES, VECTORS, ids=IDS)
def test_reader_delivers_vector(vector, size, checksum, address, descriptor, eid, sid):
    r = SentinelReader()
    assert r.feed(vector) == [payload_of(vector)]
    assert (r.dropped, r.skipped_bytes, r.buffered, r.last_error) == (0, 0, 0, None)


@pytest.mark.parametrize(NAMES, VECTORS, ids=IDS)
def test_envelope_of_vector(vector, size, checksum, address, descriptor, eid, sid):
    payload = payload_of(vector)
    wm = WireMessage.decode(payload)
    assert (wm.address, wm.descriptor, wm.group, wm.entity_id, wm.service_id) == (
        address,
        descriptor,
        "",
        eid,
        sid,
    )
    assert wm.content_type == "lmcp" and wm.payload.startswith(b"LMCP")
    assert wm.encode() == payload
    assert WireMessage.decode(bytearray(payload)) == WireMessage.decode(memoryview(payload)) == wm


def test_wrap_reproduces_v8_v9_v10():
    assert frame(wrap(cmasi.SessionStatus()).encode()) == V8
    kvp = cmasi.KeyValuePair(Key="source", Value="x")
    assert frame(wrap(kvp, entity_id=100, service_id=12).encode()) == V9
    kill = uxnative.KillService(ServiceID=12)
    wm = wrap(kill, address="eid100.sid12", entity_id=100, service_id=10)
    assert frame(wm.encode()) == V10
    assert wm.object() == kill
    assert WireMessage.decode(payload_of(V9)).object() == kvp


def test_object_of_a_bad_payload_raises_the_codec_error():
    wm = WireMessage.decode(payload_of(V9)[:-1] + b"\x00")
    with pytest.raises(LmcpError):
        wm.object()


# -- the negative tests of §7 and other stream damage -------------------------------------------


def test_changed_payload_byte_is_dropped():
    r = SentinelReader()
    assert r.feed(V9.replace(b"source", b"Source")) == []
    assert r.dropped == 1 and "checksum 7407" in r.last_error
    assert r.feed(V9) == [payload_of(V9)]


def test_junk_prefix_is_skipped():
    r = SentinelReader()
    assert r.feed(b"junk#@+=" + V9) == [payload_of(V9)]
    assert (r.dropped, r.skipped_bytes) == (0, 8)


def test_two_frames_in_one_chunk():
    assert SentinelReader().feed(V9 + V9) == [payload_of(V9)] * 2


@pytest.mark.parametrize("cut", range(1, len(V9)))
def test_every_split_point_of_v9(cut):
    r = SentinelReader()
    assert r.feed(V9[:cut]) == []
    assert r.feed(V9[cut:]) == [payload_of(V9)]
    assert (r.dropped, r.skipped_bytes, r.buffered) == (0, 0, 0)


def test_one_byte_at_a_time():
    stream = V8 + b"noise" + V9 + V10
    r = SentinelReader()
    got = feed_all(r, (stream[i : i + 1] for i in range(len(stream))))
    assert got == [payload_of(v) for v in (V8, V9, V10)]
    assert (r.dropped, r.skipped_bytes, r.buffered) == (0, 5, 0)


def raw_frame(size: bytes, payload: bytes, checksum: bytes) -> bytes:
    return START + size + SIZE_END + payload + PAYLOAD_END + checksum + FRAME_END


P9 = payload_of(V9)


@pytest.mark.parametrize(
    "bad,why",
    [
        (raw_frame(b"99", P9, b"74a7"), "no ?^?^?^?^ after the checksum"),
        (raw_frame(b"99", P9, b""), "checksum is empty"),
        (raw_frame(b"99", P9, b"7406"), "checksum 7406"),
        (raw_frame(b"99", P9, b"-7407"), "checksum is empty"),
        (raw_frame(b"99", P9, b"00000007407"), "checksum has more than 10 digits"),
        (raw_frame(b"", P9, b"7407"), "size is empty"),
        (raw_frame(b"00000000099", P9, b"7407"), "size has more than 10 digits"),
        (raw_frame(b"98", P9, b"7407"), "no !%!%!%!% after the payload"),
        (raw_frame(b"100", P9, b"7407"), "no !%!%!%!% after the payload"),
        (raw_frame(b"9x9", P9, b"7407"), "no #@#@#@#@ after the size"),
    ],
)
def test_bad_frame_is_dropped_and_the_next_one_delivered(bad, why):
    r = SentinelReader()
    assert r.feed(bad + V9) == [P9]
    assert (
        r.dropped == 1 and why in r.last_error and r.last_error.startswith("frame at stream byte 0")
    )
    assert r.skipped_bytes == len(bad)
    r2 = SentinelReader()  # the same, cut at every byte
    assert feed_all(r2, (bytes([b]) for b in bad + V9)) == [P9]
    assert r2.dropped == 1 and r2.skipped_bytes == len(bad)


def test_leading_zeros_are_decimal():
    assert SentinelReader().feed(raw_frame(b"099", P9, b"0007407")) == [P9]


def test_empty_frame_is_a_frame():
    assert frame(b"") == START + b"0" + SIZE_END + PAYLOAD_END + b"0" + FRAME_END
    assert SentinelReader().feed(frame(b"")) == [b""]


def test_oversize_frame_is_dropped_without_being_buffered():
    r = SentinelReader(max_payload=1000)
    assert r.feed(START + b"1000000" + SIZE_END) == []
    assert r.dropped == 1 and "over the 1000-byte limit" in r.last_error
    for _ in range(100):  # its 1 MB payload goes by, never held
        assert r.feed(b"\xaa" * 10_000) == []
        assert r.buffered < 8
    assert r.feed(V9) == [P9]
    assert r.skipped_bytes == 8 + 7 + 8 + 1_000_000
    assert SentinelReader(max_payload=98).feed(V9) == []
    assert SentinelReader(max_payload=99).feed(V9) == [P9]


def test_markers_inside_a_payload_cost_nothing():
    payload = b"x$lmcp|y||1|2$" + START + b"12" + SIZE_END + FRAME_END + PAYLOAD_END + START * 3
    stream = frame(payload) + V9
    for chunks in ([stream], [stream[i : i + 1] for i in range(len(stream))]):
        r = SentinelReader()
        assert feed_all(r, chunks) == [payload, P9]
        assert (r.dropped, r.skipped_bytes, r.buffered) == (0, 0, 0)


def test_a_whole_frame_inside_a_payload_stays_inside():
    inner = frame(b"inner")
    outer = frame(b"outer" + inner + b"tail")
    assert SentinelReader().feed(outer) == [b"outer" + inner + b"tail"]


def test_bogus_header_does_not_hold_back_the_frames_after_it():
    r = SentinelReader()
    assert r.feed(START + b"5000" + SIZE_END) == []
    assert r.feed(V9) == [P9]
    assert r.dropped == 1 and "abandoned" in r.last_error
    assert r.feed(V10) == [payload_of(V10)] and r.buffered == 0


def test_bad_max_payload():
    with pytest.raises(ValueError, match="negative"):
        SentinelReader(max_payload=-1)


# -- stream fuzz --------------------------------------------------------------------------------

PIECES = [
    START,
    SIZE_END,
    PAYLOAD_END,
    FRAME_END,
    b"+=",
    b"#@",
    b"!%",
    b"?^",
    b"+=+=",
    b"7",
    b"12",
    b"300",
    b"99999",
]
_header = st.integers(0, 10**6).map(lambda n: START + str(n).encode() + SIZE_END)  # bogus
_bits = st.one_of(st.binary(max_size=12), st.sampled_from(PIECES), _header)
GARBAGE = st.lists(_bits, max_size=6).map(b"".join)
PAYLOADS = st.lists(_bits, max_size=8).map(b"".join)


def valid_starts(stream: bytes) -> set[int]:
    """A plain by-length parse at every start marker: the offsets that begin a valid frame."""
    found = set()
    at = stream.find(START)
    while at >= 0:
        i = at + 8
        j = i
        while j < len(stream) and 48 <= stream[j] <= 57 and j - i <= 10:
            j += 1
        if 0 < j - i <= 10 and stream[j : j + 8] == SIZE_END:
            size = int(stream[i:j])
            body = stream[j + 8 : j + 8 + size]
            k = j + 8 + size
            if len(body) == size and stream[k : k + 8] == PAYLOAD_END:
                m = n = k + 8
                while n < len(stream) and 48 <= stream[n] <= 57 and n - m <= 10:
                    n += 1
                digits = stream[m:n]
                if 0 < len(digits) <= 10 and stream[n : n + 8] == FRAME_END:
                    if int(digits) == sum(body):
                        found.add(at)
        at = stream.find(START, at + 1)
    return found


@settings(max_examples=300, deadline=None)
@given(
    parts=st.lists(st.tuples(GARBAGE, PAYLOADS, st.booleans(), st.integers(0, 10**6)), max_size=8),
    tail=GARBAGE,
    cuts=st.lists(st.integers(1, 80), min_size=1, max_size=10),
)
def test_stream_fuzz(parts, tail, cuts):
    stream, expected, good_starts = b"", [], set()
    for garbage, payload, corrupt, where in parts:
        stream += garbage
        f = frame(payload)
        if corrupt:
            i = where % len(f)
            f = f[:i] + bytes([f[i] ^ 0x20]) + f[i + 1 :]
        else:
            expected.append(payload)
            good_starts.add(len(stream))
        stream += f
    stream += tail
    assume(valid_starts(stream) == good_starts)  # no valid frame hides in garbage or damage
    chunks, at, k = [], 0, 0
    while at < len(stream):
        chunks.append(stream[at : at + cuts[k % len(cuts)]])
        at += cuts[k % len(cuts)]
        k += 1
    r = SentinelReader()
    assert feed_all(r, chunks) == expected
    assert r.skipped_bytes + sum(len(frame(p)) for p in expected) + r.buffered == len(stream)
    assert r.buffered <= len(stream)


# -- envelope rules (§2.2) ----------------------------------------------------------------------


@pytest.mark.parametrize(
    "data,why",
    [
        (b"a$lmcp|d|", "shorter than 11"),
        (b"afrl.cmasi.KeyValuePair", "no '$' ends the address"),
        (b"abcdefghijklmnop$c|d|1$P", "no '$' ends the address at or before byte 13"),
        (b"$lmcp|d||1|2$P", "address is empty"),
        (b"addr$lmcp|d||1|2", "no '$' ends the attributes"),
        (b"addr$lmcp|d||1|2$", "payload is empty"),
        (b"addr$c|d||1$payload", "shorter than 8"),
        (b"addr$lmcp|d|1|2$payload", "4 '|' fields, not 5"),
        (b"addr$lmcp|d||1|2|3$payload", "6 '|' fields, not 5"),
        (b"addr$|desc||1|2$payload", "content type is empty"),
        (b"addr$lmcp|||1|2$payload", "descriptor is empty"),
        (b"addr$lmcp|d|||2$payload", "entity id is empty"),
        (b"addr$lmcp|d||1|$payload", "service id is empty"),
        (b"addr$lmcp|d||1a|2$payload", "entity id '1a' is not decimal"),
        (b"addr$lmcp|d||-1|2$payload", "entity id '-1' is not decimal"),
        (b"addr$lmcp|d||1| 2$payload", "service id ' 2' is not decimal"),
        (b"addr$lmcp|d||1|+2$payload", "service id '+2' is not decimal"),
        (b"addr$lmcp|d||9223372036854775808|2$payload", "beyond int64"),
        ("addr\u00e9$lmcp|d||1|2$payload".encode(), "address is not ASCII"),
        ("addr$lmcp|d\u00e9||1|2$payload".encode(), "attributes is not ASCII"),
        ("addr$lmcp|d||\uff11|2$payload".encode(), "attributes is not ASCII"),
    ],
)
def test_envelope_decode_rejects(data, why):
    with pytest.raises(EnvelopeError, match="^envelope b") as e:
        WireMessage.decode(data)
    assert why in str(e.value) and "\n" not in str(e.value)


def test_envelope_decode_limits_and_allowances():
    assert WireMessage.decode(b"a$lmcp|d||1|2$P").payload == b"P"  # 15 bytes
    assert WireMessage.decode(b"abc$c|d||1|2$P").address == "abc"  # '$' at len-11
    wm = WireMessage.decode(b"a|b$lmcp|d|grp|9223372036854775807|0$$|\x00$|")
    assert (wm.address, wm.group, wm.entity_id, wm.payload) == (
        "a|b",
        "grp",
        2**63 - 1,
        b"$|\x00$|",
    )
    assert WireMessage.decode(b"a$lmcp|d||007|0$P").entity_id == 7


def wire(**changes) -> WireMessage:
    fields = dict(address="eid1.sid2", descriptor="afrl.cmasi.KeyValuePair", group="", entity_id=1)
    fields.update(service_id=2, payload=b"LMCP")
    fields.update(changes)
    return WireMessage(**fields)


@pytest.mark.parametrize(
    "changes,why",
    [
        (dict(address=""), "address is empty"),
        (dict(address="a$b"), "address contains '$'"),
        (dict(descriptor=""), "descriptor is empty"),
        (dict(content_type=""), "content type is empty"),
        (dict(descriptor="a|b"), "descriptor 'a|b' contains"),
        (dict(descriptor="a$b"), "descriptor 'a$b' contains"),
        (dict(group="g|h"), "group 'g|h' contains"),
        (dict(content_type="lm$cp"), "content type 'lm$cp' contains"),
        (dict(entity_id=-1), "entity id -1 is outside"),
        (dict(service_id=2**63), "outside 0..2^63-1"),
        (dict(service_id=True), "not an integer"),
        (dict(address="caf\u00e9"), "not ASCII"),
        (dict(payload=b""), "payload is empty"),
    ],
)
def test_envelope_encode_refuses(changes, why):
    with pytest.raises(EnvelopeError, match="^envelope to ") as e:
        wire(**changes).encode()
    assert why in str(e.value)


_ascii = st.text(st.characters(min_codepoint=32, max_codepoint=126, exclude_characters="$"))
_field = _ascii.filter(lambda s: "|" not in s)
_ids = st.integers(0, 2**63 - 1)


@given(
    address=_ascii.filter(bool),
    descriptor=_field.filter(bool),
    group=_field,
    entity_id=_ids,
    service_id=_ids,
    payload=st.binary(min_size=1, max_size=40),
)
def test_envelope_round_trips(address, descriptor, group, entity_id, service_id, payload):
    wm = WireMessage(address, descriptor, group, entity_id, service_id, payload)
    data = wm.encode()
    assert WireMessage.decode(data) == wm
    assert SentinelReader().feed(frame(data)) == [data]


def test_restamped_keeps_address_and_payload():
    wm = WireMessage.decode(payload_of(V9))
    re = wm.restamped("TcpBridge", 400, 15)
    assert (re.group, re.entity_id, re.service_id) == ("TcpBridge", 400, 15)
    assert (re.address, re.descriptor, re.payload) == (wm.address, wm.descriptor, wm.payload)
    assert re.encode().startswith(
        b"afrl.cmasi.KeyValuePair$lmcp|afrl.cmasi.KeyValuePair|TcpBridge|400|15$"
    )
