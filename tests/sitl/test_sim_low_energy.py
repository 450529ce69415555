"""The low-energy failsafe over MAVLink: a pymavlink ground station starts an ArduPilot-dialect
and a PX4-dialect aircraft with fuel just above the TOML's low_energy_pct on a mission flying away
from home. The fuel (JSBSim's) runs down to the threshold: the autopilot warns in its own words,
switches to RTL (HEARTBEAT custom_mode in its own numbering), flies home, and at its next level
(ArduPilot critical, PX4 emergency) lands there and disarms."""

from __future__ import annotations

import dataclasses
import math

import pytest
from test_sim_client import Gcs

import vehicles
from sim.geo import LocalFrame
from sim.modes import FlightMode
from sim.runner import SimRunner

LOW_PCT = 20.0
START_PCT = 20.5  # about two minutes of cruise above the threshold
SPEEDUP = 60.0
FLAG_ARMED = 128
MAV_LANDED_STATE_ON_GROUND = 1
WARNING = {
    "ardupilot": "Battery 1 is low",
    "px4": "Critical battery level!, executing RTL",
}
NEXT_LEVEL = {"ardupilot": "Battery 1 is critical", "px4": "Dangerous battery level!, landing"}


def _set(gcs: Gcs, name: str, value: float) -> None:
    gcs.send(gcs.mav.param_set_encode(gcs.target, 1, name.encode(), value, 9))
    pv = gcs.wait("PARAM_VALUE", 3.0, lambda m: m.param_id == name)
    assert pv is not None and pv.param_value == pytest.approx(value, rel=1e-6), name


def _home_distance(gcs: Gcs, frame: LocalFrame) -> float:
    g = gcs.wait("GLOBAL_POSITION_INT", 3.0)
    assert g is not None
    n, e = frame.to_ne(g.lat / 1e7, g.lon / 1e7)
    return math.hypot(n, e)


@pytest.mark.timeout(120)
@pytest.mark.parametrize("autopilot", ["ardupilot", "px4"])
def test_low_fuel_returns_home_and_lands(autopilot):
    base = vehicles.default_spec(6)
    spec = dataclasses.replace(
        base,
        autopilot=autopilot,
        low_energy_pct=LOW_PCT,
        initial=dataclasses.replace(base.initial, energy_pct=START_PCT),
    )
    gcs = Gcs()
    runner = SimRunner([spec], gcs_port=gcs.port, speedup=SPEEDUP)
    runner.start()
    try:
        gcs.connect()
        v = runner.vehicles[0]
        dialect = v.dialect  # its HEARTBEAT numbers and whether item 0 is home
        assert dialect.name == autopilot
        frame = LocalFrame(spec.initial.lat_deg, spec.initial.lon_deg)
        far = [frame.to_latlon(20000.0 * k, 0.0) for k in (1, 2)]
        # 200 m above home, the ground under the start: a 100 m climb from the start altitude
        items = [(6, 16, 0, 30, 0, float("nan"), lat, lon, 200.0) for lat, lon in far]
        if dialect.home_at_zero:
            items.insert(0, (0, 16, 0, 0, 0, 0, *frame.to_latlon(0.0, 0.0), 100.0))
        assert gcs.upload(items) == 0
        assert gcs.command(300, 0, 0) == 0  # MAV_CMD_MISSION_START
        hb = gcs.wait("HEARTBEAT", 5.0, lambda m: m.get_srcComponent() == 1)
        assert hb is not None and dialect.decode_custom_mode(hb.custom_mode) == FlightMode.AUTO

        # The fuel reaches the threshold: one warning, and RTL in the autopilot's own numbers.
        warned = gcs.wait("STATUSTEXT", 30.0, lambda m: m.text.startswith(WARNING[autopilot]))
        assert warned is not None, "no low-energy warning"
        remaining = gcs.wait("BATTERY_STATUS", 3.0)
        assert remaining is not None and remaining.battery_remaining <= LOW_PCT
        rtl = gcs.wait(
            "HEARTBEAT",
            5.0,
            lambda m: dialect.decode_custom_mode(m.custom_mode) == FlightMode.RTL,
        )
        assert rtl is not None, "no RTL"
        turned_at = _home_distance(gcs, frame)
        assert turned_at > 1000.0  # it was out on the mission

        # It flies home.
        radius = v.autopilot.loiter_radius()
        for _ in range(400):
            if _home_distance(gcs, frame) < 1.5 * radius:
                break
        else:
            pytest.fail("never came home")

        # Bring the next level near (a GCS may set the thresholds): it lands at home, disarmed.
        if autopilot == "ardupilot":
            _set(gcs, "BATT_CRT_MAH", round(v.energy.remaining_ml() - 30.0))
        else:
            _set(gcs, "BAT_EMERGEN_THR", v.energy.remaining_pct() / 100.0 - 0.001)
        nxt = gcs.wait("STATUSTEXT", 30.0, lambda m: m.text.startswith(NEXT_LEVEL[autopilot]))
        assert nxt is not None, "no second-level failsafe"
        gcs.send(gcs.mav.command_long_encode(gcs.target, 1, 511, 0, 245, 200000, 0, 0, 0, 0, 0))
        landed = gcs.wait(
            "EXTENDED_SYS_STATE",
            60.0,
            lambda m: m.landed_state == MAV_LANDED_STATE_ON_GROUND,
        )
        assert landed is not None, "never landed"
        assert _home_distance(gcs, frame) < 400.0
        disarmed = gcs.wait(
            "HEARTBEAT",
            30.0,
            lambda m: m.get_srcComponent() == 1 and not m.base_mode & FLAG_ARMED,
        )
        assert disarmed is not None, "not disarmed after landing"
        assert v.energy.remaining_pct() > 0.0  # down before the fuel was gone
        texts = [m.text for m in gcs.log if m.get_type() == "STATUSTEXT"]
        assert sum(t.startswith(WARNING[autopilot]) for t in texts) == 1  # reported once
    finally:
        runner.stop()
        gcs.close()
