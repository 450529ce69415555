"""`gcs plan --log X.jsonl.zst` then `gcs replay X.jsonl.zst` agree on a scenario whose point
searches offer 16 equivalent headings each (so the cost matrix merges them)."""

from __future__ import annotations

import contextlib
import io
import json

from gcs.cli import main
from gcs.replay import read_log
from services.messages import uxtask
from tools.bench.scale_world import TINY, write


def test_a_plan_with_merged_options_replays_exactly(tmp_path, capsys):
    cfg = write(TINY, 1, tmp_path / "world")
    log = tmp_path / "bus.jsonl.zst"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["plan", str(cfg), "--json", "--log", str(log)]) == 0
    responses = json.loads(buf.getvalue())["AutomationResponses"]
    assert responses and all(r["MissionCommandList"] for r in responses)
    lines = read_log(log)
    (matrix,) = [ln.msg for ln in lines if isinstance(ln.msg, uxtask.AssignmentCostMatrix)]
    options = [ln.msg for ln in lines if isinstance(ln.msg, uxtask.TaskPlanOptions)]
    assert len(options) == 4 and all(len(o.Options) == 16 for o in options)  # 16 headings each
    # one column per task: each vehicle has 4 start legs and 4 × 3 option pairs
    assert len(matrix.CostMatrix) == 2 * (4 + 4 * 3)
    assert main(["replay", str(log), "--scenario", str(cfg), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["Reproduced"] is True and out["AutomationResponses"] == responses
