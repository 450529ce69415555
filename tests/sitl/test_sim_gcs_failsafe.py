"""The sim's GCS-loss failsafe (ArduPlane FS_GCS_ENABL / FS_LONG_TIMEOUT / FS_LONG_ACTN): a
pymavlink ground station heartbeats, starts a mission, then falls silent; after FS_LONG_TIMEOUT
wall seconds the vehicle RTLs (action 1) or flies on (action 0), or does nothing with the failsafe
off; heartbeats again clear it."""

from __future__ import annotations

import time

import pytest
from test_sim_client import Gcs, square

import vehicles
from sim.runner import SimRunner

TIMEOUT_S = 2.0
MODE_AUTO, MODE_RTL = 10, 11


def _heartbeat(gcs: Gcs, seconds: float) -> None:
    """HEARTBEAT as a GCS (MAV_TYPE_GCS) at 5 Hz for ``seconds``, reading as it goes."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        gcs.send(gcs.mav.heartbeat_encode(6, 8, 0, 0, 4))
        gcs.recv(0.2)


def _set(gcs: Gcs, name: str, value: float) -> None:
    gcs.send(gcs.mav.param_set_encode(gcs.target, 1, name.encode(), value, 9))
    pv = gcs.wait("PARAM_VALUE", 3.0, lambda m: m.param_id == name)
    assert pv is not None and pv.param_value == value, name


def _mode(gcs: Gcs) -> int:
    hb = gcs.wait("HEARTBEAT", 3.0, lambda m: m.get_srcComponent() == 1)
    assert hb is not None
    return hb.custom_mode


@pytest.mark.timeout(40)
@pytest.mark.parametrize(
    ("enabled", "action", "mode_after"),
    [(1, 1, MODE_RTL), (1, 0, MODE_AUTO), (0, 1, MODE_AUTO)],
    ids=["rtl", "continue", "off"],
)
def test_gcs_loss_failsafe_rtl_or_continue_after_the_timeout(enabled, action, mode_after):
    gcs = Gcs()
    runner = SimRunner([vehicles.default_spec(4)], gcs_port=gcs.port, speedup=5.0)
    runner.start()
    try:
        gcs.connect()
        _heartbeat(gcs, 0.4)
        for name, value in (
            ("FS_GCS_ENABL", enabled),
            ("FS_LONG_TIMEOUT", TIMEOUT_S),
            ("FS_LONG_ACTN", action),
        ):
            _set(gcs, name, value)
        init = runner.vehicles[0].spec.initial
        assert gcs.upload(square(6, init.lat_deg, init.lon_deg, side_m=20000.0)) == 0
        assert gcs.command(400, 1) == 0  # arm
        assert gcs.command(300, 0, 0) == 0  # MAV_CMD_MISSION_START
        _heartbeat(gcs, 1.0)
        assert _mode(gcs) == MODE_AUTO
        silent_from = time.monotonic()
        text = gcs.wait("STATUSTEXT", TIMEOUT_S + 2.0, lambda m: m.text.startswith("GCS failsafe:"))
        if enabled:
            assert text is not None, "no failsafe"
            took = time.monotonic() - silent_from
            assert TIMEOUT_S - 0.3 < took < TIMEOUT_S + 1.0, took
            assert ("RTL" in text.text) == (action == 1)
        else:
            assert text is None
        assert _mode(gcs) == mode_after
        assert runner.vehicles[0].gcs_failsafe == bool(enabled)
        _heartbeat(gcs, 0.6)
        assert not runner.vehicles[0].gcs_failsafe
        if enabled:
            assert any(
                m.get_type() == "STATUSTEXT" and m.text == "GCS failsafe cleared" for m in gcs.log
            )
        assert _mode(gcs) == mode_after  # clearing does not change the mode back
    finally:
        runner.stop()
        gcs.close()
