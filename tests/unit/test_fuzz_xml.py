"""Fuzzing the LMCP XML reader and the cfg loader (issue 7, item 5): random mutations of the
shared scenario files (byte flips, truncation, tag renames, deleted closing tags, inserted junk)
give a valid object or a clear LmcpError / ScenarioError — never another exception, never a
hang. Derandomized, bounded example counts."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from services.messages import LmcpError, LmcpObject, read_xml
from services.scenario import ScenarioError, load_scenario

SHARED = Path("/work/shared/scenarios/openuxas")
MESSAGE_FILES = sorted(p for p in SHARED.glob("*/MessagesToSend/**/*.xml"))
CFG = SHARED / "05_AssignTasks" / "AssignTasks_cfg.xml"
TAG_NAMES = sorted(
    {m.group(1) for p in MESSAGE_FILES for m in re.finditer(rb"<([A-Za-z][\w.]*)", p.read_bytes())}
)
CASES = {"read_xml": 0, "load_scenario": 0}


def _fuzz(examples: int) -> settings:
    return settings(
        max_examples=examples,
        derandomize=True,
        database=None,
        deadline=2000,  # a slow example is a failure: no hang hides behind a big budget
        suppress_health_check=list(HealthCheck),
    )


@st.composite
def mutated(draw: st.DrawFn, data: bytes) -> bytes:
    """One to four random mutations of ``data``."""
    buf = bytearray(data)
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["flip", "truncate", "rename", "unclose", "insert", "repeat"]))
        n = len(buf)
        if n == 0:
            buf += draw(st.binary(min_size=1, max_size=16))
            continue
        at = draw(st.integers(0, n - 1))
        if op == "flip":
            buf[at] ^= 1 << draw(st.integers(0, 7))
        elif op == "truncate":
            del buf[at:]
        elif op == "insert":
            buf[at:at] = draw(st.binary(min_size=1, max_size=16) | st.sampled_from(TAG_NAMES))
        elif op == "repeat":
            end = draw(st.integers(at, min(n, at + 200)))
            buf[at:at] = buf[at:end]
        else:
            pattern = rb"</([\w.]+)>" if op == "unclose" else rb"<(/?)([\w.]+)"
            hits = list(re.finditer(pattern, bytes(buf)))
            if not hits:
                continue
            hit = draw(st.sampled_from(hits))
            if op == "unclose":
                del buf[hit.start() : hit.end()]
            else:
                name = draw(st.sampled_from(TAG_NAMES) | st.from_regex(rb"\A[A-Za-z]\w{0,8}\Z"))
                buf[hit.start(2) : hit.end(2)] = name
    return bytes(buf)


@st.composite
def mutated_message(draw: st.DrawFn) -> bytes:
    path = draw(st.sampled_from(MESSAGE_FILES))
    return draw(mutated(path.read_bytes()))


def test_there_are_shared_message_files_to_mutate():
    assert len(MESSAGE_FILES) >= 30 and len(TAG_NAMES) > 20


@pytest.mark.timeout(120)
@_fuzz(1500)
@given(mutated_message())
def test_mutated_message_files_read_or_raise_lmcp_error(tmp_path: Path, data: bytes):
    CASES["read_xml"] += 1
    path = tmp_path / "mutated.xml"
    path.write_bytes(data)
    try:
        obj = read_xml(path)
    except LmcpError as exc:
        assert str(exc).startswith(str(path)), exc  # names the file
        assert "\n" not in str(exc), exc  # one line
    else:
        assert isinstance(obj, LmcpObject)


@pytest.mark.timeout(120)
@_fuzz(300)
@given(mutated(CFG.read_bytes()))
def test_mutated_cfg_loads_or_raises_scenario_error(tmp_path: Path, data: bytes):
    CASES["load_scenario"] += 1
    run_dir = tmp_path / "run"
    run_dir.mkdir(exist_ok=True)
    messages = tmp_path / "MessagesToSend"
    if not messages.exists():
        messages.symlink_to(CFG.parent / "MessagesToSend", target_is_directory=True)
    cfg = run_dir / "cfg.xml"
    cfg.write_bytes(data)
    try:
        scenario = load_scenario(cfg)
    except ScenarioError as exc:
        assert str(cfg) in str(exc) or "MessagesToSend" in str(exc), exc
        assert "\n" not in str(exc), exc
    else:
        assert scenario.kind in ("cfg", "folder", "amase")


def test_the_fuzz_ran_its_cases():
    """Runs last in this file: every fuzz target above met its example count."""
    if CASES["read_xml"] == 0:
        pytest.skip("run together with the fuzz tests above")
    assert CASES["read_xml"] >= 1000 and CASES["load_scenario"] >= 200


@pytest.mark.parametrize("encoding", ["TTF-8", "UTF-16", "no-such-codec"])
def test_found_by_fuzzing_a_cfg_with_a_bad_declared_encoding_loads_as_utf8(
    tmp_path: Path, encoding: str
):
    """A flipped byte in the XML declaration made the cfg sniffer raise LookupError."""
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (tmp_path / "MessagesToSend").symlink_to(CFG.parent / "MessagesToSend")
    cfg = run_dir / "cfg.xml"
    cfg.write_bytes(
        CFG.read_bytes().replace(b'encoding="UTF-8"', f'encoding="{encoding}"'.encode())
    )
    assert f'encoding="{encoding}"'.encode() in cfg.read_bytes()
    scenario = load_scenario(cfg)
    assert scenario.kind == "cfg" and len(scenario.messages) == 15
