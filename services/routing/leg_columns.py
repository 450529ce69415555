"""The cost-only legs of a cost matrix and their answers, held as columns.

A 2 x 72 lines matrix asks ~21k RouteConstraints between ~300 distinct places and gets ~21k
RoutePlans back; making those objects and reading them again cost ~70 ms of a 1 s `gcs plan`
(~1 s on 20 x 200). :class:`RouteLegs` and :class:`CostOnlyPlans` are still the ``Sequence``
of structs the messages declare, so every codec, the bus log, equality and any planner that
does not know them see exactly the list they stand for (rows are made on demand); the
visibility planner and the aggregator, which do know them, read the arrays.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from services.messages import cmasi, route
from services.messages.columns import RowSequence

Place = tuple[cmasi.Location3D, float]  # a location and the heading there


class RouteLegs(RowSequence[route.RouteConstraints]):
    """RouteConstraints from place ``start[i]`` to place ``end[i]`` of a place table."""

    __slots__ = ("places", "ids", "start", "end", "_lat_lon")

    def __init__(
        self, places: Sequence[Place], ids: np.ndarray, start: np.ndarray, end: np.ndarray
    ) -> None:
        self.places = list(places)
        self.ids = np.asarray(ids, dtype=np.int64)
        self.start = np.asarray(start, dtype=np.int64)
        self.end = np.asarray(end, dtype=np.int64)
        if not len(self.ids) == len(self.start) == len(self.end):
            raise ValueError("RouteLegs columns of different lengths")
        self._lat_lon: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.ids)

    def _row(self, i: int) -> route.RouteConstraints:
        (a, ha), (b, hb) = self.places[self.start[i]], self.places[self.end[i]]
        return route.RouteConstraints(
            RouteID=int(self.ids[i]), StartLocation=a, StartHeading=ha, EndLocation=b, EndHeading=hb
        )

    def _rows(self, index: slice) -> RouteLegs:
        return RouteLegs(self.places, self.ids[index], self.start[index], self.end[index])

    def lat_lon(self) -> np.ndarray:
        """(start lat, start lon, end lat, end lon) of every leg, one row each."""
        if self._lat_lon is None:
            ll = np.array([(p.Latitude, p.Longitude) for p, _ in self.places], dtype=float).reshape(
                -1, 2
            )
            self._lat_lon = np.concatenate([ll[self.start], ll[self.end]], axis=1)
        return self._lat_lon

    def __reduce__(self) -> tuple:
        return (RouteLegs, (self.places, self.ids, self.start, self.end))


class CostOnlyPlans(RowSequence[route.RoutePlan]):
    """Cost-only RoutePlans: RouteID and RouteCost per row; the rows in ``errors`` (legs with
    no route, cost -1) carry their RouteError."""

    __slots__ = ("ids", "costs", "errors")

    def __init__(
        self,
        ids: np.ndarray,
        costs: np.ndarray,
        errors: dict[int, list[cmasi.KeyValuePair]] | None = None,
    ) -> None:
        self.ids = np.asarray(ids, dtype=np.int64)
        self.costs = np.asarray(costs, dtype=np.int64)
        if len(self.ids) != len(self.costs):
            raise ValueError("CostOnlyPlans columns of different lengths")
        self.errors = dict(errors or {})

    def __len__(self) -> int:
        return len(self.ids)

    def _row(self, i: int) -> route.RoutePlan:
        return route.RoutePlan(
            RouteID=int(self.ids[i]),
            RouteCost=int(self.costs[i]),
            RouteError=list(self.errors.get(i, ())),
        )

    def _rows(self, index: slice) -> CostOnlyPlans:
        rows = range(len(self))[index]
        errors = {k: self.errors[r] for k, r in enumerate(rows) if r in self.errors}
        return CostOnlyPlans(self.ids[index], self.costs[index], errors)

    def __reduce__(self) -> tuple:
        return (CostOnlyPlans, (self.ids, self.costs, self.errors))


__all__ = ["CostOnlyPlans", "Place", "RouteLegs"]
