"""RouteLegs and CostOnlyPlans are the lists of structs they stand for, to every reader."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from services.messages import cmasi, from_binary, from_json, route, to_binary, to_json, write_xml
from services.routing.leg_columns import CostOnlyPlans, RouteLegs
from services.routing.plan_answers import failed

PLACES = [
    (cmasi.Location3D(Latitude=45.0 + k * 0.01, Longitude=-120.0 - k * 0.01, Altitude=500.0), h)
    for k, h in enumerate([0.0, 90.0, 180.0, 45.5])
]
IDS, START, END = np.array([7, 8, 9, 12]), np.array([0, 3, 1, 2]), np.array([1, 1, 3, 0])


def _legs_as_list() -> list[route.RouteConstraints]:
    return [
        route.RouteConstraints(
            RouteID=int(r),
            StartLocation=PLACES[s][0],
            StartHeading=PLACES[s][1],
            EndLocation=PLACES[e][0],
            EndHeading=PLACES[e][1],
        )
        for r, s, e in zip(IDS, START, END, strict=True)
    ]


def _plans() -> tuple[CostOnlyPlans, list[route.RoutePlan]]:
    why = failed(9, "start point is inside a keep-out zone")
    cols = CostOnlyPlans(IDS, np.array([100, 250, -1, 0]), {2: why.RouteError})
    plain = [
        route.RoutePlan(RouteID=7, RouteCost=100),
        route.RoutePlan(RouteID=8, RouteCost=250),
        why,
        route.RoutePlan(RouteID=12, RouteCost=0),
    ]
    return cols, plain


def test_route_legs_are_their_list_for_rows_slices_and_lat_lon():
    legs, plain = RouteLegs(PLACES, IDS, START, END), _legs_as_list()
    assert len(legs) == 4 and legs == plain and plain == legs
    assert list(legs) == plain and legs[-1] == plain[-1] and legs[1:3] == plain[1:3]
    with pytest.raises(IndexError):
        legs[4]
    want = [(c.StartLocation.Latitude, c.StartLocation.Longitude) for c in plain]
    np.testing.assert_array_equal(legs.lat_lon()[:, :2], want)
    want = [(c.EndLocation.Latitude, c.EndLocation.Longitude) for c in plain]
    np.testing.assert_array_equal(legs.lat_lon()[:, 2:], want)
    assert legs != plain[:3] and legs != [*plain[:3], plain[0]]


def test_cost_only_plans_are_their_list_and_keep_the_errors():
    cols, plain = _plans()
    assert cols == plain and list(cols) == plain
    assert cols[2].RouteError[0].Value == "start point is inside a keep-out zone"
    assert cols[3].RouteError == []
    assert cols[1:] == plain[1:] and cols[3:] == plain[3:]


def test_codecs_and_pickle_see_the_lists():
    legs, plans = RouteLegs(PLACES, IDS, START, END), _plans()[0]
    for cols, plain, msg in (
        (legs, _legs_as_list(), route.RoutePlanRequest),
        (plans, _plans()[1], route.RoutePlanResponse),
    ):
        field = "RouteRequests" if msg is route.RoutePlanRequest else "RouteResponses"
        mine, theirs = msg(VehicleID=3, **{field: cols}), msg(VehicleID=3, **{field: plain})
        assert to_json(mine) == to_json(theirs)
        assert to_binary(mine) == to_binary(theirs)
        assert write_xml(mine) == write_xml(theirs)
        assert from_binary(to_binary(mine)) == theirs
        assert from_json(to_json(mine)) == theirs
        again = pickle.loads(pickle.dumps(cols))
        assert type(again) is type(cols) and again == plain


def test_columns_of_different_lengths_are_refused():
    with pytest.raises(ValueError):
        RouteLegs(PLACES, IDS, START[:2], END)
    with pytest.raises(ValueError):
        CostOnlyPlans(IDS, np.array([1, 2]))
