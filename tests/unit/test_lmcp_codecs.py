"""XML and JSON codecs: real files, defects real files have, malformed input, random round trips."""

import json
import xml.etree.ElementTree as ET

import pytest
from hypothesis import HealthCheck, given, settings

from services.messages import (
    STRUCTS,
    LmcpError,
    cmasi,
    from_json,
    read_element,
    read_xml,
    to_json,
    write_xml,
)
from services.scenario import _root_tag, load_scenario
from tests.conftest import SCENARIOS
from tests.lmcp_strategies import instances

ALL_XML = sorted(SCENARIOS.rglob("*.xml"))
MESSAGE_FILES = [p for p in ALL_XML if _root_tag(p) not in ("UxAS", "AMASE")]
SCENARIO_FILES = [p for p in ALL_XML if _root_tag(p) in ("UxAS", "AMASE")]


def test_there_are_shared_message_files():
    assert len(MESSAGE_FILES) >= 40


@pytest.mark.parametrize("path", MESSAGE_FILES, ids=lambda p: f"{p.parent.parent.name}/{p.name}")
def test_shared_file_reads_and_round_trips(path):
    obj = read_xml(path)
    assert read_xml(write_xml(obj)) == obj
    assert from_json(to_json(obj)) == obj
    assert from_json(json.dumps(to_json(obj))) == obj


@pytest.mark.parametrize("path", SCENARIO_FILES, ids=lambda p: p.name)
def test_shared_cfg_and_amase_files_load_as_scenarios(path):
    scenario = load_scenario(path)
    assert scenario.messages
    for m in scenario.messages:
        assert read_xml(write_xml(m.msg)) == m.msg


def test_values_of_a_real_file():
    v = read_xml(
        SCENARIOS / "openuxas/05_AssignTasks/MessagesToSend/AirVehicleConfiguration_V1.xml"
    )
    assert isinstance(v, cmasi.AirVehicleConfiguration)
    assert v.ID == 1 and v.NominalSpeed == 22.0 and v.NominalFlightProfile.MaxBankAngle == 20.0
    camera, gimbal = v.PayloadConfigurationList
    assert (
        isinstance(camera, cmasi.CameraConfiguration) and camera.FieldOfViewMode.name == "Discrete"
    )
    assert gimbal.ContainedPayloadList == [1001]


def test_json_encoding_follows_the_contract():
    z = cmasi.KeepOutZone(ZoneID=7, Boundary=cmasi.Circle(Radius=50.0))
    j = to_json(z)
    assert j["LmcpType"] == "afrl.cmasi.KeepOutZone"
    assert j["ZoneType"] == "Physical" and j["MinAltitudeType"] == "AGL"
    assert j["Boundary"]["LmcpType"] == "afrl.cmasi.Circle"
    assert j["Boundary"]["CenterPoint"]["AltitudeType"] == "MSL"
    assert j["ZoneID"] == 7 and isinstance(j["ZoneID"], int)
    assert to_json(cmasi.Waypoint())["Latitude"] == 0.0


# -- defects real files have ----------------------------------------------------------------
DEFECTS = """# a comment line that is not XML
<?xml version="1.0"?>
<!-- a comment -->
<LoiterAction Series="CMASI">
  <LoiterType>Circular</LoiterType>
  <Direction><LoiterDirection>Clockwise</LoiterDirection></Direction>
  <Radius/>
  <Airspeed></Airspeed>
  <GroundSpeed>12</GroundSpeed>
  <Duration>100</Duration>
  <Duration>200</Duration>
  <AssociatedTaskList><int64>1</int64></AssociatedTaskList>
  <AssociatedTaskList><int64>2</int64></AssociatedTaskList>
  <Location><Location3D Series="CMASI"><Latitude>1.5</Latitude></Location3D></Location>
</LoiterAction>
<LoiterAction Series="CMASI"><Duration>9</Duration></LoiterAction>
"""


def test_defects_are_tolerated_as_the_original_reader_does():
    a = read_xml(DEFECTS)
    assert isinstance(a, cmasi.LoiterAction)
    assert a.LoiterType is cmasi.LoiterType.Circular
    assert a.Direction is cmasi.LoiterDirection.Clockwise  # wrapped enum understood
    assert a.Radius == 0.0 and a.Airspeed == 0.0  # empty scalars keep the default
    assert a.Duration == 200  # repeated scalar: the last wins
    assert a.AssociatedTaskList == [1, 2]  # repeated array: items accumulate
    assert a.Location.Latitude == 1.5  # and only the first root element is used


def test_empty_object_field_is_null_and_null_items_read():
    t = read_xml('<ImpactPointSearchTask Series="IMPACT"><DesiredAction/></ImpactPointSearchTask>')
    assert t.DesiredAction is None
    r = read_xml(
        '<AutomationResponse Series="CMASI"><MissionCommandList><null/></MissionCommandList></AutomationResponse>'
    )
    assert r.MissionCommandList == [None]


def test_object_field_holds_a_descendant():
    z = read_xml(
        '<KeepInZone Series="CMASI"><Boundary><Rectangle Series="CMASI"><Width>5</Width>'
        "</Rectangle></Boundary></KeepInZone>"
    )
    assert isinstance(z.Boundary, cmasi.Rectangle) and z.Boundary.Width == 5.0


# -- malformed input ------------------------------------------------------------------------
BAD = {
    "truncated": ('<AirVehicleState Series="CMASI"', "not well-formed XML"),
    "unknown series": ('<Thing Series="PISR"><ID>1</ID></Thing>', "unknown Series 'PISR'"),
    "unknown struct": ('<Thingy Series="CMASI"/>', "unknown struct 'Thingy' in Series CMASI"),
    "no series, unknown": ("<Thingy/>", "unknown LMCP struct 'Thingy'"),
    "string for int64": (
        '<AirVehicleState Series="CMASI"><ID>one</ID></AirVehicleState>',
        "AirVehicleState/ID: 'one' is not an int64",
    ),
    "int64 overflow": (
        '<AirVehicleState Series="CMASI"><ID>99999999999999999999</ID></AirVehicleState>',
        "out of range for int64",
    ),
    "bad enum": (
        '<Location3D Series="CMASI"><AltitudeType>Up</AltitudeType></Location3D>',
        "'Up' is not a AltitudeType",
    ),
    "bad bool": (
        '<Task Series="CMASI"><Required>perhaps</Required></Task>',
        "'perhaps' is not a bool",
    ),
    "bad real": (
        '<Location3D Series="CMASI"><Latitude>north</Latitude></Location3D>',
        "Location3D/Latitude: 'north' is not a real64",
    ),
    "wrong subtype": (
        '<KeepInZone Series="CMASI"><Boundary><Location3D Series="CMASI"/></Boundary></KeepInZone>',
        "a Location3D cannot stand where a AbstractGeometry is",
    ),
    "bad array item": (
        '<AutomationRequest Series="CMASI"><TaskList><int64>x</int64></TaskList></AutomationRequest>',
        "TaskList[0]: 'x' is not an int64",
    ),
    "empty": ("# only a comment\n", "no XML element found"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_malformed_xml_raises_lmcp_error_naming_file_and_problem(case, tmp_path):
    text, problem = BAD[case]
    path = tmp_path / "bad_message.xml"
    path.write_text(text)
    with pytest.raises(LmcpError) as err:
        read_xml(path)
    msg = str(err.value)
    assert str(path) in msg and problem in msg
    assert "\n" not in msg


def test_missing_path_and_folder(tmp_path):
    with pytest.raises(LmcpError, match="nothere.xml: no such file"):
        read_xml(tmp_path / "nothere.xml")
    with pytest.raises(LmcpError, match="is a folder"):
        read_xml(tmp_path)


@pytest.mark.parametrize(
    "data,problem",
    [
        ({"LmcpType": "afrl.cmasi.Nope"}, "unknown LmcpType"),
        ({"LmcpType": "afrl.cmasi.Location3D", "Latitude": "x"}, "Latitude: 'x' is not a real64"),
        ({"LmcpType": "afrl.cmasi.AirVehicleState", "ID": 1.5}, "ID: 1.5 is not an int64"),
        ({"LmcpType": "afrl.cmasi.AirVehicleState", "ID": True}, "is not a int64"),
        ({"LmcpType": "afrl.cmasi.AirVehicleState", "Location": None}, "Location: may not be null"),
        ({"LmcpType": "afrl.cmasi.AutomationRequest", "TaskList": 3}, "expected a list"),
        ({"LmcpType": "afrl.cmasi.Location3D", "AltitudeType": "Up"}, "'Up' is not a AltitudeType"),
        ("{not json", "not valid JSON"),
        ([1, 2], "expected an LMCP object"),
    ],
)
def test_malformed_json_raises_lmcp_error(data, problem):
    with pytest.raises(LmcpError, match=problem.replace("(", r"\(").replace(".", r"\.")):
        from_json(data)


def test_text_that_xml_cannot_carry_is_refused_on_write():
    with pytest.raises(LmcpError, match="cannot carry"):
        write_xml(cmasi.KeyValuePair(Key="bell\x07"))


def test_carriage_return_and_hash_lines_in_strings_survive_xml():
    kv = cmasi.KeyValuePair(Key="a\r\nb", Value="<&>\n# not a comment\n\x85")
    assert read_xml(write_xml(kv)) == kv


# -- random instances of every class --------------------------------------------------------
ALL_CLASSES = [STRUCTS[name] for name in sorted(STRUCTS)]


@pytest.mark.parametrize("cls", ALL_CLASSES, ids=lambda c: c.LMCP_FULL_NAME)
def test_random_instances_round_trip_both_codecs(cls):
    @settings(
        max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow], database=None
    )
    @given(instances(cls))
    def check(obj):
        assert read_xml(write_xml(obj)) == obj
        assert read_element(ET.fromstring(write_xml(obj))) == obj  # a parsed element reads alike
        assert from_json(json.loads(json.dumps(to_json(obj)))) == obj

    check()


def test_a_parsed_element_warns_as_its_text_would():
    text = '<Waypoint Series="CMASI"><Number>3</Number></Waypoint>'  # fields left out
    from_text: list[str] = []
    from_element: list[str] = []
    assert read_xml(text, name="w", warnings=from_text) == read_element(
        ET.fromstring(text), name="w", warnings=from_element
    )
    assert from_element == from_text
    with pytest.raises(LmcpError, match="w: Nope: unknown LMCP struct 'Nope'"):
        read_element(ET.fromstring("<Nope/>"), name="w")
