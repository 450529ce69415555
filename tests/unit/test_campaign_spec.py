"""The campaign SPEC (gcs.campaign.spec) and the runs planned from it (gcs.campaign.variations,
run_one.fly_command): the issue's minimal SPEC is complete, every bad input is one line and exit
status 2, and the same seed gives the same variations however the runs are asked for."""

from __future__ import annotations

import os
from collections import Counter
from pathlib import Path

import pytest

from gcs.campaign.run_one import fly_command
from gcs.campaign.spec import SpecError, load_spec
from gcs.campaign.variations import draw_values, grid_points, plan_runs
from gcs.cli import main
from tests.conftest import SHARED

DEMO = Path(__file__).resolve().parents[2] / "gcs" / "demo" / "cfg_Demo.xml"
ISSUE_SPEC = """\
scenarios = ["../shared/scenarios/openuxas/05_AssignTasks/AssignTasks_cfg.xml"]
speedup = 60
seed = 1
runs = 4                       # random draws per scenario
[variations]
udp_loss = [0.0, 0.1]          # each draw picks uniformly in [low, high]
start_jitter_m = [0, 200]
[expect]
all_tasks_complete = true
min_keepout_clearance_m = 15
max_scenario_s = 9000
"""


@pytest.fixture
def issue_spec(tmp_path: Path) -> Path:
    """The issue's SPEC, word for word, in a folder beside a link to ../shared."""
    (tmp_path / "shared").symlink_to(SHARED)
    (tmp_path / "main").mkdir()
    path = tmp_path / "main" / "campaign.toml"
    path.write_text(ISSUE_SPEC)
    return path


def _spec(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "spec.toml"
    path.write_text(f'scenarios = ["{DEMO}"]\n' + text)
    return path


def test_the_issues_minimal_spec_is_complete(issue_spec):
    spec = load_spec(issue_spec)
    (scenario,) = spec.scenarios
    assert scenario.path == (SHARED / "scenarios/openuxas/05_AssignTasks/AssignTasks_cfg.xml")
    assert scenario.name == "AssignTasks_cfg" and scenario.runs == 4
    assert scenario.expect == {
        "all_tasks_complete": True,
        "min_keepout_clearance_m": 15.0,
        "max_scenario_s": 9000.0,
    }
    assert (spec.speedup, spec.seed) == (60.0, 1)
    assert spec.variations == {"udp_loss": (0.0, 0.1), "start_jitter_m": (0.0, 200.0)}
    runs = plan_runs(spec)
    assert [r.id for r in runs] == [f"AssignTasks_cfg-00{k}" for k in range(1, 5)]
    for r in runs:
        assert 0.0 <= r.variation["udp_loss"] <= 0.1
        assert 0.0 <= r.variation["start_jitter_m"] <= 200.0
        assert r.variation["speedup"] == 60.0
        # bounded by the scenario time the SPEC allows: 9000 s / 60 x 2 (wall_factor) + 30 s
        assert r.fly_timeout_s == pytest.approx(330.0) and r.kill_after_s == pytest.approx(360.0)
    assert len({r.variation["seed"] for r in runs}) == 4  # each flight its own seed


def test_scenario_tables_name_scenarios_and_merge_their_expectations(tmp_path):
    path = tmp_path / "spec.toml"
    path.write_text(
        f"runs = 3\n[expect]\nall_tasks_complete = true\nmin_keepout_clearance_m = 5\n"
        f'[[scenario]]\npath = "{DEMO}"\n'
        f'[[scenario]]\npath = "{DEMO}"\nname = "strict"\nruns = 1\nkill_grace_s = 0\n'
        "expect = {min_keepout_clearance_m = 100000}\n"
    )
    spec = load_spec(path)
    plain, strict = spec.scenarios
    assert (plain.name, plain.runs) == ("cfg_Demo", 3)
    assert strict.expect == {"all_tasks_complete": True, "min_keepout_clearance_m": 100000.0}
    runs = plan_runs(spec)
    assert [r.id for r in runs] == ["cfg_Demo-001", "cfg_Demo-002", "cfg_Demo-003", "strict-001"]
    assert runs[-1].kill_after_s == runs[-1].fly_timeout_s == 900.0  # timeout_s, no grace
    assert runs[0].kill_after_s == 930.0


def test_a_folder_names_every_cfg_in_it(tmp_path):
    path = tmp_path / "folder.toml"
    path.write_text(
        f'scenarios = ["{SHARED}/scenarios/openuxas/05_AssignTasks", "{DEMO.parent}"]\n'
    )
    # the AMASE scenario XML beside 05's cfg is not a cfg (its root is not <UxAS>)
    assert [s.name for s in load_spec(path).scenarios] == ["AssignTasks_cfg", "cfg_Demo"]


BAD = [
    ("wokers = 2\n", "wokers: unknown key"),
    ("runs = 0\n", "runs: 0 must be >= 1"),
    ("speedup = 0\n", "speedup: 0 must be > 0"),
    (
        f"[[scenario]]\npath = '{DEMO}'\nname = 'b'\nruns = -1\n",
        "[[scenario]] 1 runs: -1 must be >= 1",
    ),
    (
        f"[[scenario]]\npath = '{DEMO}'\nname = 'b'\nkill_grace_s = -1\n",
        "[[scenario]] 1 kill_grace_s: -1 must be >= 0",
    ),
    ("speedup = 'fast'\n", "speedup: 'fast' is not a number"),
    (
        "[variations]\nudp_loss = [0.5, 0.1]\n",
        "[variations] udp_loss: [0.5, 0.1]: low is above high",
    ),
    ("[variations]\nudp_loss = [0, 2]\n", "[variations] udp_loss: 2 is outside 0..1"),
    ("[variations]\nudp_loss = 0.1\n", "[variations] udp_loss: 0.1 is not [low, high]"),
    ("[variations]\nrain_mm = [0, 1]\n", "[variations] rain_mm: unknown key"),
    ("[grid]\nudp_loss = []\n", "[grid] udp_loss: [] is not a list of values"),
    (
        "[grid]\nudp_loss = [0.1]\n[variations]\nudp_loss = [0, 1]\n",
        "[grid] udp_loss: also in [variations]",
    ),
    ("[expect]\nall_tasks_complete = 1\n", "[expect] all_tasks_complete: 1 is not true or false"),
    ("[expect]\nmax_scenario_s = -5\n", "[expect] max_scenario_s: -5 must be >= 0"),
    ("[expect]\nmin_clearance = 5\n", "[expect] min_clearance: unknown key"),
    ("[tolerance]\nflight_s = 0.1\n", "[tolerance] flight_s: unknown key"),
    ("[[scenario]]\nname = 'x'\n", "[[scenario]] 1 path: missing"),
    (f"[[scenario]]\npath = '{DEMO}'\n", "two scenarios named 'cfg_Demo'"),
    (
        "[[scenario]]\npath = 'nowhere_cfg.xml'\n",
        "[[scenario]] 1 path: nowhere_cfg.xml: no such scenario file",
    ),
    ("[[scenario]]\npath = '.'\n", "[[scenario]] 1 path: .: no such scenario file"),
    ("runs = [\n", "not TOML"),
]


@pytest.mark.parametrize(("text", "said"), BAD, ids=[b[1][:40] for b in BAD])
def test_each_bad_spec_is_one_line_naming_spec_and_key(tmp_path, capsys, text, said):
    path = _spec(tmp_path, text)
    with pytest.raises(SpecError):
        load_spec(path)
    assert main(["campaign", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert err.startswith(f"gcs campaign: SPEC {path}: ") and said in err, err
    assert not (tmp_path / "out").exists()  # nothing ran


@pytest.mark.parametrize(
    ("argv", "said"),
    [
        (["--cluster", "somewhere"], "--cluster somewhere: give a scheduler address"),
        (["--cluster", "local:0"], "--cluster local:0: local:N needs"),
        (["--workers", "0"], "--workers 0 must be >= 1"),
        (["--baseline", "no_such_dir"], "--baseline no_such_dir: cannot read"),
    ],
)
def test_bad_options_are_one_line_and_exit_2(tmp_path, capsys, argv, said):
    path = _spec(tmp_path, "")
    assert main(["campaign", str(path), "--out", str(tmp_path / "out"), *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and said in err, err


def test_a_spec_naming_a_missing_file_or_an_empty_folder(tmp_path, capsys):
    path = tmp_path / "spec.toml"
    path.write_text('scenarios = ["gone_cfg.xml"]\n')
    assert main(["campaign", str(path), "--out", str(tmp_path / "o")]) == 2
    assert "scenarios[0]: gone_cfg.xml: no such scenario file" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    path.write_text('scenarios = ["empty"]\n')
    assert main(["campaign", str(path), "--out", str(tmp_path / "o")]) == 2
    assert "scenarios[0]: empty: no cfg XML" in capsys.readouterr().err
    assert main(["campaign", str(tmp_path / "nope.toml"), "--out", "o"]) == 2
    assert f"SPEC {tmp_path / 'nope.toml'}: no such file" in capsys.readouterr().err


def test_a_cfg_that_does_not_load_is_named_before_anything_flies(tmp_path, capsys):
    cfg = tmp_path / "broken_cfg.xml"
    cfg.write_text("<UxAS><Service Type='SendMessagesService' PathToMessageFiles='none/'>")
    path = tmp_path / "spec.toml"
    path.write_text('scenarios = ["broken_cfg.xml"]\n')
    assert main(["campaign", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "scenario broken_cfg:" in err, err


def test_same_seed_same_draws_whatever_the_order():
    ranges = {"udp_loss": (0.0, 0.1), "start_jitter_m": (0.0, 200.0)}
    keys = [(s, i, d) for s in (1, 2) for i in range(3) for d in range(1, 6)]
    forward = {k: draw_values(ranges, *k) for k in keys}
    backward = {k: draw_values(ranges, *k) for k in reversed(keys)}
    assert forward == backward
    assert len({tuple(values.items()) for values, _ in forward.values()}) == len(keys)
    # a campaign of more scenarios draws the same values for the scenarios both have
    assert draw_values(ranges, 1, 0, 2) == forward[(1, 0, 2)]


def test_the_same_spec_plans_the_same_runs(tmp_path):
    path = _spec(tmp_path, "seed = 7\nruns = 5\n[variations]\nudp_delay_ms = [0, 300]\n")
    first, second = plan_runs(load_spec(path)), plan_runs(load_spec(path))
    assert first == second
    path.write_text(path.read_text().replace("seed = 7", "seed = 8"))
    assert [r.variation for r in plan_runs(load_spec(path))] != [r.variation for r in first]


def test_a_grid_is_crossed_and_each_point_drawn_runs_times(tmp_path):
    assert grid_points({}) == [{}]
    path = _spec(
        tmp_path,
        "runs = 2\n[grid]\nudp_loss = [0.0, 0.1]\nstart_jitter_m = [0, 50, 100]\n"
        "[variations]\nwind_speed_mps = [0, 10]\n",
    )
    runs = plan_runs(load_spec(path))
    assert len(runs) == 2 * 3 * 2
    points = Counter((r.variation["udp_loss"], r.variation["start_jitter_m"]) for r in runs)
    assert points == {(a, b): 2 for a in (0.0, 0.1) for b in (0.0, 50.0, 100.0)}
    assert len({r.variation["wind_speed_mps"] for r in runs}) == 12  # every run its own draw
    assert [r.draw for r in runs] == list(range(1, 13))


def test_a_runs_variation_becomes_its_fly_options(tmp_path):
    path = _spec(
        tmp_path,
        "[grid]\nudp_loss = [0.05]\nudp_delay_ms = [120]\nstart_jitter_m = [30]\n"
        "wind_from_deg = [270]\nwind_speed_mps = [8]\nspeedup = [90]\n",
    )
    (run,) = plan_runs(load_spec(path))
    cmd = fly_command(run, tmp_path / "r")
    assert cmd[1:5] == ["-m", "gcs.cli", "fly", str(DEMO)]
    opts = dict(zip(cmd[6::2], cmd[7::2], strict=True))
    assert cmd[5] == "--json"
    assert opts["--speedup"] == "90.0" and opts["--timeout"] == "900.0"
    assert opts["--udp-loss"] == "0.05" and opts["--udp-delay-ms"] == "120.0"
    assert opts["--start-jitter-m"] == "30.0" and opts["--wind"] == "270/8"
    assert opts["--seed"] == str(run.variation["seed"])
    assert opts["--rrd"] == str(tmp_path / "r" / "flight.rrd")
    assert opts["--log"] == str(tmp_path / "r" / "bus.jsonl.zst")
    assert os.path.basename(cmd[0]).startswith("python")


def test_the_shipped_example_spec_names_the_bundled_scenarios():
    spec = load_spec(Path(__file__).resolve().parents[2] / "campaigns" / "example.toml")
    assert [s.name for s in spec.scenarios] == ["cfg_Demo", "AssignTasks_cfg"]
    assert all(s.path.is_file() for s in spec.scenarios)
    runs = plan_runs(spec)
    assert len(runs) == 8 and {"udp_loss", "udp_delay_ms", "start_jitter_m"} <= set(
        runs[0].variation
    )
    assert set(spec.tolerance) == {"scenario_s", "min_keepout_clearance_m"}
