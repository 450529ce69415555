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


@pytest.fixture(autouse=True)
def _work_in_tmp(request, tmp_path, monkeypatch):
    """Unit and scenario tests run the CLI, which writes a cfg's AutomationDiagrams into the
    working folder (as OpenUxAS writes into its work folder): keep them out of the repository."""
    if request.path.parent.name in ("unit", "scenarios"):
        monkeypatch.chdir(tmp_path)
