"""The ranked MINMAX score of big fleets (longest, second longest, total): :meth:`rest` and
:meth:`key` agree with :meth:`score`, the moves lower it, and from a lexicographic local optimum
they still find moves that make room on the second longest route at the cost of total flying."""

from __future__ import annotations

import random

from services.assignment.costs import CUMULATIVE, MINMAX, Tables
from services.assignment.instances import euclidean
from services.assignment.local import _SECOND_FLEET, LocalSearch
from tests.unit.test_assignment_local_moves import NEVER, _check_plan, _proposals, _scrambled


def _fleet(seed: int) -> Tables:
    return Tables(euclidean(_SECOND_FLEET + 1, 16, seed), MINMAX)


def test_big_minmax_fleets_rank_by_the_second_longest_route_and_others_do_not() -> None:
    assert LocalSearch(_fleet(0), NEVER).ranked
    assert not LocalSearch(Tables(euclidean(_SECOND_FLEET - 1, 16, 0), MINMAX), NEVER).ranked
    assert not LocalSearch(Tables(euclidean(_SECOND_FLEET + 1, 16, 0), CUMULATIVE), NEVER).ranked
    ls = LocalSearch(_fleet(0), NEVER)
    ls.smooth(1.0)
    assert not ls.ranked and ls.score([3, 1, 2]) == (1.0 * 3 + 6, 3)
    ls.smooth(None)
    assert ls.ranked and ls.score([3, 1, 2, 3, 0, 0]) == (3, 3, 9)


def test_rest_and_key_give_the_score_of_the_changed_routes() -> None:
    ls = LocalSearch(_fleet(1), NEVER)
    rng = random.Random(3)
    for _ in range(500):
        fin = [rng.choice([0, 5, 7, 7, 9, 12]) for _ in range(ls.tb.V)]
        a, b = rng.randrange(ls.tb.V), rng.randrange(ls.tb.V)
        fa, fb = rng.choice([0, 6, 7, 13]), rng.choice([0, 6, 7, 13])
        new = list(fin)
        if a == b:
            fa, new[a] = 0, fb
        else:
            new[a], new[b] = fa, fb
        assert ls.key(ls.rest(fin, a, b), fa, fb) == ls.score(new)


def test_ranked_moves_lower_the_ranked_score_and_balance_past_a_lexicographic_optimum() -> None:
    balancing = 0
    for seed in range(4):
        tb = _fleet(seed)
        ls = LocalSearch(tb, NEVER)
        ls.second = ls.ranked = False
        routes = ls.improve(_scrambled(ls, seed), sweep=True)  # a lexicographic local optimum
        ls.second = ls.ranked = True
        fin = [tb.route_time(vi, r) for vi, r in enumerate(routes)]
        for name, new, _ in _proposals(ls, routes, fin):
            new_fin = [tb.route_time(vi, r) for vi, r in enumerate(new)]
            assert ls.score(new_fin) < ls.score(fin), name
            # the lexicographic descent had nothing left: so the longest stays, the second
            # longest shortens and the total grows
            assert max(new_fin) == max(fin) and sum(new_fin) >= sum(fin), name
            balancing += 1
        walked = ls.improve(routes, sweep=True)
        _check_plan(tb, tb.inst, walked)
        assert ls.score([tb.route_time(vi, r) for vi, r in enumerate(walked)]) <= ls.score(fin)
    assert balancing > 0
