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


@pytest.fixture(autouse=True, scope="session")
def _work_in_tmp(tmp_path_factory):
    """The tests run in a folder of their own: the CLI writes a cfg's AutomationDiagrams into
    the working folder (as OpenUxAS writes into its work folder), and nothing a test writes
    belongs in the repository. Tests name repository files by absolute path (ROOT)."""
    before = os.getcwd()
    os.chdir(tmp_path_factory.mktemp("cwd"))
    yield
    os.chdir(before)
