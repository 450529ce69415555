"""The helper's second chain of walks: the forked walker, and the search that uses it."""

from __future__ import annotations

import itertools
import os
import threading
import time

import pytest

from services.assignment.costs import MINMAX
from services.assignment.cuts import CutClock, Helper
from services.assignment.instances import euclidean
from services.assignment.search import solve
from services.assignment.walk_phase import HELPER_SEED
from services.assignment.walker import ForkWalker, can_fork

needs_fork = pytest.mark.skipif(not can_fork(), reason="needs fork, 2 CPUs and one thread")


def _ticking(seconds_per_reading: float):
    readings = itertools.count()
    return lambda: next(readings) * seconds_per_reading


@needs_fork
def test_the_forked_work_runs_apart_and_its_result_comes_back() -> None:
    here = os.getpid()
    seen: list[int] = []

    def work() -> tuple[int, list[int]]:
        seen.append(1)  # in the child's copy only
        return os.getpid(), list(range(100_000))

    walker = ForkWalker()
    assert walker.start(work, 1.0)
    pid, payload = walker.result()
    assert pid not in (here, 0) and payload == list(range(100_000))  # more than a pipe holds
    assert seen == [] and walker.pid == 0 and walker.max_rss_kb > 0


@needs_fork
def test_a_helper_that_fails_or_overruns_is_lost_not_waited_for() -> None:
    def boom() -> None:
        raise RuntimeError("in the child")

    walker = ForkWalker()
    assert walker.start(boom, 1.0)
    assert walker.result() is None

    slow = ForkWalker(grace_s=0.2)
    assert slow.start(lambda: time.sleep(30), 0.1)
    t0 = time.monotonic()
    assert slow.result() is None
    assert time.monotonic() - t0 < 5


def test_no_fork_while_another_thread_runs() -> None:
    stop = threading.Event()
    other = threading.Thread(target=stop.wait)
    other.start()
    try:
        assert not can_fork()
        assert not ForkWalker().start(lambda: 1, 1.0)
    finally:
        stop.set()
        other.join()


@needs_fork
def test_two_chains_walk_the_same_time_and_replay_exactly() -> None:
    """With a helper both chains walk the local search's share of the budget side by side, so
    the search ends when it would alone; the cuts both chains logged make a far slower machine
    walk both chains in one process and plan the same, and the search's own chain alone plans
    otherwise where the helper's won."""
    differed = 0
    for seed in (0, 4, 6):
        inst = euclidean(2, 30, seed, lines=True, size_m=20_000)
        alone = solve(inst, MINMAX, time_budget_s=1.0, time_source=_ticking(2e-3))
        both = solve(
            inst, MINMAX, time_budget_s=1.0, time_source=_ticking(2e-3), walker=ForkWalker()
        )
        assert alone.helper is None and both.helper is not None and not both.helper.lost
        assert [limit for _, limit in both.cuts] == [limit for _, limit in alone.cuts]
        assert [limit for _, limit in both.cuts] == pytest.approx([0.05, 0.95, 1.0])
        assert [limit for _, limit in both.helper.cuts] == pytest.approx([0.95])
        assert both.seconds == pytest.approx(alone.seconds, abs=0.01)
        assert both.cost <= alone.cost
        again = solve(
            inst,
            MINMAX,
            time_budget_s=1.0,
            time_source=CutClock(both.cuts),
            replay_helper=both.helper,
        )
        assert (again.cost, again.sequence, again.cuts) == (both.cost, both.sequence, both.cuts)
        assert again.helper == both.helper
        mine_only = solve(
            inst,
            MINMAX,
            time_budget_s=1.0,
            time_source=CutClock(both.cuts),
            replay_helper=Helper(lost=True),
        )
        differed += mine_only.sequence != both.sequence
    assert differed >= 2  # the helper's chain won (on seeds 4 and 6)


class _Lost:
    """A walker whose helper starts and never answers."""

    def start(self, work, limit_s: float) -> bool:
        return True

    def result(self) -> None:
        return None


def test_a_lost_helper_leaves_the_search_its_own_plan_and_replays() -> None:
    inst = euclidean(2, 30, 1, lines=True, size_m=20_000)
    lost = solve(inst, MINMAX, time_budget_s=1.0, time_source=_ticking(2e-3), walker=_Lost())
    assert lost.helper == Helper(lost=True) and lost.cost is not None
    again = solve(
        inst, MINMAX, time_budget_s=1.0, time_source=CutClock(lost.cuts), replay_helper=lost.helper
    )
    assert (again.cost, again.sequence) == (lost.cost, lost.sequence)


def test_the_helper_walks_its_own_seeds(monkeypatch) -> None:
    import services.assignment.walk_phase as walk_phase

    seeds: list[int] = []
    walk = walk_phase.ruin_recreate

    def spy(ls, routes, seed=0, **kw):
        seeds.append(seed)
        return walk(ls, routes, seed=seed, **kw)

    monkeypatch.setattr(walk_phase, "ruin_recreate", spy)
    inst = euclidean(2, 30, 0, lines=True, size_m=20_000)
    first = solve(inst, MINMAX, time_budget_s=1.0, time_source=_ticking(2e-3))
    ran = solve(
        inst,
        MINMAX,
        time_budget_s=1.0,
        time_source=CutClock(first.cuts),
        replay_helper=Helper(cuts=[(first.cuts[0][0] + 400, 0.95)]),
    )
    assert ran.helper is not None
    assert any(s < HELPER_SEED for s in seeds) and any(s >= HELPER_SEED for s in seeds)


def test_walks_start_from_a_built_plan_when_the_tree_found_none(monkeypatch) -> None:
    """Where the tree's share of the budget ends before its first dive does (big fleets), the
    walks start from a plan built by best insertion, not from nothing: the search then returns
    a plan as good as the tree's own given all the time, where before it had only what the
    tree found in its last share."""
    import services.assignment.search as search

    monkeypatch.setattr(search, "_DIVE_NODES", 1)  # the first dive gives way at once
    inst = euclidean(3, 30, 2, lines=True, size_m=20_000)
    slow = _ticking(0.02)  # the tree's 5 % is 3 readings: no dive completes
    built = solve(inst, MINMAX, time_budget_s=1.0, time_source=slow)
    assert built.cost is not None and built.helper is None
    assert [limit for _, limit in built.cuts] == pytest.approx([0.05, 0.95, 1.0])
    again = solve(inst, MINMAX, time_budget_s=1.0, time_source=CutClock(built.cuts))
    assert (again.cost, again.sequence) == (built.cost, built.sequence)
    monkeypatch.setattr(search._Search, "_construct", lambda self: None)
    tree_only = solve(inst, MINMAX, time_budget_s=1.0, time_source=_ticking(0.02))
    assert tree_only.cost is None or built.cost < tree_only.cost


def test_no_plan_is_built_for_a_formula_with_sequences(monkeypatch) -> None:
    import services.assignment.search as search

    monkeypatch.setattr(search, "_DIVE_NODES", 1)
    inst = euclidean(2, 8, 0, relationships=".(p100 p101 p102)")
    assert not inst.formula.order_free
    search_ = search._Search(inst, MINMAX, 0, 1.0, _ticking(0.02), True)
    search_._construct()
    assert search_.best_routes is None
