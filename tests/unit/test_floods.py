"""Floods and stalls: 100 AutomationRequests at once, a request whose task never answers, and the
bus log holding every message the bus delivered (issue 7, item 4)."""

from __future__ import annotations

import io
import json
from pathlib import Path

from gcs.plan_record import PlanRecord
from services.bus import Bus, Envelope
from services.clock import Clock
from services.messages import cmasi, to_json
from services.runner import ScenarioRun, build
from services.scenario import ScheduledMessage, load_scenario
from services.service import Service
from services.tasks.task_service import TaskService

CFG = Path("/work/shared/scenarios/openuxas/05_AssignTasks/AssignTasks_cfg.xml")
N_REQUESTS = 100
STALLED_AT = 50  # index of the request whose task never answers
MAX_RESPONSE_MS = 3000
VEHICLE_SETS = ([1], [2], [1, 2])


def _entities(k: int) -> list[int]:
    return list(VEHICLE_SETS[k % len(VEHICLE_SETS)])


def _flood_scenario():
    """05_AssignTasks cut down to its two vehicles, zones and point-search tasks 1 and 2, then
    101 AutomationRequests all sent in the same millisecond."""
    scenario = load_scenario(CFG)
    for el in scenario.services:
        if el.get("Type") == "AutomationRequestValidatorService":
            el.set("MaxResponseTime_ms", str(MAX_RESPONSE_MS))
    kept = [
        m
        for m in scenario.messages
        if not isinstance(m.msg, cmasi.AutomationRequest)
        and not (isinstance(m.msg, cmasi.Task) and m.msg.TaskID not in (1, 2))
    ]
    t_flood = max(m.t_ms for m in kept) + 2000
    requests = []
    for k in range(N_REQUESTS + 1):
        tasks = [2] if k == STALLED_AT else [1]
        request = cmasi.AutomationRequest(
            EntityList=_entities(k), TaskList=tasks, OperatingRegion=10
        )
        requests.append(ScheduledMessage(t_flood, request, f"flood[{k}]"))
    scenario.messages = kept + requests
    return scenario, t_flood


def _stall_task(run: ScenarioRun, bus: Bus, task_id: int) -> None:
    """Remove the task's service after it initialised: it will never send plan options."""
    victims = [
        s for s in bus.services.values() if isinstance(s, TaskService) and s.task_id == task_id
    ]
    assert len(victims) == 1
    bus.remove(victims[0])


def test_hundred_requests_at_once_are_each_answered_once_in_order_and_a_stall_times_out():
    scenario, t_flood = _flood_scenario()
    log = io.StringIO()
    bus = Bus(Clock(), log=log)
    put: list[Envelope] = []
    delivered: list[Envelope] = []
    bus.observers.append(put.append)
    recipients = bus.recipients

    def spy(env: Envelope) -> list[Service]:
        found = recipients(env)
        if found:
            delivered.append(env)
        return found

    bus.recipients = spy  # type: ignore[method-assign]
    record = PlanRecord(bus)
    run = build(scenario, bus)
    bus.run_until(t_flood - 1)
    _stall_task(run, bus, 2)
    assert run.run(), "requests still in flight at the end"
    assert bus.faults == []

    arv = next(s for s in run.services if s.TYPE_NAME == "AutomationRequestValidatorService")
    assert [r.outcome for r in arv.records] == [
        "timeout" if k == STALLED_AT else "planned" for k in range(N_REQUESTS + 1)
    ]
    # Exactly one broadcast AutomationResponse per request, in request order.
    assert len(record.responses) == N_REQUESTS + 1
    assert [r.response for r in arv.records] == record.responses
    for k, response in enumerate(record.responses):
        vehicles = sorted(m.VehicleID for m in response.MissionCommandList)
        if k == STALLED_AT:
            assert vehicles == []
            assert any(f"within {MAX_RESPONSE_MS} ms" in kv.Value for kv in response.Info)
        else:
            # one task: planned for exactly one of the request's vehicles (its only one if one)
            assert len(vehicles) == 1 and set(vehicles) <= set(_entities(k)), k
            assert all(m.WaypointList for m in response.MissionCommandList)
    # The stalled request held the queue for MaxResponseTime_ms, then the next one went out.
    sent = [
        (e.t_ms, e.msg.RequestID) for e in put if type(e.msg).__name__ == "UniqueAutomationRequest"
    ]
    stalled_id = arv.records[STALLED_AT].unique_id
    t_stall = next(t for t, rid in sent if rid == stalled_id)
    t_next = next(t for t, rid in sent if rid == arv.records[STALLED_AT + 1].unique_id)
    assert t_next - t_stall == MAX_RESPONSE_MS
    assert [rid for _, rid in sent] == [r.unique_id for r in arv.records]

    # Every message put on the bus, hence every one delivered, is one bus-log line, in order.
    lines = [json.loads(line) for line in log.getvalue().splitlines()]
    assert len(lines) == len(put) > len(delivered) > N_REQUESTS * 10
    for line, env in zip(lines, put, strict=True):
        assert line == {"t_ms": env.t_ms, "from": env.sender, "to": env.to, "msg": to_json(env.msg)}
    index = {id(env): k for k, env in enumerate(put)}
    positions = [index[id(env)] for env in delivered]
    assert positions == sorted(positions)  # FIFO: delivered in the order they were logged
