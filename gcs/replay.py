"""``gcs replay LOG``: feed a ▶ bus log back through the services and compare the answers.

A bus log holds no cfg, so the service set is chosen thus: with ``--scenario CFG`` the cfg's
services with their parameters (and its scenario context); without it the default pipeline of
``services.runner.DEFAULT_PIPELINE`` with default parameters.

Which lines are inputs: every line whose sender is not a service the replay rebuilds, that is
whose name (less a ``#n`` or ``[id]`` suffix) is not a registered service type — plus the lines
of ``SendMessagesService``, which stand for the scenario. So the scenario's messages and the gcs's
telemetry (sender ``gcs``) are inputs; what the planning services said is regenerated. Inputs are
put on the bus again at their ``t_ms`` on a manual clock, in log order, with their sender and
address. The local frame is centred, as ``load_scenario`` does, on the scenario's messages (the
``SendMessagesService`` lines, or every input if there are none).

The services are deterministic except for one knob: the assignment's ``TimeBudget_ms`` cuts its
search by wall time. Where it did, the assignment service logged where ("AssignmentSearchCuts"
ServiceStatus lines); the replay hands those cuts back to the rebuilt service, so its search stops
at the same points and the plan is the same on any machine, at any speed.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

from gcs.bus_log_file import LogFileError, read_log_text
from gcs.plan_record import PlanRecord
from services.assignment.cuts import Helper
from services.assignment.service import (
    SEARCH_CUTS,
    SEARCH_HELPER,
    AssignmentTreeBranchBoundService,
    parse_cuts,
    parse_helper,
)
from services.bus import BROADCAST, Bus
from services.clock import Clock
from services.context import ScenarioContext
from services.geometry.frame import LocalFrame
from services.messages import LmcpError, LmcpObject, cmasi, from_json, to_json
from services.runner import ScenarioRun, build
from services.scenario import Scenario, _locations, load_scenario
from services.service import SERVICE_TYPES

SCENARIO_SENDER = "SendMessagesService"
_SUFFIX = re.compile(r"(#\d+|\[[^\]]*\])$")


class ReplayError(ValueError):
    """A bus log that cannot be replayed; the message names the file and the line."""


@dataclass(frozen=True)
class LogLine:
    """One parsed bus-log line."""

    number: int
    t_ms: int
    sender: str
    to: str
    msg: LmcpObject


def read_log(path: str | Path) -> list[LogLine]:
    """Parse every line of a bus log (plain, .gz or .zst); a bad one is a ReplayError naming
    file and line number."""
    p = Path(path)
    try:
        text = read_log_text(p)  # plain, gzip or Zstandard
    except LogFileError as exc:
        raise ReplayError(str(exc)) from None
    out = []
    for number, raw in enumerate(text.splitlines(), start=1):
        if not raw.strip():
            continue
        where = f"{p}:{number}"
        try:
            line = json.loads(raw)
        except json.JSONDecodeError as exc:
            raise ReplayError(f"{where}: not JSON: {exc.msg}") from None
        if not isinstance(line, dict) or not {"t_ms", "from", "to", "msg"} <= line.keys():
            raise ReplayError(f'{where}: expected an object with "t_ms", "from", "to", "msg"')
        t_ms, sender, to = line["t_ms"], line["from"], line["to"]
        if not isinstance(t_ms, int) or isinstance(t_ms, bool) or t_ms < 0:
            raise ReplayError(f"{where}: t_ms {t_ms!r} is not a non-negative integer")
        if not isinstance(sender, str) or not isinstance(to, str):
            raise ReplayError(f'{where}: "from" and "to" must be strings')
        try:
            msg = from_json(line["msg"], where)
        except LmcpError as exc:
            raise ReplayError(str(exc)) from None
        except (TypeError, ValueError, KeyError) as exc:
            raise ReplayError(f"{where}: bad message: {exc}") from None
        out.append(LogLine(number, t_ms, sender, to, msg))
    return out


def is_input(line: LogLine) -> bool:
    """True if the replay puts this line on the bus (its sender is not rebuilt)."""
    if line.sender == SCENARIO_SENDER:
        return True
    return _SUFFIX.sub("", line.sender) not in SERVICE_TYPES


def logged_responses(lines: list[LogLine]) -> list[dict]:
    """The AutomationResponses the log's run broadcast, as ▶ LMCP JSON, in order."""
    return [
        to_json(x.msg)
        for x in lines
        if type(x.msg) is cmasi.AutomationResponse and x.to == BROADCAST
    ]


@dataclass
class Replay:
    """A finished replay: the rebuilt run, what it recorded, and the log it came from."""

    run: ScenarioRun
    record: PlanRecord
    lines: list[LogLine]

    def responses(self) -> list[dict]:
        return [to_json(r) for _, r in self.record.answered(self.run)]

    def matches(self) -> bool:
        return self.responses() == logged_responses(self.lines)


def search_cuts(
    lines: list[LogLine],
) -> tuple[dict[int, list[tuple[int, float]]], dict[int, Helper]]:
    """RequestID -> where the logged run's assignment search was cut by its time budget, and
    RequestID -> how its helper's chain of walks went, for the searches that had one."""
    out: dict[int, list[tuple[int, float]]] = {}
    helpers: dict[int, Helper] = {}
    for x in lines:
        if type(x.msg) is not cmasi.ServiceStatus or is_input(x):
            continue
        info = {kv.Key: kv.Value for kv in x.msg.Info}
        if SEARCH_CUTS not in info:
            continue
        try:
            rid = int(info["RequestID"])
            out[rid] = parse_cuts(info[SEARCH_CUTS])
            if SEARCH_HELPER in info:
                helpers[rid] = parse_helper(info[SEARCH_HELPER])
        except (KeyError, ValueError):
            raise ReplayError(f"line {x.number}: malformed {SEARCH_CUTS} status") from None
    return out, helpers


def _frame(inputs: list[LogLine]) -> LocalFrame:
    scenario_lines = [x for x in inputs if x.sender == SCENARIO_SENDER] or inputs
    points = [(p.Latitude, p.Longitude) for x in scenario_lines for p in _locations(x.msg)]
    return LocalFrame.around(points)


def replay(log_path: str | Path, scenario_path: str | Path | None = None) -> Replay:
    """Rebuild the services, put the log's inputs on the bus at their times, run to idle."""
    lines = read_log(log_path)
    inputs = [x for x in lines if is_input(x)]
    if scenario_path is not None:
        base = load_scenario(scenario_path)
        scenario = Scenario(base.path, "cfg", base.context, base.services, [], base.warnings)
    else:
        context = ScenarioContext(base_dir=Path(log_path).parent, frame=_frame(inputs))
        # A scenario of kind "folder" builds services.runner.DEFAULT_PIPELINE with defaults.
        scenario = Scenario(Path(log_path), "folder", context, [], [])
    bus = Bus(Clock())
    record = PlanRecord(bus)
    run = build(scenario, bus)
    cuts, helpers = search_cuts(lines)
    for svc in run.services:
        if isinstance(svc, AssignmentTreeBranchBoundService):
            svc.replay_cuts, svc.replay_helpers = dict(cuts), dict(helpers)
    for x in inputs:
        if x.to == BROADCAST:
            bus.clock.call_at(x.t_ms, lambda x=x: bus.publish(x.msg, sender=x.sender))
        else:
            bus.clock.call_at(x.t_ms, lambda x=x: bus.send(x.msg, to=x.to, sender=x.sender))
    last = max((x.t_ms for x in inputs), default=0)
    bus.run_until(last)
    bus.run_while(run.busy, last + 24 * 3600 * 1000)
    bus.run_until(max(bus.clock.now_ms(), last) + 1000)
    return Replay(run, record, lines)
