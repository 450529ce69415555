"""The columnar CostMatrix stands for the list of TaskOptionCost it holds: every codec, the
bus log, equality and pickling see the same entries, and the assignment builds the same
instance from columns as from the list (a log read back)."""

from __future__ import annotations

import io
import json
import pickle

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from services.assignment.algebra import TaskComposition, mission_formula
from services.assignment.problem import Option, build, from_messages
from services.assignment.travel import START
from services.bus import Bus
from services.clock import Clock
from services.messages import (
    cmasi,
    from_binary,
    from_json,
    read_xml,
    to_binary,
    to_json,
    uxtask,
    write_xml,
)
from services.messages.columns import StructColumns

FIELDS = ("VehicleID", "IntialTaskID", "IntialTaskOption")
FIELDS += ("DestinationTaskID", "DestinationTaskOption", "TimeToGo")


def _entries(rows: list[tuple[int, ...]]) -> list[uxtask.TaskOptionCost]:
    return [uxtask.TaskOptionCost(**dict(zip(FIELDS, r, strict=True))) for r in rows]


def _columns(rows: list[tuple[int, ...]]) -> StructColumns:
    arr = np.array(rows, dtype=np.int64).reshape(-1, len(FIELDS))
    return StructColumns(uxtask.TaskOptionCost, **{f: arr[:, i] for i, f in enumerate(FIELDS)})


ROWS = [(1, 0, 0, 5, 1, 1200), (1, 5, 1, 6, 2, 3400), (2, 0, 0, 6, 2, -1), (2, 6, 2, 5, 1, 7)]


def _matrix(cost_matrix) -> uxtask.AssignmentCostMatrix:
    return uxtask.AssignmentCostMatrix(
        CorrespondingAutomationRequestID=3,
        TaskLevelRelationship="|(p5 p6)",
        TaskList=[5, 6],
        OperatingRegion=10,
        CostMatrix=cost_matrix,
    )


def test_columns_are_a_sequence_of_the_structs():
    cols, objs = _columns(ROWS), _entries(ROWS)
    assert len(cols) == 4 and cols[1] == objs[1] and cols[-1] == objs[3]
    assert list(cols) == objs and cols == objs and objs == cols
    assert list(cols[1:3]) == objs[1:3] and isinstance(cols[1:3], StructColumns)
    assert cols != objs[:3] and cols != _entries([*ROWS[:3], (2, 6, 2, 5, 1, 8)])
    assert pickle.loads(pickle.dumps(cols)) == cols
    assert isinstance(cols[0].TimeToGo, int)  # materialised as plain Python values
    with pytest.raises(IndexError):
        cols[4]
    assert StructColumns(uxtask.TaskOptionCost) == [] and not StructColumns(uxtask.TaskOptionCost)


def test_columns_are_read_only_and_refuse_fields_that_cannot_be_columns():
    cols = _columns(ROWS)
    with pytest.raises(ValueError):
        cols.columns["TimeToGo"][0] = 5
    with pytest.raises(TypeError):
        StructColumns(uxtask.TaskOptionCost, Speed=[1])
    with pytest.raises(TypeError):
        StructColumns(cmasi.KeyValuePair, Key=["a"])
    with pytest.raises(ValueError):
        StructColumns(uxtask.TaskOptionCost, VehicleID=[1, 2], TimeToGo=[1])


def test_a_field_not_given_is_its_default():
    cols = StructColumns(uxtask.TaskOptionCost, VehicleID=[4, 5])
    assert list(cols) == [uxtask.TaskOptionCost(VehicleID=4), uxtask.TaskOptionCost(VehicleID=5)]


def test_every_codec_writes_the_columns_as_the_list():
    by_cols, by_list = _matrix(_columns(ROWS)), _matrix(_entries(ROWS))
    assert by_cols == by_list and by_list == by_cols
    assert to_json(by_cols) == to_json(by_list)
    assert from_json(json.dumps(to_json(by_cols))) == by_list
    assert to_binary(by_cols) == to_binary(by_list)
    assert from_binary(to_binary(by_cols)) == by_cols
    assert write_xml(by_cols) == write_xml(by_list)
    assert read_xml(write_xml(by_cols)) == by_cols


def test_the_bus_logs_the_columns_as_the_list():
    logs = []
    for cost_matrix in (_columns(ROWS), _entries(ROWS)):
        log = io.StringIO()
        bus = Bus(Clock(), log=log)
        bus.publish(_matrix(cost_matrix), sender="collector")
        logs.append(log.getvalue())
    assert logs[0] == logs[1] and '"TimeToGo":3400' in logs[0]


# -- the assignment reads columns ---------------------------------------------------------------
TASKS = (5, 6, 7)


def _request(entities: list[int]) -> uxtask.UniqueAutomationRequest:
    ar = cmasi.AutomationRequest(EntityList=entities, TaskList=list(TASKS))
    return uxtask.UniqueAutomationRequest(RequestID=3, OriginalRequest=ar)


def _plans() -> dict[int, uxtask.TaskPlanOptions]:
    return {
        t: uxtask.TaskPlanOptions(
            CorrespondingAutomationRequestID=3,
            TaskID=t,
            Options=[uxtask.TaskOption(TaskID=t, OptionID=o, Cost=100 * o) for o in (1, 2)],
        )
        for t in TASKS
    }


option_keys = st.sampled_from([(0, 0), (5, 1), (5, 2), (6, 1), (6, 2), (7, 1), (7, 2), (9, 1)])
rows = st.lists(
    st.tuples(st.sampled_from([1, 2, 3]), option_keys, option_keys, st.integers(-2, 50)),
    max_size=60,
)


@settings(max_examples=60, derandomize=True, deadline=None, suppress_health_check=list(HealthCheck))
@given(rows, st.sampled_from([[], [1, 2], [2, 3]]))
def test_from_columns_gives_the_instance_of_the_list_and_of_build(drawn, entities):
    """Duplicates (the last counts), negative times, unknown options (task 9), legs into a
    start key and vehicles outside the request all read as the dict path reads them."""
    table = [(v, a[0], a[1], b[0], b[1], t) for v, a, b, t in drawn if b != (0, 0)]
    request, plans = _request(entities), _plans()
    try:
        by_cols = from_messages(request, plans, _matrix(_columns(table)))
    except ValueError as exc:
        with pytest.raises(type(exc), match=str(exc)):
            from_messages(request, plans, _matrix(_entries(table)))
        return
    by_list = from_messages(request, plans, _matrix(_entries(table)))
    # the reference: build() over the dict the old reader made
    travel: dict = {}
    vehicles: list[int] = []
    for v, ta, oa, tb, ob, t in table:
        vehicles += [] if v in vehicles else [v]
        travel[(v, None if (ta, oa) == (0, 0) else (ta, oa), (tb, ob))] = t
    vehicles = [v for v in vehicles if not entities or v in entities]
    options = [Option(t, o, 100 * o) for t in TASKS for o in (1, 2)]
    formula = mission_formula("", list(TASKS), {t: TaskComposition("", (1, 2)) for t in TASKS})
    ref = build(vehicles, options, formula, travel)
    for inst in (by_cols, by_list):
        assert inst.vehicles == ref.vehicles and inst.options == ref.options
        assert inst.root == ref.root
        assert dict(inst.travel.items()) == ref.travel
        assert len(inst.travel) == len(ref.travel)
        for key, t in ref.travel.items():
            assert inst.travel[key] == t and inst.travel.get(key) == t
        assert inst.travel.get((1, START, 99)) is None
    for vi, tab in enumerate(by_cols.travel_rows):
        ref_tab = ref.travel_rows[vi]
        assert np.array_equal(tab.options, ref_tab.options)
        assert np.array_equal(tab.times, ref_tab.times)
        v = by_cols.vehicles[vi]
        for (rv, frm, to), t in ref.travel.items():
            if rv == v:
                row = tab.start if frm == START else tab.local[frm]
                assert tab.times[row, tab.local[to]] == t
