"""Scenario loading and `gcs plan`: send times, the bus log, and one-line errors with exit 2."""

import json
import subprocess
import sys

import pytest

from gcs.cli import main
from services.messages import cmasi
from services.scenario import ScenarioError, load_scenario
from tests.conftest import ROOT, SCENARIOS

ASSIGN = SCENARIOS / "openuxas/05_AssignTasks/AssignTasks_cfg.xml"


def test_cfg_scenario_resolves_message_path_from_the_run_folder():
    s = load_scenario(ASSIGN)
    assert s.kind == "cfg" and len(s.messages) == 15
    assert [m.t_ms for m in s.messages][:3] == [150, 160, 170]
    assert isinstance(s.messages[-1].msg, cmasi.AutomationRequest) and s.messages[-1].t_ms == 5000
    assert [el.get("Type") for el in s.services][:2] == [
        "Test_SimulationTime",
        "TaskManagerService",
    ]
    lat, lon = s.context.frame.lat0, s.context.frame.lon0
    assert 25.0 < lat < 25.6 and -81.0 < lon < -80.4


def test_message_folder_is_sent_in_a_sensible_order():
    s = load_scenario(SCENARIOS / "openuxas/00_Template/MessagesToSend")
    kinds = [type(m.msg).__name__ for m in s.messages]
    rank = {
        "AirVehicleConfiguration": 0,
        "AirVehicleState": 1,
        "KeepInZone": 2,
        "KeepOutZone": 2,
        "OperatingRegion": 3,
        "AreaSearchTask": 5,
        "LineSearchTask": 5,
        "PointSearchTask": 5,
        "AutomationRequest": 6,
    }
    assert [rank[k] for k in kinds] == sorted(rank[k] for k in kinds)
    times = [m.t_ms for m in s.messages]
    assert times == sorted(times) and len(set(times)) == len(times)


def test_folder_with_one_cfg_uses_the_cfg():
    assert load_scenario(ASSIGN.parent).kind == "cfg"


def test_gcs_plan_log_holds_the_15_messages_at_their_times(tmp_path, capsys):
    log = tmp_path / "x.jsonl"
    assert main(["plan", str(ASSIGN), "--log", str(log)]) == 0
    lines = [json.loads(x) for x in log.read_text().splitlines()]
    sent = [x for x in lines if x["from"] == "SendMessagesService"]
    assert len(sent) == 15
    expected = [150, 160, 170, 180, 200, 210, 220, 230, 300, 310, 320, 330, 340, 350, 5000]
    assert [x["t_ms"] for x in sent] == expected
    assert [x["msg"]["LmcpType"].rsplit(".", 1)[1] for x in sent][:4] == [
        "AirVehicleConfiguration",
        "AirVehicleConfiguration",
        "AirVehicleState",
        "AirVehicleState",
    ]
    assert [x["msg"]["ID"] for x in sent[:2]] == [1, 2]
    assert [x["t_ms"] for x in lines] == sorted(x["t_ms"] for x in lines)  # delivery order
    out = capsys.readouterr().out
    assert "afrl.cmasi.AutomationRequest" in out


def test_gcs_plan_json_has_the_contract_keys(capsys):
    assert main(["plan", str(ASSIGN), "--json"]) == 0
    plan = json.loads(capsys.readouterr().out)
    assert set(plan) == {
        "AutomationResponses",
        "TaskAssignmentSummaries",
        "ServiceStatuses",
        "Assignment",
    }


def _bad_cases(tmp):
    trunc = tmp / "trunc"
    trunc.mkdir()
    (trunc / "AirVehicleState_1.xml").write_text('<AirVehicleState Series="CMASI"')
    series = tmp / "series"
    series.mkdir()
    (series / "Thing.xml").write_text('<Thing Series="PISR"/>')
    struct = tmp / "struct"
    struct.mkdir()
    (struct / "Thing.xml").write_text('<Thingy Series="CMASI"/>')
    int64 = tmp / "int64"
    int64.mkdir()
    (int64 / "S.xml").write_text('<AirVehicleState Series="CMASI"><ID>one</ID></AirVehicleState>')
    cfg = tmp / "cfg_missing_file.xml"
    (tmp / "msgs").mkdir()
    cfg.write_text(
        '<UxAS><Service Type="SendMessagesService" PathToMessageFiles="msgs/">'
        '<Message MessageFileName="gone.xml" SendTime_ms="10"/></Service></UxAS>'
    )
    badtime = tmp / "cfg_bad_time.xml"
    (tmp / "msgs" / "ok.xml").write_text('<KeyValuePair Series="CMASI"/>')
    badtime.write_text(
        '<UxAS><Service Type="SendMessagesService" PathToMessageFiles="msgs/">'
        '<Message MessageFileName="ok.xml" SendTime_ms="soon"/></Service></UxAS>'
    )
    badxml = tmp / "cfg_bad.xml"
    badxml.write_text("<UxAS EntityID='1'")
    return {
        "truncated": (trunc, "AirVehicleState_1.xml: not well-formed XML"),
        "unknown series": (series, "unknown Series 'PISR'"),
        "unknown struct": (struct, "unknown struct 'Thingy'"),
        "string for int64": (int64, "'one' is not an int64"),
        "missing path": (tmp / "nothere", "nothere: no such file or folder"),
        "missing message file": (cfg, "gone.xml: no such file"),
        "bad send time": (badtime, "SendTime_ms='soon' is not a number"),
        "malformed cfg": (badxml, "cfg_bad.xml: not well-formed XML"),
    }


@pytest.mark.parametrize(
    "case",
    [
        "truncated",
        "unknown series",
        "unknown struct",
        "string for int64",
        "missing path",
        "missing message file",
        "bad send time",
        "malformed cfg",
    ],
)
def test_gcs_plan_bad_input_is_one_line_and_exit_2(case, tmp_path):
    path, problem = _bad_cases(tmp_path)[case]
    done = subprocess.run(
        [sys.executable, "-m", "gcs.cli", "plan", str(path)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=60,
    )
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert problem in lines[0] and "Traceback" not in done.stderr
    with pytest.raises(ScenarioError):
        load_scenario(path)


def test_usage_errors_are_one_line_exit_2(capsys):
    with pytest.raises(SystemExit) as e:
        main(["plan"])
    assert e.value.code == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_unwritable_log_file_is_an_error(tmp_path, capsys):
    assert main(["plan", str(ASSIGN), "--log", str(tmp_path / "no/such/dir/x.jsonl")]) == 2
    assert "cannot write" in capsys.readouterr().err


def test_a_service_that_could_not_finish_makes_gcs_plan_fail_with_one_line(monkeypatch, capsys):
    """A plan a service could not finish (here: the RouteAggregator out of memory, as a
    20 x 200 plan once ended) is not an empty plan with exit 0: exit 1 and one stderr line
    naming the service and the error."""
    from services.routing.aggregator import RouteAggregatorService

    def out_of_memory(self, req) -> None:
        raise MemoryError("cannot allocate the cost matrix")

    monkeypatch.setattr(RouteAggregatorService, "_on_unique_request", out_of_memory)
    assert main(["plan", str(ASSIGN), "--json"]) == 1
    captured = capsys.readouterr()
    errors = [ln for ln in captured.err.splitlines() if "error:" in ln]
    assert len(errors) == 1, captured.err
    assert "RouteAggregator" in errors[0] and "MemoryError" in errors[0], errors[0]
    assert "cannot allocate the cost matrix" in errors[0]
    json.loads(captured.out)  # what was planned is still printed
