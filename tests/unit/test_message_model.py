"""The generated message model: it is up to date with the MDMs and mirrors them faithfully."""

import copy
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hypothesis import given, settings

from services.messages import ENUMS, STRUCTS, cmasi, impact, route, uxtask, vehicles
from services.routing.leg_columns import RouteLegs
from tests.conftest import MDM_DIR
from tests.lmcp_strategies import instances
from tools import gen_lmcp


def test_generator_rerun_gives_no_diff():
    assert gen_lmcp.main(["--mdm-dir", str(MDM_DIR), "--check"]) == 0


def test_every_mdm_struct_and_enum_is_generated():
    structs, enums = set(), set()
    for path in MDM_DIR.glob("*.xml"):
        root = ET.parse(path).getroot()
        ns = root.findtext("Namespace").strip().replace("/", ".")
        structs |= {f"{ns}.{s.get('Name')}" for s in root.iterfind("StructList/Struct")}
        enums |= {f"{ns}.{e.get('Name')}" for e in root.iterfind("EnumList/Enum")}
    assert set(STRUCTS) == structs
    assert set(ENUMS) == enums
    assert len(structs) == 164 and len(enums) == 19


def test_inheritance_names_and_field_order():
    assert issubclass(cmasi.AirVehicleConfiguration, cmasi.EntityConfiguration)
    assert issubclass(vehicles.GroundVehicleConfiguration, cmasi.EntityConfiguration)
    assert issubclass(impact.AngledAreaSearchTask, cmasi.SearchTask)
    assert cmasi.AirVehicleState.LMCP_FULL_NAME == "afrl.cmasi.AirVehicleState"
    assert uxtask.TaskPlanOptions.LMCP_FULL_NAME == "uxas.messages.task.TaskPlanOptions"
    names = [f.name for f in cmasi.AirVehicleState.LMCP_FIELDS]
    assert names[:2] == ["ID", "u"] and names[-4:] == [
        "Airspeed",
        "VerticalSpeed",
        "WindSpeed",
        "WindDirection",
    ]


def test_defaults_arrays_and_optional_objects():
    cfg = cmasi.AirVehicleConfiguration()
    assert cfg.Affiliation == "Unknown"
    assert cfg.NominalAltitudeType is cmasi.AltitudeType.AGL
    assert cfg.MaximumAltitude == 1e6 and cfg.MaxAltitudeType is cmasi.AltitudeType.MSL
    assert isinstance(cfg.NominalFlightProfile, cmasi.FlightProfile)  # required object: built
    assert cmasi.Location3D().AltitudeType is cmasi.AltitudeType.MSL
    assert cmasi.Task().Required is True
    assert impact.ImpactPointSearchTask().DesiredAction is None  # optional object: null
    a, b = cmasi.AutomationRequest(), cmasi.AutomationRequest()
    a.EntityList.append(1)
    assert b.EntityList == []  # no shared mutable defaults
    fixed = [(c, f) for c in STRUCTS.values() for f in c.LMCP_FIELDS if f.length]
    assert fixed  # PERCEIVE's real32[3] vectors
    for cls, spec in fixed:
        assert getattr(cls(), spec.name) == [0.0] * spec.length


def test_enums_keep_mdm_values():
    assert cmasi.AltitudeType.MSL == 1 and cmasi.ZoneAvoidanceType.Physical == 1
    assert cmasi.WavelengthBand.AllAny.LMCP_FULL_NAME == "afrl.cmasi.WavelengthBand"


def _mutable_parts(value, out: set[int]) -> set[int]:
    """ids of every list and LMCP object inside ``value`` (itself included)."""
    if isinstance(value, list):
        out.add(id(value))
        for v in value:
            _mutable_parts(v, out)
    elif hasattr(value, "LMCP_FIELDS"):
        out.add(id(value))
        for f in value.LMCP_FIELDS:
            _mutable_parts(getattr(value, f.name), out)
    return out


@pytest.mark.parametrize("cls", [STRUCTS[n] for n in sorted(STRUCTS)], ids=lambda c: c.LMCP_NAME)
def test_deepcopy_of_every_class_is_equal_and_shares_nothing_mutable(cls):
    @settings(max_examples=6, deadline=None, database=None)
    @given(instances(cls, wire=True))
    def check(obj):
        got = copy.deepcopy(obj)
        assert got == obj and type(got) is type(obj)
        assert not _mutable_parts(got, set()) & _mutable_parts(obj, set())

    check()


def test_deepcopy_keeps_a_list_like_field_and_the_memo():
    place = (cmasi.Location3D(Latitude=1.0, Longitude=2.0), 90.0)
    legs = RouteLegs([place, place], np.array([4]), np.array([0]), np.array([1]))
    req = route.RoutePlanRequest(RequestID=1, RouteRequests=legs)
    got = copy.deepcopy(req)
    assert isinstance(got.RouteRequests, RouteLegs) and got == req
    wp = cmasi.Waypoint(Number=1, AssociatedTasks=[3])
    pair = copy.deepcopy([wp, wp])
    assert pair[0] is pair[1] and pair[0] is not wp and pair[0] == wp
