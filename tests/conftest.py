"""Shared test fixtures: where the shared scenarios live."""

import os
from pathlib import Path

import pytest

os.environ.setdefault("MAVLINK20", "1")

ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared"
SCENARIOS = SHARED / "scenarios"
MDM_DIR = SHARED / "reference" / "lmcp"


@pytest.fixture
def scenarios_dir() -> Path:
    if not SCENARIOS.is_dir():
        pytest.fail(f"shared scenarios not found at {SCENARIOS}")
    return SCENARIOS
