"""Fixtures shared by the sim's SITL tests."""

from __future__ import annotations

import pytest
from test_sim_client import Gcs

import vehicles
from sim.runner import SimRunner


@pytest.fixture
def rig():
    """Vehicle 4 at 30x in a background thread, and a pymavlink client connected to it."""
    gcs = Gcs()
    runner = SimRunner([vehicles.default_spec(4)], gcs_port=gcs.port, speedup=30.0)
    runner.start()
    try:
        gcs.connect()
        yield runner, gcs, runner.vehicles[0]
    finally:
        runner.stop()
        gcs.close()
