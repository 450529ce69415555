"""sim.dialects: ArduPlane and PX4 conventions — mode numbers both ways (and what MAVSDK sends),
home at item 0 on ArduPilot, the first flown item, set-current, MISSION_CURRENT, MISSION_START,
the mission's end, and the parameters that decide the GCS-loss and fence actions."""

from __future__ import annotations

import math

import pytest

import vehicles
from sim import items as it
from sim.dialects import (
    FLAG_ARMED,
    FLAG_CUSTOM,
    MISSION_STATE_ACTIVE,
    MISSION_STATE_COMPLETE,
    MISSION_STATE_NO_MISSION,
    dialect_for,
)
from sim.dialects.ardupilot import ArduPilotDialect
from sim.dialects.px4 import Px4Dialect, pack, unpack
from sim.link import mavlink
from sim.modes import FlightMode
from sim.vehicle import SimVehicle

GCS = mavlink.MAVLink(None, 255, 190)
APM, PX4 = ArduPilotDialect(home_at_zero=True), Px4Dialect()


@pytest.fixture
def make():
    """Build SimVehicles with a given dialect (no GCS listens: telemetry goes nowhere)."""
    made: list[SimVehicle] = []

    def build(dialect, spec=None):
        v = SimVehicle(spec or vehicles.default_spec(3), gcs_port=9, dialect=dialect)
        made.append(v)
        return v

    yield build
    for v in made:
        v.close()


def _msg(m):
    m.pack(GCS)  # gives it a header: source system 255, component 190
    return m


def _upload(v: SimVehicle, points: list[tuple[float, float]], z: float | None = None) -> None:
    """Upload NAV_WAYPOINTs at local (north, east) points through the mission protocol, at z m
    above home (default: the altitude the vehicle started at; home is the ground under it)."""
    z = v.spec.initial.alt_m - v.home_alt if z is None else z
    v.mission.handle(_msg(GCS.mission_count_encode(v.sysid, 1, len(points), 0)), 0.0)
    for seq, (n, e) in enumerate(points):
        lat, lon = v.frame.to_latlon(n, e)
        item = GCS.mission_item_int_encode(
            v.sysid, 1, seq, 6, 16, int(seq == 0), 1, 0, 30, 0, math.nan,
            round(lat * 1e7), round(lon * 1e7), z, 0,
        )  # fmt: skip
        v.mission.handle(_msg(item), 0.0)
    assert v.mission.upload is None, "upload did not complete"


def _download(v: SimVehicle) -> list:
    """What a GCS downloading the mission receives, item by item."""
    sent: list = []
    v.mission._send = sent.append
    v.mission.handle(_msg(GCS.mission_request_list_encode(v.sysid, 1, 0)), 0.0)
    (count,) = sent
    for seq in range(count.count):
        v.mission.handle(_msg(GCS.mission_request_int_encode(v.sysid, 1, seq, 0)), 0.0)
    return sent[1:]


def _fly(v: SimVehicle, seconds: float) -> list[int]:
    """Step unpaced for seconds of sim time; the MISSION_ITEM_REACHED seqs in order."""
    reached: list[int] = []
    for _ in range(int(seconds / v.dt)):
        v.step()
        reached += v.autopilot.reached
        v.autopilot.reached.clear()
    return reached


# ---- modes ------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("mode", "number"),
    [
        (FlightMode.MANUAL, 0),
        (FlightMode.AUTO, 10),
        (FlightMode.RTL, 11),
        (FlightMode.LOITER, 12),
        (FlightMode.TAKEOFF, 13),
        (FlightMode.GUIDED, 15),
    ],
)
def test_arduplane_mode_numbers_both_ways(mode, number):
    assert APM.custom_mode(mode) == number
    if mode is not FlightMode.MANUAL:  # the sim has no pilot for MANUAL
        assert APM.decode_custom_mode(number) is mode
        assert APM.decode_do_set_mode(FLAG_CUSTOM, number, 0) is mode
        assert APM.decode_set_mode(FLAG_CUSTOM, number) is mode


def test_arduplane_odd_numbers():
    assert APM.decode_custom_mode(1) is FlightMode.LOITER  # CIRCLE
    assert APM.custom_mode(FlightMode.LAND) == 26  # ArduPlane 4.6 AUTOLAND
    assert APM.decode_custom_mode(26) is FlightMode.LAND
    assert APM.decode_custom_mode(5) is None  # FBWA needs a pilot
    assert APM.decode_do_set_mode(0, 10, 0) is None  # no custom flag: not a mode change


@pytest.mark.parametrize(
    ("mode", "main", "sub", "packed"),
    [
        (FlightMode.AUTO, 4, 4, 0x04040000),
        (FlightMode.LOITER, 4, 3, 0x03040000),
        (FlightMode.RTL, 4, 5, 0x05040000),
        (FlightMode.TAKEOFF, 4, 2, 0x02040000),
        (FlightMode.LAND, 4, 6, 0x06040000),
    ],
)
def test_px4_packed_modes_both_ways(mode, main, sub, packed):
    assert PX4.custom_mode(mode) == packed == pack(main, sub)
    assert unpack(packed) == (main, sub)
    assert PX4.decode_custom_mode(packed) is mode
    assert PX4.decode_set_mode(FLAG_CUSTOM, packed) is mode
    # DO_SET_MODE: param1 base mode, param2 main, param3 sub (MAVSDK adds SAFETY_ARMED)
    assert PX4.decode_do_set_mode(FLAG_CUSTOM | FLAG_ARMED, main, sub) is mode


def test_px4_other_modes_and_base_flags():
    assert PX4.custom_mode(FlightMode.GUIDED) == 0x03040000  # reposition flies in Hold
    assert PX4.custom_mode(FlightMode.MANUAL) == 1 << 16
    assert PX4.decode_custom_mode(pack(6)) is None  # OFFBOARD
    assert PX4.decode_do_set_mode(4, 0, 0) is FlightMode.AUTO  # MAV_MODE_FLAG_AUTO_ENABLED
    assert PX4.mode_name(FlightMode.AUTO) == "AUTO.MISSION"
    assert PX4.base_mode(FlightMode.AUTO, True) == 1 | 4 | 8 | 16 | 128
    assert APM.base_mode(FlightMode.AUTO, False) & 4 == 0  # ArduPlane never sets AUTO_ENABLED


def test_dialect_by_name():
    assert dialect_for("px4").autopilot == 12
    assert dialect_for("ardupilot", True).autopilot == 3
    assert dialect_for("ardupilot", True).home_at_zero
    with pytest.raises(ValueError, match="unknown autopilot 'inav'"):
        dialect_for("inav")


# ---- missions ---------------------------------------------------------------------------------
def test_ardupilot_replaces_item_0_with_home_on_upload_and_download(make):
    v = make(APM)
    home = (v.home_latlon, v.home_alt)
    assert len(v.mission.lists[0]) == 1  # an empty ArduPilot mission still holds home
    _upload(v, [(-5000, -5000), (800, 0), (800, 800)])
    got = _download(v)
    assert [m.seq for m in got] == [0, 1, 2]
    h = got[0]
    assert (h.command, h.frame) == (it.NAV_WAYPOINT, it.FRAME_GLOBAL)
    assert (h.x, h.y) == (round(home[0][0] * 1e7), round(home[0][1] * 1e7))
    assert h.z == pytest.approx(home[1])
    assert v.autopilot.mission[0].x == h.x  # what the autopilot holds is what downloads


def test_ardupilot_still_checks_item_0_before_replacing_it(make):
    v = make(APM)
    v.mission.handle(_msg(GCS.mission_count_encode(v.sysid, 1, 2, 0)), 0.0)
    bad = GCS.mission_item_int_encode(v.sysid, 1, 0, 6, 31000, 1, 1, 0, 0, 0, 0, 0, 0, 0.0, 0)
    v.mission.handle(_msg(bad), 0.0)  # AP_Mission converts every item, item 0 too
    assert v.mission.upload is None and v.mission.stats.uploads_failed == 1
    assert len(v.mission.lists[0]) == 1  # still home only


def test_ardupilot_auto_starts_at_1_and_never_flies_item_0(make):
    v = make(APM)
    _upload(v, [(-3000, 0), (700, 0), (700, 700)])
    ap = v.autopilot
    assert ap.set_mode(FlightMode.AUTO) and ap.current == 1
    reached = _fly(v, 120.0)
    assert reached[:2] == [1, 2] and 0 not in reached
    # ArduPlane's end of mission: "Mission complete, changing mode to RTL"
    assert ap.complete and ap.mode is FlightMode.RTL
    c = APM.mission_current(len(ap.mission), ap.current, ap.complete, ap.in_mission_mode)
    assert (c.seq, c.total, c.state) == (2, 2, MISSION_STATE_COMPLETE)  # total leaves out home


def test_px4_flies_item_0_first_and_loiters_in_mission_at_the_end(make):
    v = make(PX4)
    _upload(v, [(700, 0), (700, 700)])
    ap = v.autopilot
    assert ap.set_mode(FlightMode.AUTO) and ap.current == 0
    assert _fly(v, 120.0)[:2] == [0, 1]
    assert ap.complete and ap.mode is FlightMode.AUTO
    c = PX4.mission_current(len(ap.mission), ap.current, ap.complete, ap.in_mission_mode)
    assert (c.seq, c.total, c.state) == (2, 2, MISSION_STATE_COMPLETE)


def test_ardupilot_set_current_0_means_1_and_home_alone_is_no_mission(make):
    v = make(APM)
    ap = v.autopilot
    assert not ap.set_mode(FlightMode.AUTO) and not ap.set_current(0)  # only home
    c = APM.mission_current(len(ap.mission), ap.current, ap.complete, False)
    assert c.state == MISSION_STATE_NO_MISSION and c.total == 0
    _upload(v, [(0, 0), (900, 0), (900, 900)])
    assert ap.set_current(2) and ap.current == 2
    assert ap.set_current(0) and ap.current == 1  # AP_Mission: 0 restarts at 1
    assert not ap.set_current(3)
    assert PX4.set_current_seq(0, 3) == 0 and APM.set_current_seq(0, 3) == 1


def test_mission_current_while_flying(make):
    v = make(APM)
    _upload(v, [(0, 0), (900, 0), (900, 900)])
    v.autopilot.set_mode(FlightMode.AUTO)
    c = APM.mission_current(3, 1, False, True)
    assert (c.seq, c.total, c.state, c.in_mission_mode) == (1, 2, MISSION_STATE_ACTIVE, 1)
    legacy = ArduPilotDialect(home_at_zero=False).mission_current(3, 3, True, True)
    assert (legacy.seq, legacy.total) == (3, 3)  # the sim's earlier convention


def test_do_jump_repeats_and_never_jumps_to_home(make):
    v = make(APM)
    lat, lon = v.frame.to_latlon(500, 0)
    wp = it.Item(1, 6, 16, 0, 1, 0, 30, 0, 0, round(lat * 1e7), round(lon * 1e7), 0.0, 0)
    jump = it.Item(2, 6, it.DO_JUMP, 0, 1, 0, 2, 0, 0, 0, 0, 0.0, 0)  # to "0", twice
    last = it.Item(3, 6, 16, 0, 1, 0, 30, 0, 0, round(lat * 1e7), round(lon * 1e7), 0.0, 0)
    ap = v.autopilot
    ap.set_mission([v.home_item(), wp, jump, last])
    ap.set_mode(FlightMode.AUTO)
    seen = []
    for _ in range(20):  # standing on the waypoint: every call reaches the current item
        ap._auto((500.0, 0.0), (22.0, 0.0))
        seen += ap.reached
        ap.reached.clear()
        if ap.complete:
            break
    assert seen == [1, 2, 1, 2, 1, 2, 3]  # jumped twice (param2), to item 1 not home


def test_px4_mission_start_arms_and_takes_param1_as_first_item(make):
    v = make(PX4)
    _upload(v, [(700, 0), (700, 700), (0, 700)])
    ap = v.autopilot
    ap.armed = False
    assert PX4.mission_start(ap, 1.0)
    assert ap.armed and ap.mode is FlightMode.AUTO and ap.current == 1
    empty = make(PX4)
    assert not PX4.mission_start(empty.autopilot, 0.0)  # no mission: denied


# ---- parameters and the actions they decide ---------------------------------------------------
def test_px4_parameter_names_and_meanings(make):
    v = make(PX4)
    p = v.params
    for name in ("NAV_DLL_ACT", "COM_DL_LOSS_T", "GF_ACTION", "RTL_RETURN_ALT", "NAV_ACC_RAD"):
        assert name in p
    assert "FS_LONG_ACTN" not in p and "FENCE_ACTION" not in p
    assert PX4.gcs_loss(p) is None  # NAV_DLL_ACT 0: disabled
    assert p.set("NAV_DLL_ACT", 2)
    assert PX4.gcs_loss(p) == p["COM_DL_LOSS_T"]
    assert PX4.gcs_loss_action(p, FlightMode.AUTO) is FlightMode.RTL
    assert p.set("NAV_DLL_ACT", 1) and PX4.gcs_loss_action(p, FlightMode.AUTO) is FlightMode.LOITER
    assert PX4.gcs_loss_action(p, FlightMode.RTL) is None  # a return is not turned into a hold
    assert p.set("GF_ACTION", 3) and PX4.fence_action(p).mode is FlightMode.RTL
    assert p.set("GF_ACTION", 5) and PX4.fence_action(p).mode is FlightMode.LAND
    assert not p.set("GF_ACTION", 4)  # terminate is not simulated: refused
    assert p.set("GF_ACTION", 1) and PX4.fence_action(p) is None  # warning only
    assert p.set("RTL_RETURN_ALT", 100)
    assert PX4.rtl_altitude(p, 10.0, 50.0) == 110.0 and PX4.rtl_altitude(p, 10.0, 300.0) == 300.0


def test_arduplane_parameter_meanings(make):
    p = make(APM).params
    assert APM.gcs_loss(p) is None  # FS_GCS_ENABL 0
    assert p.set("FS_GCS_ENABL", 1) and APM.gcs_loss(p) == p["FS_LONG_TIMEOUT"]
    assert APM.gcs_loss_action(p, FlightMode.AUTO) is None  # FS_LONG_ACTN 0: AUTO continues
    assert APM.gcs_loss_action(p, FlightMode.LOITER) is FlightMode.RTL
    assert p.set("FS_LONG_ACTN", 1) and APM.gcs_loss_action(p, FlightMode.AUTO) is FlightMode.RTL
    assert APM.fence_action(p) is None  # FENCE_ACTION 0: report only
    assert p.set("FENCE_ACTION", 1) and APM.fence_action(p).mode is FlightMode.RTL
    assert p.set("FENCE_ACTION", 6) and APM.fence_action(p).to_return_point
    assert not p.set("FENCE_ACTION", 3)
    assert APM.rtl_altitude(p, 10.0, 250.0) == 250.0  # RTL_ALTITUDE -1: keep altitude


def test_px4_gcs_loss_returns_home_through_the_vehicle(make):
    v = make(PX4)
    _upload(v, [(3000, 0), (3000, 3000)])
    v.autopilot.set_mode(FlightMode.AUTO)
    v.params.set("NAV_DLL_ACT", 2)
    v.gcs_heard = 100.0
    v._check_gcs_loss(100.0 + v.params["COM_DL_LOSS_T"] - 1)
    assert v.autopilot.mode is FlightMode.AUTO
    v._check_gcs_loss(100.0 + v.params["COM_DL_LOSS_T"] + 1)
    assert v.gcs_failsafe and v.autopilot.mode is FlightMode.RTL


def _fence_around(v: SimVehicle, half: float, command: int, ret=None) -> list[it.Item]:
    corners = [(-half, -half), (-half, half), (half, half), (half, -half)]
    out = []
    for seq, (n, e) in enumerate(corners):
        lat, lon = v.frame.to_latlon(n, e)
        out.append(
            it.Item(seq, 6, command, 0, 1, 4, 0, 0, 0, round(lat * 1e7), round(lon * 1e7), 0, 1)
        )
    if ret is not None:
        lat, lon = v.frame.to_latlon(*ret)
        out.append(
            it.Item(4, 6, it.FENCE_RETURN_POINT, 0, 1, 0, 0, 0, 0, round(lat * 1e7),
                    round(lon * 1e7), 0, 1)
        )  # fmt: skip
    return out


def test_px4_breach_with_gf_action_3_returns_home(make):
    v = make(PX4)
    v.params.set("GF_ACTION", 3)
    v.fence.load(_fence_around(v, 3000.0, it.FENCE_POLYGON_EXCLUSION, ret=(2000.0, 2000.0)))
    for _ in range(6):
        v.step()
    assert v.fence.breached and v.autopilot.mode is FlightMode.RTL
    assert v.autopilot.orbit.centre == (0.0, 0.0)  # home, not the fence return point


def test_arduplane_breach_with_fence_action_6_flies_to_the_return_point(make):
    v = make(APM)
    v.params.set("FENCE_ACTION", 6)
    v.fence.load(_fence_around(v, 3000.0, it.FENCE_POLYGON_EXCLUSION, ret=(2000.0, 2000.0)))
    for _ in range(6):
        v.step()
    ap = v.autopilot
    assert ap.mode is FlightMode.GUIDED
    assert ap.guided_target.centre == pytest.approx((2000.0, 2000.0), abs=1.0)


def test_identity_per_dialect(make):
    from sim import telemetry as tm

    for dialect, autopilot, custom in ((APM, 3, 12), (PX4, 12, 0x03040000)):
        v = make(dialect)
        hb = tm.build(v, tm.HEARTBEAT)
        assert (hb.autopilot, hb.custom_mode, hb.type) == (autopilot, custom, 1)
        version = tm.build(v, tm.AUTOPILOT_VERSION)
        assert version.flight_sw_version == dialect.flight_sw_version
        assert version.capabilities & mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT


# ---- choosing the dialect ---------------------------------------------------------------------
def test_autopilot_options_on_gcs_fly_and_gcs_sim_and_python_m_sim(tmp_path, capsys):
    from gcs.cli import make_parser
    from sim.runner import build_parser, main

    p = make_parser()
    assert p.parse_args(["fly", "x.xml", "--autopilot", "px4"]).autopilot == "px4"
    assert p.parse_args(["sim", "x.xml", "--autopilot", "ardupilot"]).autopilot == "ardupilot"
    assert p.parse_args(["fly", "x.xml"]).autopilot is None  # each vehicle's own
    assert build_parser().parse_args(["--vehicle", "a", "--autopilot", "px4"]).autopilot == "px4"
    with pytest.raises(SystemExit) as bad:
        main(["--vehicle", "a.toml", "--autopilot", "inav"])
    assert bad.value.code == 2 and "inav" in capsys.readouterr().err


def test_the_vehicle_toml_chooses_the_dialect():
    spec = vehicles.spec.replace(vehicles.default_spec(5), autopilot="px4")
    v = SimVehicle(spec, gcs_port=9)
    try:
        assert isinstance(v.dialect, Px4Dialect) and "NAV_DLL_ACT" in v.params
    finally:
        v.close()
