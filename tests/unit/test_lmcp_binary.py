"""The LMCP binary codec: byte-exact against the spec's vectors (reference/lmcp-network.md §1, §7),
wire ids from the MDMs, round trips of every class, and one-line errors for every kind of bad input."""

import inspect
import struct
import sys

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from services.messages import (
    STRUCTS,
    LmcpBinaryError,
    cmasi,
    from_binary,
    impact,
    perceive,
    route,
    to_binary,
    uxnative,
    uxtask,
    vehicles,
)
from services.messages.lmcp_binary import message_size, series_id
from tests.lmcp_strategies import instances
from tools import gen_lmcp

MSL = cmasi.AltitudeType.MSL
LOC = cmasi.Location3D(Latitude=45.0, Longitude=-120.5, Altitude=1000.0, AltitudeType=MSL)
V1 = "4c4d43500000001a01434d4153490000000000000200030006736f75726365000178000005c9"
V2 = (
    "4c4d43500000002701434d4153490000000000000300034046800000000000c05e200000000000447a0000"
    "00000001000005ca"
)
V3 = (
    "4c4d43500000003a01434d41534900000000000016000301434d4153490000000000000300034046800000"
    "000000c05e200000000000447a000000000001437a000000000821"
)
V6 = (
    "4c4d43500000003e01434d4153490000000000002e000300000001000000000000000000000000000005dc"
    "3f800000000101434d415349000000000000020003000161000162000006e3"
)
VECTORS = {
    "V1": (cmasi.KeyValuePair(Key="source", Value="x"), V1),
    "V2": (LOC, V2),
    "V3": (cmasi.Circle(CenterPoint=LOC, Radius=250.0), V3),
    "V4": (
        cmasi.Circle(CenterPoint=None, Radius=250.0),
        "4c4d43500000001401434d41534900000000000016000300437a000000000384",
    ),
    "V5": (
        cmasi.SessionStatus(),
        "4c4d43500000002901434d4153490000000000002e000300000000000000000000000000000000000000"
        "00000000000000000002f4",
    ),
    "V6": (
        cmasi.SessionStatus(
            State=cmasi.SimulationStatusType.Running,
            ScenarioTime=1500,
            RealTimeMultiple=1.0,
            Parameters=[cmasi.KeyValuePair(Key="a", Value="b")],
        ),
        V6,
    ),
    "V7": (
        uxnative.KillService(ServiceID=12),
        "4c4d4350000000170155584e4154495645000000040009000000000000000c000003d1",
    ),
}


@pytest.mark.parametrize("name", sorted(VECTORS))
def test_spec_vectors_both_ways(name):
    obj, hex_ = VECTORS[name]
    data = bytes.fromhex(hex_)
    assert to_binary(obj).hex() == hex_
    assert from_binary(data) == obj
    assert from_binary(bytearray(data[:-4] + bytes(4))) == obj  # checksum 0: accepted
    assert message_size(data[:8]) == len(data)


@pytest.mark.parametrize(
    ("series", "hex_", "version", "module"),
    [
        ("CMASI", "434d415349000000", 3, cmasi),
        ("IMPACT", "494d504143540000", 14, impact),
        ("UXNATIVE", "55584e4154495645", 9, uxnative),
        ("UXTASK", "55585441534b0000", 8, uxtask),
        ("ROUTE", "524f555445000000", 4, route),
        ("PERCEIVE", "5045524345495645", 1, perceive),
        ("VEHICLES", "56454849434c4553", 1, vehicles),
    ],
)
def test_series_ids_and_versions(series, hex_, version, module):
    assert series_id(series) == int(hex_, 16)
    classes = [getattr(module, n) for n in module.__all__ if getattr(module, n) in STRUCTS.values()]
    assert classes and all(c.LMCP_VERSION == version for c in classes)
    data = to_binary(classes[0]())
    assert data[9:17].hex() == hex_ and struct.unpack(">H", data[21:23]) == (version,)
    assert series_id("CMASI") == 4849604199710720000


@pytest.mark.parametrize(
    ("cls", "type_id"),
    [
        (cmasi.AbstractGeometry, 1),
        (cmasi.KeyValuePair, 2),
        (cmasi.Location3D, 3),
        (cmasi.AirVehicleConfiguration, 13),
        (cmasi.AirVehicleState, 15),
        (cmasi.Circle, 22),
        (cmasi.KeepInZone, 29),
        (cmasi.MissionCommand, 36),
        (cmasi.AutomationRequest, 40),
        (cmasi.SessionStatus, 46),
        (cmasi.VehicleActionCommand, 47),
        (cmasi.AutomationResponse, 51),
        (uxnative.KillService, 4),
    ],
)
def test_type_ids_follow_the_mdm(cls, type_id):
    assert cls.LMCP_TYPE_ID == type_id
    assert struct.unpack(">I", to_binary(cls())[17:21]) == (type_id,)


def test_generator_reads_explicit_ids_enum_positions_and_large_arrays(tmp_path):
    mdm = tmp_path / "T.xml"
    mdm.write_text(
        "<MDM><SeriesName>T</SeriesName><Namespace>t</Namespace>"
        '<EnumList><Enum Name="E"><Entry Name="A"/><Entry Name="B" Value="7"/><Entry Name="C"/>'
        "</Enum></EnumList><StructList>"
        '<Struct Name="S1"/><Struct Name="S2" ID="10"/><Struct Name="S3"/>'
        '<Struct Name="S4"><Field Name="L" Type="S1[]" LargeArray="true"/></Struct>'
        "</StructList></MDM>"
    )
    parsed = gen_lmcp.parse_mdm(mdm)
    assert parsed.version == 0  # no <Version>
    assert [s.type_id for s in parsed.structs] == [11, 10, 12, 13]
    assert parsed.enums[0].entries == [("A", 0), ("B", 7), ("C", 2)]
    assert parsed.structs[3].fields[0].large
    assert cmasi.AltitudeType.AGL == 0 and cmasi.AltitudeType.MSL == 1


def test_every_init_keyword_and_slot_is_in_lmcp_fields():
    for cls in STRUCTS.values():  # unpacking sets exactly these attributes
        names = [s.name for s in cls.LMCP_FIELDS]
        params = inspect.signature(cls).parameters.values()
        assert [p.name for p in params] == names
        assert all(p.kind is inspect.Parameter.KEYWORD_ONLY for p in params)
        slots = [n for k in reversed(cls.__mro__) for n in k.__dict__.get("__slots__", ())]
        assert slots == names
        assert not hasattr(cls(), "__dict__")  # a misspelt field cannot be set by accident


@pytest.mark.parametrize("cls", [STRUCTS[n] for n in sorted(STRUCTS)], ids=lambda c: c.LMCP_NAME)
def test_random_instances_of_every_class_round_trip(cls):
    @settings(
        max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow], database=None
    )
    @given(instances(cls, wire=True))
    def check(obj):
        data = to_binary(obj)
        assert message_size(data) == len(data)
        assert from_binary(data) == obj

    check()


def test_large_array_has_a_uint32_count():
    nodes = [route.GraphNode(NodeID=i, AssociatedEdges=[i]) for i in range(65_540)]
    region = route.GraphRegion(ID=5, NodeList=nodes)
    data = to_binary(region)
    assert struct.unpack_from(">I", data, 31) == (65_540,)
    assert from_binary(data) == region
    with pytest.raises(LmcpBinaryError, match=r"AutomationRequest\.EntityList: 65536 items"):
        to_binary(cmasi.AutomationRequest(EntityList=[1] * 65_536))


def test_wire_details_of_strings_bools_and_nulls():
    assert to_binary(cmasi.KeyValuePair(Key="é"))[23:27].hex() == "0002c3a9"  # UTF-8 byte count
    nul = to_binary(cmasi.KeyValuePair(Key="a\0b", Value="c"))
    assert from_binary(nul) == cmasi.KeyValuePair(Key="a", Value="c")  # cut at NUL, as C++
    bad_utf8 = bytearray(to_binary(cmasi.KeyValuePair(Key="ab")))
    bad_utf8[25:27], bad_utf8[-4:] = b"\xffb", bytes(4)
    assert from_binary(bad_utf8).Key == "\ufffdb"
    task = bytearray(to_binary(cmasi.Task(Required=False)))
    task[-5], task[-4:] = 5, bytes(4)  # Required, the last field: any non-zero byte is true
    assert from_binary(task).Required is True
    plan = route.RoutePlan(Waypoints=[None, cmasi.Waypoint(Number=3)])  # null items kept
    assert from_binary(to_binary(plan)) == plan
    unset = cmasi.Circle(CenterPoint=None)  # a required object left None packs as null
    assert from_binary(to_binary(unset)).CenterPoint is None
    poly = cmasi.KeepInZone(Boundary=cmasi.Circle(CenterPoint=LOC, Radius=3.0))
    assert from_binary(to_binary(poly)) == poly  # a subtype in a base-typed field


@pytest.mark.parametrize(
    ("obj", "problem"),
    [
        (
            cmasi.AirVehicleState(Time=2**63),
            r"AirVehicleState\.Time: 9223372036854775808 is not a valid int64",
        ),
        (
            cmasi.VideoStreamAction(VideoStreamID=2**31),
            r"VideoStreamAction\.VideoStreamID: .*int32",
        ),
        (cmasi.Task(Priority=256), r"Task\.Priority: 256 is not a valid byte"),
        (cmasi.Location3D(Altitude=1e39), r"Location3D\.Altitude: 1e\+39 is not a valid real32"),
        (cmasi.Location3D(Latitude="x"), r"Location3D\.Latitude: 'x' is not a valid real64"),
        (cmasi.KeyValuePair(Key="k" * 65_536), r"KeyValuePair\.Key: string of 65536 bytes"),
        (cmasi.KeyValuePair(Key=5), r"KeyValuePair\.Key: cannot pack 5 as string"),
        (perceive.EntityPerception(Velocity=[1.0]), r"EntityPerception\.Velocity: needs exactly 3"),
        (
            cmasi.Location3D(AltitudeType=7),
            r"Location3D\.AltitudeType: 7 is not a value of AltitudeType",
        ),
        (cmasi.Circle(CenterPoint=cmasi.KeyValuePair()), r"Circle\.CenterPoint: a KeyValuePair"),
        (cmasi.AutomationRequest(EntityList=[1, "x"]), r"AutomationRequest\.EntityList: cannot"),
    ],
)
def test_values_that_do_not_fit_are_refused_naming_the_field(obj, problem):
    with pytest.raises(LmcpBinaryError, match=problem):
        to_binary(obj)


def test_objects_that_are_not_generated_classes_are_refused():
    with pytest.raises(LmcpBinaryError, match="dict is not an LMCP object"):
        to_binary({"LmcpType": "afrl.cmasi.KeyValuePair"})

    class Mine(cmasi.KeyValuePair):
        pass

    with pytest.raises(LmcpBinaryError, match="Mine is not a generated LMCP class"):
        to_binary(Mine())
    looped = cmasi.Waypoint()
    looped.VehicleActionList.append(cmasi.LoiterAction(Location=looped))
    with pytest.raises(LmcpBinaryError, match="nested too deeply"):
        to_binary(looped)


def _edit(hex_: str, at: int, new: bytes, *, insert: bool = False, checksum: bool = False) -> bytes:
    """A vector with ``new`` written (or inserted) at ``at``, the size field kept true and the
    checksum zeroed (so the parser, not the checksum, meets the damage) unless ``checksum``."""
    data = bytearray.fromhex(hex_)
    data[at : at if insert else at + len(new)] = new
    data[4:8] = struct.pack(">I", len(data) - 12)
    if not checksum:
        data[-4:] = bytes(4)
    return bytes(data)


def _cut(hex_: str, keep: int) -> bytes:
    """The first ``keep`` bytes of a vector as a whole message: true size field, checksum 0."""
    return _edit(hex_[: 2 * keep] + "00000000", 0, b"LMCP")


BAD = {
    "control": (_edit(V1, 0, b"LMCQ"), r"byte 0: control string b'LMCQ', expected b'LMCP'"),
    "short header": (b"LMCP\0", r"LMCP header: 5 bytes, needs 8"),
    "truncated": (bytes.fromhex(V1)[:-1], r"truncated: the size field makes 38 bytes, have 37"),
    "trailing": (bytes.fromhex(V1) + b"\0\0", r"2 trailing bytes after the 38-byte message"),
    "checksum": (_edit(V1, 34, b"\0\0\0\x01", checksum=True), r"says 1, .* sum to 1481"),
    "series": (_edit(V1, 9, b"NOPE\0\0\0\0"), r"byte 9: unknown series id 'NOPE' \(4e4f5045"),
    "type": (
        _edit(V1, 17, struct.pack(">I", 999)),
        r"byte 17: unknown type id 999 in series CMASI",
    ),
    "version": (
        _edit(V1, 21, b"\0\x07"),
        r"byte 21: afrl.cmasi.KeyValuePair version 7, expected 3",
    ),
    "root null": (_edit(V1, 8, b"\0"), r"byte 8: root object packed as null"),
    "tiny size": (b"LMCP\0\0\0\x05" + bytes(9), r"size field 5 is below the 15-byte object prefix"),
    "in a field": (
        _cut(V2, 41),
        r"byte 39: truncated inside Location3D.Altitude \(the object data ends at byte 41\)",
    ),
    "array count": (_edit(V6, 47, b"\xff\xff"), r"byte 47: SessionStatus.Parameters: 65535 items"),
    "string length": (_edit(V1, 23, b"\0\xff"), r"byte 23: KeyValuePair.Key: string length 255"),
    "enum": (
        _edit(V2, 43, b"\0\0\0\x09"),
        r"byte 43: Location3D.AltitudeType: 9 is not a value of Alt",
    ),
    "object flag": (_edit(V3, 23, b"\x02"), r"byte 23: Circle.CenterPoint: object flag 02"),
    "subtype": (
        _edit(V3, 32, b"\0\0\0\x02"),
        r"byte 23: .*a KeyValuePair cannot stand where a Location3D",
    ),
    "left over": (
        _edit(V1, 34, b"\0\0", insert=True),
        r"byte 34: the KeyValuePair ends here, .* 2 more",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_bytes_raise_one_line_naming_the_problem(case):
    data, problem = BAD[case]
    with pytest.raises(LmcpBinaryError, match=problem) as err:
        from_binary(data, name="peer")
    assert str(err.value).startswith("peer: ") and "\n" not in str(err.value)


def test_non_bytes_and_bad_headers_for_stream_readers():
    with pytest.raises(LmcpBinaryError, match="<lmcp>: expected bytes, got str"):
        from_binary(V1)
    with pytest.raises(LmcpBinaryError, match="control string b'XXXX'"):
        message_size(b"XXXX\0\0\0\0")


def test_objects_nested_past_the_recursion_limit_are_an_error():
    deepest = cmasi.Waypoint()
    for _ in range(3000):  # Waypoint -> LoiterAction -> Waypoint ...: the MDM allows it
        deepest = cmasi.Waypoint(VehicleActionList=[cmasi.LoiterAction(Location=deepest)])
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(100_000)
    try:
        data = to_binary(deepest)
    finally:
        sys.setrecursionlimit(limit)
    with pytest.raises(LmcpBinaryError, match="nested too deeply"):
        from_binary(data)


SAMPLES = [bytes.fromhex(h) for _, h in VECTORS.values()] + [
    to_binary(cmasi.AirVehicleState(Location=LOC, Info=[cmasi.KeyValuePair(Key="k")])),
    to_binary(route.RoutePlan(Waypoints=[cmasi.Waypoint(AssociatedTasks=[1, 2])])),
]


@settings(max_examples=400, deadline=None, database=None)
@given(
    st.sampled_from(SAMPLES),
    st.lists(st.tuples(st.integers(0, 10_000), st.integers(0, 255)), max_size=4),
    st.integers(0, 10_000) | st.none(),
    st.sampled_from(["keep", "zero", "resize"]),
)
def test_corrupt_or_truncated_messages_only_raise_lmcp_binary_error(sample, flips, cut, mode):
    data = bytearray(sample)
    for at, value in flips:
        data[at % len(data)] = value
    if cut is not None:
        del data[cut % len(data) :]
    if mode != "keep" and len(data) >= 12:
        if mode == "resize":
            data[4:8] = struct.pack(">I", len(data) - 12)
        data[-4:] = bytes(4)
    try:
        obj = from_binary(data)
    except LmcpBinaryError as exc:
        assert "\n" not in str(exc)
    else:
        assert type(obj) in STRUCTS.values()


def test_defaults_are_fresh_per_object_and_with_changes_copies():
    a, b = cmasi.Waypoint(), cmasi.Waypoint()
    a.AssociatedTasks.append(3)
    assert b.AssociatedTasks == [] and a.AssociatedTasks == [3]
    assert cmasi.MissionCommand().WaypointList is not cmasi.MissionCommand().WaypointList
    loc = cmasi.Location3D(Latitude=1.5)
    state = cmasi.AirVehicleState(ID=4, Location=loc)  # inherited fields are keywords too
    assert state.Location is loc and state.Airspeed == 0.0
    moved = state.with_changes(ID=5)
    assert moved.ID == 5 and moved.Location is loc and state.ID == 4
    assert moved == cmasi.AirVehicleState(ID=5, Location=cmasi.Location3D(Latitude=1.5))
    with pytest.raises(TypeError):
        state.with_changes(Nope=1)
    with pytest.raises(TypeError):
        cmasi.Location3D(1.0)  # keyword-only, as the MDM order is no API
