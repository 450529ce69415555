"""Wind in the sim, flown: a TOML wind and `gcs sim --wind` reach JSBSim and the WIND message,
and 05_AssignTasks flown through the whole gcs in a 10 m/s crosswind completes every task,
with ground speed and airspeed in the telemetry differing as the wind says and the track held
on its straight legs."""

from __future__ import annotations

import json
import math
import statistics
from dataclasses import replace

import pytest
from test_sim_client import Gcs

import vehicles
from gcs.fly_command import fly_scenario, summary_table
from services.scenario import load_scenario
from sim.runner import SimRunner
from tests.conftest import SCENARIOS
from tools.bench.wind import station_errors

ASSIGN = SCENARIOS / "openuxas/05_AssignTasks/AssignTasks_cfg.xml"
FROM_DEG, SPEED = 0.0, 10.0  # from the north: across the long east-west transit legs
#: Straight-leg cross-track bound. The flight is not the same twice (the plan reaches each
#: aircraft at a slightly different sim time, so it starts its legs from elsewhere): over runs
#: of this test at 250x, 10 m/s, the mean was 0.07-2.5 m and the max 13-38 m, the largest just
#: after a turn flown downwind; calm, max 1.8 m, mean 0.05 m (tools/bench/wind.py). The bounds
#: are about twice the worst seen; an autopilot that did not hold its track in a 10 m/s
#: crosswind would drift hundreds of metres off its legs.
XT_MAX_M, XT_MEAN_M = 80.0, 5.0


def test_toml_wind_reaches_jsbsim_and_the_wind_message():
    gcs = Gcs()
    spec = replace(vehicles.default_spec(3), wind_from_deg=270.0, wind_speed_mps=8.0)
    runner = SimRunner([spec], gcs_port=gcs.port, speedup=20.0)
    runner.start()
    try:
        gcs.connect()
        wind = gcs.wait("WIND", 10.0)
        assert wind is not None, "no WIND message"
        assert wind.direction == pytest.approx(270.0) and wind.speed == pytest.approx(8.0)
        hud = gcs.wait("VFR_HUD", 10.0, cond=lambda m: abs(m.groundspeed - m.airspeed) > 2.0)
        assert hud is not None, "ground speed never differed from airspeed in an 8 m/s wind"
    finally:
        runner.stop()
        gcs.close()
    fdm = runner.vehicles[0].fdm.fdm
    assert fdm["atmosphere/wind-east-fps"] * 0.3048 == pytest.approx(8.0)  # blows toward east


@pytest.mark.timeout(300)
def test_assign_tasks_flown_in_a_10_mps_crosswind_to_every_task(tmp_path):
    log = tmp_path / "bus.jsonl"
    station, ok = fly_scenario(
        load_scenario(ASSIGN),
        speedup=250,
        timeout_s=240,
        log_path=str(log),
        quiet=True,
        wind=(FROM_DEG, SPEED),
    )
    assert ok, summary_table(station)
    p = station.progress
    assert p.assigned and set(p.assigned) <= set(p.completed)
    assert all(rec.uploads and len(rec.uploads) == 1 for rec in station.vehicles.values())

    states = [
        line["msg"]
        for line in map(json.loads, log.read_text().splitlines())
        if line["msg"].get("LmcpType") == "afrl.cmasi.AirVehicleState" and line["from"] == "gcs"
    ]
    assert len(states) > 500
    late = states[len(states) // 10 :]  # past the start, when the first WIND has arrived
    assert all(s["WindSpeed"] == pytest.approx(SPEED, abs=0.01) for s in late)
    assert all(abs((s["WindDirection"] - FROM_DEG + 180) % 360 - 180) < 0.01 for s in late)
    diff = [s["Groundspeed"] - s["Airspeed"] for s in late]
    assert max(diff) > 0.6 * SPEED and min(diff) < -0.6 * SPEED  # tail- and headwind legs
    # The wind triangle: ground velocity = airspeed along the heading + the wind's velocity.
    wn, we = -SPEED * math.cos(math.radians(FROM_DEG)), -SPEED * math.sin(math.radians(FROM_DEG))
    residual = []
    for s in late:
        course, hdg = math.radians(s["Course"]), math.radians(s["Heading"])
        gn, ge = s["Groundspeed"] * math.cos(course), s["Groundspeed"] * math.sin(course)
        an, ae = s["Airspeed"] * math.cos(hdg), s["Airspeed"] * math.sin(hdg)
        residual.append(math.hypot(gn - an - wn, ge - ae - we))
    print(f"wind triangle residual: median {statistics.median(residual):.2f} m/s")
    assert statistics.median(residual) < 1.5

    errors = station_errors(station)
    mean, worst = statistics.fmean(errors), max(errors)
    print(f"straight-leg cross-track in {SPEED:g} m/s: mean {mean:.2f} m, max {worst:.2f} m")
    assert len(errors) > 500
    assert mean < XT_MEAN_M and worst < XT_MAX_M
