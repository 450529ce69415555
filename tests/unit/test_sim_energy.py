"""sim.energy and sim.failsafes: the JSBSim fuel is the reported energy, the TOML threshold maps
onto each autopilot's battery-failsafe parameters, each level acts once, and an aircraft out of
fuel glides instead of stalling."""

from __future__ import annotations

import dataclasses
import socket

import pytest

import vehicles
from sim import failsafes as fs
from sim import items as it
from sim import telemetry as tm
from sim.energy import EnergyModel
from sim.failsafes import Action, EnergyWatch, Level
from sim.fdm import FlightModel
from sim.params import Params
from vehicles import VehicleError

LAT, LON = 25.185516, -80.860984


@pytest.fixture
def sink():
    """A UDP socket standing in for the ground station (the vehicle's telemetry goes there)."""
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    yield s.getsockname()[1]
    s.close()


def _vehicle(
    port: int, autopilot: str = "ardupilot", energy_pct: float = 100.0, alt_m=100.0, **spec_kw
):
    from sim.vehicle import SimVehicle

    spec = vehicles.default_spec(1)
    init = dataclasses.replace(spec.initial, energy_pct=energy_pct, alt_m=alt_m)
    spec = dataclasses.replace(spec, autopilot=autopilot, initial=init, **spec_kw)
    v = SimVehicle(spec, gcs_port=port)
    texts: list[tuple[int, str]] = []
    v.statustext = lambda text, severity=6: texts.append((severity, text))
    return v, texts


# ---- the fuel is the energy ---------------------------------------------------------------------
def test_fuel_percent_follows_jsbsim_fuel():
    fm = FlightModel("J3Cub", LAT, LON, 100.0, 0.0, 22.0, rate_hz=60.0)
    e = EnergyModel(fm.fdm, 40.0)
    assert e.capacity_lbs == pytest.approx(75.0)  # J3Cub.xml: one 75 lb tank
    assert e.remaining_pct() == pytest.approx(40.0)
    assert e.capacity_ml() == pytest.approx(75.0 / 6.6 * 3785.411784, rel=1e-6)
    fm.step(60 * 120)  # two minutes of cruise
    jsbsim_lbs = fm.fdm["propulsion/tank[0]/contents-lbs"]
    assert e.remaining_pct() == pytest.approx(100.0 * jsbsim_lbs / 75.0)
    burnt = 30.0 - jsbsim_lbs
    assert 0.2 < burnt < 0.6  # ~9 lb/h at cruise: the engine really burns it
    assert e.consumed_ml() == pytest.approx(burnt / 6.6 * 3785.411784, rel=1e-6)
    assert 3.0 < e.current() < 8.0  # L/h
    assert e.burn_pct_per_s() == pytest.approx(100.0 * e.flow_lbs_per_s() / 75.0)
    assert e.engine_running() and not e.fuel_out


def test_energy_pct_bounds():
    fm = FlightModel("J3Cub", LAT, LON, 100.0, 0.0, 22.0, rate_hz=60.0)
    with pytest.raises(ValueError, match="energy_pct 0 outside"):
        EnergyModel(fm.fdm, 0.0)
    for bad in (0.0, 100.5, float("nan")):
        data = {"id": 1, "initial": {"lat_deg": LAT, "lon_deg": LON, "alt_m": 100.0}}
        data["initial"]["energy_pct"] = bad
        with pytest.raises(VehicleError, match="energy_pct") as err:
            vehicles.from_mapping(data, "v.toml")
        assert "\n" not in str(err.value)


def test_energy_pct_round_trips_through_toml():
    import tomllib

    spec = vehicles.default_spec(3)
    spec = dataclasses.replace(spec, initial=dataclasses.replace(spec.initial, energy_pct=21.5))
    again = vehicles.from_mapping(tomllib.loads(vehicles.to_toml(spec)))
    assert again.initial.energy_pct == 21.5


def test_telemetry_reports_the_fuel(sink):
    v, _ = _vehicle(sink, energy_pct=55.5)
    try:
        for _ in range(30 * 10):
            v.step()
        sys_status = tm.build(v, tm.SYS_STATUS)
        battery = tm.build(v, tm.BATTERY_STATUS)
        assert sys_status.battery_remaining == int(v.energy.remaining_pct()) == 55
        assert battery.battery_remaining == 55 and battery.voltages[0] == 1000
        assert battery.current_battery == int(v.energy.current() * 100) > 0
        assert battery.current_consumed == int(v.energy.consumed_ml()) > 0
        assert v.params["BATT_CAPACITY"] == round(v.energy.capacity_ml())
    finally:
        v.close()


# ---- the thresholds, per autopilot --------------------------------------------------------------
def test_ardupilot_thresholds_from_the_toml():
    p = Params(fs.ardupilot_params(20.0, 40000.0))
    assert p["BATT_MONITOR"] == 11 and p["BATT_CAPACITY"] == 40000
    assert p["BATT_LOW_MAH"] == 8000 and p["BATT_CRT_MAH"] == 4000
    assert p["BATT_FS_LOW_ACT"] == fs.AP_RTL and p["BATT_FS_CRT_ACT"] == fs.AP_AUTOLAND_OR_RTL
    assert fs.ardupilot_level(p, 8001.0) == Level.NONE
    assert fs.ardupilot_level(p, 7999.0) == Level.LOW
    assert fs.ardupilot_level(p, 3999.0) == Level.CRITICAL
    p.set("BATT_LOW_MAH", 0.0)  # 0 disables the low check, as on ArduPilot
    assert fs.ardupilot_level(p, 5000.0) == Level.NONE
    low = fs.ardupilot_reaction(p, Level.LOW, 31999.6, 1.0)
    assert low.text == "Battery 1 is low 1.00V used 32000 mAh" and low.action == Action.RTL
    crt = fs.ardupilot_reaction(p, Level.CRITICAL, 36000.0, 1.0)
    assert crt.text.startswith("Battery 1 is critical") and crt.action == Action.LAND_HOME
    p.set("BATT_FS_CRT_ACT", 2.0)  # Land: the mission's landing sequence, else RTL
    assert fs.ardupilot_reaction(p, Level.CRITICAL, 0, 1.0).action == Action.LAND_SEQUENCE


def test_px4_thresholds_from_the_toml():
    p = Params(fs.px4_params(20.0))
    assert p["BAT_CRIT_THR"] == pytest.approx(0.2)
    assert p["BAT_EMERGEN_THR"] == pytest.approx(0.1)
    assert p["BAT_LOW_THR"] == pytest.approx(0.3)
    assert p["COM_LOW_BAT_ACT"] == fs.PX4_RETURN_THEN_LAND
    levels = [fs.px4_level(p, f) for f in (0.31, 0.29, 0.19, 0.09)]
    assert levels == [Level.NONE, Level.LOW, Level.CRITICAL, Level.EMERGENCY]
    reactions = [fs.px4_reaction(p, lv) for lv in levels[1:]]
    assert [r.action for r in reactions] == [Action.NONE, Action.RTL, Action.LAND_HOME]
    assert reactions[0].text == "Low battery level! Return advised"
    assert reactions[1].text == "Critical battery level!, executing RTL"
    assert reactions[2].text == "Dangerous battery level!, landing"
    p.set("COM_LOW_BAT_ACT", fs.PX4_LAND)
    assert fs.px4_reaction(p, Level.CRITICAL).action == Action.LAND_HOME
    p.set("COM_LOW_BAT_ACT", fs.PX4_WARNING)
    assert {fs.px4_reaction(p, lv).action for lv in levels[1:]} == {Action.NONE}
    assert Params(fs.px4_params(90.0))["BAT_LOW_THR"] == pytest.approx(0.95)  # stays below 1


def test_unknown_autopilot_is_refused():
    with pytest.raises(ValueError, match="no energy failsafe for autopilot 'inav'"):
        fs.energy_params("inav", 20.0, 1000.0)
    with pytest.raises(ValueError, match="no energy failsafe"):
        EnergyWatch("inav")


class _Fuel:
    """An energy source whose fuel the test sets."""

    def __init__(self, capacity_ml: float) -> None:
        self.capacity = capacity_ml
        self.pct = 100.0
        self.fuel_out = False

    def remaining_pct(self) -> float:
        return self.pct

    def remaining_ml(self) -> float:
        return self.capacity * self.pct / 100.0

    def consumed_ml(self) -> float:
        return self.capacity - self.remaining_ml()

    def voltage(self) -> float:
        return 1.0


@pytest.mark.parametrize(
    ("autopilot", "expected"),
    [
        ("ardupilot", [(Level.LOW, Action.RTL), (Level.CRITICAL, Action.LAND_HOME)]),
        (
            "px4",
            [
                (Level.LOW, Action.NONE),
                (Level.CRITICAL, Action.RTL),
                (Level.EMERGENCY, Action.LAND_HOME),
            ],
        ),
    ],
)
def test_each_level_fires_once_as_the_fuel_goes_down(autopilot, expected):
    fuel = _Fuel(40000.0)
    params = Params(fs.energy_params(autopilot, 20.0, fuel.capacity))
    watch = EnergyWatch(autopilot)
    seen = []
    for tenth in range(1000, 0, -1):
        fuel.pct = tenth / 10.0
        for r in watch.update(params, fuel):
            seen.append((r.level, r.action, fuel.pct))
        watch.update(params, fuel)  # asking again changes nothing
    assert [(lv, a) for lv, a, _ in seen] == expected
    acted = next(pct for lv, a, pct in seen if a == Action.RTL)
    assert acted == pytest.approx(19.9)  # the RTL comes at the TOML threshold, both autopilots
    fuel.fuel_out = True
    assert watch.fuel_out(fuel) and not watch.fuel_out(fuel)


# ---- fuel exhausted with the failsafe off: glide, do not stall ------------------------------------
@pytest.mark.parametrize("autopilot", ["ardupilot", "px4"])
def test_fuel_out_glides_instead_of_stalling(sink, autopilot):
    v, texts = _vehicle(sink, autopilot, energy_pct=0.03, alt_m=700.0)  # ~10 s of fuel
    try:
        off = {"ardupilot": ("BATT_FS_LOW_ACT", "BATT_FS_CRT_ACT"), "px4": ("COM_LOW_BAT_ACT",)}
        for name in off[autopilot]:
            assert v.params.set(name, 0.0)
        stopped_at = None
        min_airspeed = 99.0
        for _ in range(30 * 600):
            v.step()
            s = v.fdm.state
            if stopped_at is None and v.energy.fuel_out:
                stopped_at = (v.sim_time, s.alt_m)
            elif stopped_at is not None and v.sim_time > stopped_at[0] + 20.0:
                min_airspeed = min(min_airspeed, s.airspeed)
            if s.alt_m - v.fdm.ground_alt_m < 15.0:
                break
        assert stopped_at is not None and not v.energy.engine_running()
        engine_texts = [t for sev, t in texts if sev == fs.SEVERITY_CRITICAL]
        assert engine_texts == [fs.ENGINE_OUT_TEXT[autopilot]]  # said once
        assert isinstance(v.autopilot.ctl, fs.GlideController)
        assert min_airspeed > v.spec.min_speed_mps  # never slowed toward the stall (~17 m/s)
        descent = stopped_at[1] - v.fdm.state.alt_m
        assert descent > 50.0  # it came down rather than holding altitude
    finally:
        v.close()


# ---- the "fell out of the sky after 5.9 h" ------------------------------------------------
@pytest.mark.parametrize("autopilot", ["ardupilot", "px4"])
def test_flying_forever_with_defaults_lands_at_home_before_the_fuel_is_gone(sink, autopilot):
    """Default TOML values, a vehicle left circling: the fuel runs down (started just above
    low_energy_pct so it takes minutes, not hours), the failsafe turns it home, and at the next
    level it lands at home and disarms, with fuel still in the tank."""
    from sim.modes import FlightMode

    v, texts = _vehicle(sink, autopilot, energy_pct=20.3)
    try:
        modes = []
        for _ in range(30 * 6000):  # 100 sim minutes at most
            v.step()
            if not modes or modes[-1] != v.autopilot.mode:
                modes.append(v.autopilot.mode)
            if not v.autopilot.armed:
                break
        assert not v.autopilot.armed, f"still flying after {v.sim_time:.0f} s: {modes}"
        assert modes[:3] == [FlightMode.LOITER, FlightMode.RTL, FlightMode.LAND]
        assert v.autopilot.landed_state == 1  # MAV_LANDED_STATE_ON_GROUND
        s = v.fdm.state
        n, e = v.frame.to_ne(s.lat_deg, s.lon_deg)
        assert (n * n + e * e) ** 0.5 < 300.0  # at home
        assert v.energy.remaining_pct() > 1.0 and v.energy.engine_running()
        actions = [t for _, t in texts if t.startswith(("Battery 1", "Critical", "Dangerous"))]
        assert len(actions) == len(set(actions)) == 2  # each level reported once
    finally:
        v.close()


def _item(seq: int, command: int, lat: float = LAT, lon: float = LON, z: float = 100.0):
    from sim import items as it

    return it.Item(
        seq, it.FRAME_GLOBAL_RELATIVE_ALT_INT, command, 0, 1, 0.0, 0.0, 0.0, 0.0,
        int(round(lat * 1e7)), int(round(lon * 1e7)), z, it.MISSION,
    )  # fmt: skip


def test_ardupilot_land_action_jumps_to_the_landing_sequence_else_rtl(sink):
    from sim.modes import FlightMode

    v, _ = _vehicle(sink)
    try:
        ap = v.autopilot
        far = LAT + 0.05
        with_landing = [
            _item(0, 16, far),
            _item(1, 16, far, LON + 0.05),
            _item(2, it.DO_LAND_START),
            _item(3, it.NAV_LAND, z=0.0),
        ]
        ap.set_mission(with_landing)
        assert ap.set_mode(FlightMode.AUTO) and ap.current == ap.dialect.first_item
        fs.act(v, Action.LAND_SEQUENCE)  # BATT_FS_CRT_ACT = 2: DO_LAND_START, in AUTO
        assert ap.mode == FlightMode.AUTO and ap.current == 2
        ap.set_mission(with_landing[:2])
        assert ap.set_mode(FlightMode.AUTO)
        fs.act(v, Action.LAND_SEQUENCE)  # no landing sequence: RTL, as ArduPlane falls through
        assert ap.mode == FlightMode.RTL
    finally:
        v.close()


def test_a_mode_commanded_during_the_failsafe_holds_until_the_next_level(sink):
    """Both autopilots let a GCS take over after a battery failsafe: the level is not acted on
    again, the next one is."""
    from sim.modes import FlightMode

    v, texts = _vehicle(sink, energy_pct=20.05)
    try:
        ap = v.autopilot
        while ap.mode != FlightMode.RTL:
            v.step()
            assert v.sim_time < 120.0, "no failsafe"
        assert ap.set_mode(FlightMode.LOITER)  # the GCS takes over
        for _ in range(30 * 120):
            v.step()
        assert ap.mode == FlightMode.LOITER
        assert [t for _, t in texts if t.startswith("Battery 1")] == [texts[0][1]]
        assert v.params.set("BATT_CRT_MAH", v.energy.remaining_ml() + 100.0)
        for _ in range(10):
            v.step()
        assert ap.mode == FlightMode.LAND
        assert texts[-1][1].startswith("Battery 1 is critical")
    finally:
        v.close()


@pytest.mark.parametrize("autopilot", ["ardupilot", "px4"])
def test_arming_with_a_low_tank_does_not_rtl_on_the_runway(sink, autopilot):
    v, texts = _vehicle(sink, autopilot, energy_pct=15.0, on_ground=True)
    try:
        ap = v.autopilot
        assert not ap.armed
        for _ in range(30 * 2):
            v.step()
        mode = ap.mode
        ap.armed = True  # what MAV_CMD_COMPONENT_ARM_DISARM does
        for _ in range(30 * 5):
            v.step()
        assert ap.mode == mode and texts == []
        assert v.energy_watch.level >= Level.LOW  # noted while disarmed, not acted on
    finally:
        v.close()
