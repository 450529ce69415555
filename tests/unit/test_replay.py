"""``gcs replay LOG``: a bus log fed back through the services gives the same AutomationResponses
(issue 7, item 7)."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import pytest

from gcs.cli import main
from gcs.replay import LogLine, is_input, read_log
from services.assignment.service import (
    SEARCH_CUTS,
    SEARCH_HELPER,
    AssignmentTreeBranchBoundService,
)
from services.assignment.walker import can_fork
from services.messages import cmasi, write_xml
from tests.conftest import SCENARIOS

CFG = SCENARIOS / "openuxas/05_AssignTasks/AssignTasks_cfg.xml"


MESSAGES = CFG.parent / "MessagesToSend"


def _plan(cfg: Path, log: Path, optimal: bool = False) -> list[dict]:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["plan", str(cfg), "--json", "--log", str(log)]) == 0
    plan = json.loads(buf.getvalue())
    responses = plan["AutomationResponses"]
    assert responses and all(r["MissionCommandList"] for r in responses)
    if optimal:  # proven optimal: the wall-time budget did not cut the search
        assert all(a["Optimal"] for a in plan["Assignment"]), plan["Assignment"]
    return responses


@pytest.fixture(scope="module")
def deterministic_cfg(tmp_path_factory) -> Path:
    """05_AssignTasks with a node-limited assignment instead of its wall-time budget (the other
    deterministic control)."""
    root = tmp_path_factory.mktemp("cfg")
    (root / "MessagesToSend").symlink_to(MESSAGES, target_is_directory=True)
    run_dir = root / "run"
    run_dir.mkdir()
    text = CFG.read_text().replace(
        'NumberNodesMaximum="0"', 'NumberNodesMaximum="3000" TimeBudget_ms="0"'
    )
    assert 'TimeBudget_ms="0"' in text
    cfg = run_dir / "cfg.xml"
    cfg.write_text(text)
    return cfg


@pytest.fixture(scope="module")
def planned(tmp_path_factory, deterministic_cfg) -> tuple[Path, list[dict]]:
    """The deterministic 05_AssignTasks planned with --log: the log and its responses."""
    log = tmp_path_factory.mktemp("replay") / "bus.jsonl"
    return log, _plan(deterministic_cfg, log)


@pytest.fixture(scope="module")
def planned_folder(tmp_path_factory) -> tuple[Path, list[dict]]:
    """A message folder (so the default pipeline) of 05's messages with a small request, point
    searches 1 and 2 for vehicles 1 and 2, which the assignment proves optimal at once."""
    folder = tmp_path_factory.mktemp("folder")
    for f in sorted(MESSAGES.glob("*.xml")):
        if not f.name.startswith("AutomationRequest"):
            (folder / f.name).write_bytes(f.read_bytes())
    (folder / "AutomationRequest_Small.xml").write_text(
        write_xml(cmasi.AutomationRequest(EntityList=[1, 2], TaskList=[1, 2], OperatingRegion=10))
    )
    log = tmp_path_factory.mktemp("replay") / "folder.jsonl"
    return log, _plan(folder, log, optimal=True)


@pytest.fixture(scope="module")
def cut_cfg(tmp_path_factory) -> Path:
    """05_AssignTasks with a 5 ms wall-time budget, so its search is cut by the clock."""
    root = tmp_path_factory.mktemp("cut")
    (root / "MessagesToSend").symlink_to(MESSAGES, target_is_directory=True)
    (root / "run").mkdir()
    text = CFG.read_text().replace('NumberNodesMaximum="0"', 'TimeBudget_ms="5"')
    cfg = root / "run" / "cfg.xml"
    cfg.write_text(text)
    return cfg


def _slow_machine(monkeypatch) -> None:
    """The assignment service's clock as on a machine far slower than any real one: every time
    check costs 1 ms."""
    readings = iter(range(10**12))
    clock = lambda: next(readings) * 1e-3  # noqa: E731
    init = AssignmentTreeBranchBoundService.__init__
    monkeypatch.setattr(init, "__defaults__", (*init.__defaults__[:-1], clock))


def test_a_search_cut_by_wall_time_replays_exactly_on_a_slower_machine(
    cut_cfg, tmp_path, capsys, monkeypatch
):
    log = tmp_path / "cut.jsonl"
    responses = _plan(cut_cfg, log)
    cut_lines = [ln for ln in log.read_text().splitlines() if SEARCH_CUTS in ln]
    assert cut_lines, "the 5 ms budget should have cut the search"
    _slow_machine(monkeypatch)
    code, out = _replay_json(capsys, str(log), "--scenario", str(cut_cfg))
    assert code == 0 and out["Reproduced"] is True
    assert out["AutomationResponses"] == responses
    # without the logged cuts, the slower machine's search ends sooner and plans otherwise
    uncut = tmp_path / "uncut.jsonl"
    uncut.write_text(
        "".join(ln + "\n" for ln in log.read_text().splitlines() if SEARCH_CUTS not in ln)
    )
    code, out = _replay_json(capsys, str(uncut), "--scenario", str(cut_cfg))
    assert code == 1 and out["Reproduced"] is False


@pytest.mark.skipif(not can_fork(), reason="needs fork, 2 CPUs and one thread")
def test_a_search_with_a_helper_chain_replays_exactly(cut_cfg, tmp_path, capsys, monkeypatch):
    """On a machine where every time check costs 1 ms, a 400 ms budget leaves the tree
    unfinished, so a forked helper walks a second chain; its logged cuts let the replay walk
    both chains in one process and plan the same."""
    cfg = tmp_path / "cfg.xml"
    cfg.write_text(cut_cfg.read_text().replace('TimeBudget_ms="5"', 'TimeBudget_ms="400"'))
    (tmp_path / "MessagesToSend").symlink_to(MESSAGES, target_is_directory=True)
    _slow_machine(monkeypatch)
    log = tmp_path / "helper.jsonl"
    responses = _plan(cfg, log)
    logged = [json.loads(ln) for ln in log.read_text().splitlines() if SEARCH_HELPER in ln]
    assert len(logged) == 1
    _slow_machine(monkeypatch)
    code, out = _replay_json(capsys, str(log), "--scenario", str(cfg))
    assert code == 0 and out["Reproduced"] is True
    assert out["AutomationResponses"] == responses


def _replay_json(capsys, *argv: str) -> tuple[int, dict]:
    code = main(["replay", *argv, "--json"])
    return code, json.loads(capsys.readouterr().out)


def test_replay_with_the_scenario_cfg_reproduces_the_automation_responses(
    planned, deterministic_cfg, capsys
):
    log, responses = planned
    code, out = _replay_json(capsys, str(log), "--scenario", str(deterministic_cfg))
    assert code == 0
    assert out["Reproduced"] is True
    assert out["AutomationResponses"] == responses
    assert out["LoggedAutomationResponses"] == responses


def test_replay_on_the_default_pipeline_reproduces_a_folder_plan(planned_folder, capsys):
    log, responses = planned_folder
    code, out = _replay_json(capsys, str(log))
    assert code == 0
    assert out["Reproduced"] is True
    assert out["AutomationResponses"] == responses
    assert out["LoggedAutomationResponses"] == responses


def test_replay_text_output(planned_folder, capsys):
    log, _ = planned_folder
    assert main(["replay", str(log)]) == 0
    text = capsys.readouterr().out
    assert "missions for vehicles" in text and "reproduce the log's" in text


def test_a_changed_input_is_reported_as_not_reproduced(planned_folder, tmp_path, capsys):
    """Drop vehicle 2's state from the inputs: the request is no longer plannable as logged."""
    log, responses = planned_folder
    kept = []
    for raw in log.read_text().splitlines():
        line = json.loads(raw)
        msg = line["msg"]
        if msg["LmcpType"] == "afrl.cmasi.AirVehicleState" and msg["ID"] == 2:
            continue
        kept.append(raw)
    changed = tmp_path / "changed.jsonl"
    changed.write_text("\n".join(kept) + "\n")
    code, out = _replay_json(capsys, str(changed))
    assert code == 1
    assert out["Reproduced"] is False
    assert out["LoggedAutomationResponses"] == responses
    assert out["AutomationResponses"] != responses


def test_inputs_are_the_lines_of_senders_that_are_not_rebuilt():
    def line(sender: str) -> LogLine:
        return LogLine(1, 0, sender, "broadcast", cmasi.AirVehicleState())

    assert is_input(line("SendMessagesService"))
    assert is_input(line("gcs"))
    assert is_input(line("bus"))
    assert not is_input(line("RouteAggregatorService"))
    assert not is_input(line("CmasiPointSearchTaskService[1]"))
    assert not is_input(line("WaypointPlanManagerService#2"))


@pytest.mark.parametrize(
    ("bad", "problem"),
    [
        ("{not json", "not JSON"),
        (
            '{"t_ms": 0, "from": "gcs", "to": "broadcast", "msg": {"LmcpType": "afrl.x.Nope"}}',
            "unknown LmcpType",
        ),
        ('{"t_ms": -5, "from": "gcs", "to": "broadcast", "msg": {}}', "t_ms"),
        ("[1, 2]", "expected an object"),
    ],
)
def test_a_bad_log_line_is_one_line_error_with_file_and_line(
    planned, tmp_path, capsys, bad, problem
):
    log, _ = planned
    lines = log.read_text().splitlines()
    broken = tmp_path / "broken.jsonl"
    broken.write_text("\n".join(lines[:4] + [bad] + lines[4:]) + "\n")
    assert main(["replay", str(broken)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert f"{broken}:5:" in err and problem in err


def test_a_missing_log_is_one_line_error(tmp_path, capsys):
    assert main(["replay", str(tmp_path / "none.jsonl")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "none.jsonl" in err


def test_read_log_keeps_line_numbers(planned):
    log, _ = planned
    lines = read_log(log)
    assert [x.number for x in lines] == list(range(1, len(lines) + 1))
    assert lines[0].sender == "SendMessagesService"


def test_gcs_telemetry_lines_are_inputs_too(planned_folder, tmp_path, capsys):
    """A flight log's vehicle states come from the gcs, not the scenario: still replayed."""
    log, responses = planned_folder
    out_lines = []
    for raw in log.read_text().splitlines():
        line = json.loads(raw)
        if line["msg"]["LmcpType"] == "afrl.cmasi.AirVehicleState":
            line["from"] = "gcs"
        out_lines.append(json.dumps(line))
    flown = tmp_path / "flown.jsonl"
    flown.write_text("\n".join(out_lines) + "\n")
    assert sum(1 for x in read_log(flown) if x.sender == "gcs") == 2
    code, out = _replay_json(capsys, str(flown))
    assert code == 0 and out["AutomationResponses"] == responses


@pytest.mark.parametrize("suffix", [".jsonl.gz", ".jsonl.zst"])
def test_a_compressed_log_holds_the_same_lines_and_replays_exactly(
    planned, deterministic_cfg, tmp_path, capsys, suffix
):
    """`--log FILE.jsonl.gz` / `.zst` writes the same JSON lines compressed (the name decides),
    and replay reads it (its first bytes decide) to the same AutomationResponses."""
    plain, responses = planned
    packed = tmp_path / f"bus{suffix}"
    assert _plan(deterministic_cfg, packed) == responses
    raw = packed.read_bytes()
    assert raw[:2] == b"\x1f\x8b" if suffix.endswith(".gz") else raw[:4] == b"\x28\xb5\x2f\xfd"
    assert len(raw) * 5 < plain.stat().st_size  # JSON lines compress many times over
    assert [ln.msg for ln in read_log(packed)] == [ln.msg for ln in read_log(plain)]
    code, out = _replay_json(capsys, str(packed), "--scenario", str(deterministic_cfg))
    assert code == 0 and out["Reproduced"] is True and out["AutomationResponses"] == responses
    renamed = tmp_path / "bus.jsonl"  # a compressed log under a plain name still reads
    renamed.write_bytes(raw)
    assert len(read_log(renamed)) == len(read_log(plain))


def test_a_damaged_compressed_log_is_one_line_error(planned, tmp_path, capsys):
    log, _ = planned
    from gcs.bus_log_file import open_log_writer

    packed = tmp_path / "bus.jsonl.zst"
    with open_log_writer(packed) as out:
        out.write(log.read_text())
    cut = tmp_path / "cut.jsonl.zst"
    cut.write_bytes(packed.read_bytes()[: packed.stat().st_size // 2])
    assert main(["replay", str(cut)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "cut.jsonl.zst" in err
