"""Travel times as one dense table per vehicle, and a read-only Mapping view over them.

A 20-vehicle, 200-task matrix has millions of legs: a dict of them costs ~100 bytes and a
Python step per leg, so :func:`from_messages` builds per-vehicle numpy tables straight from
the matrix's columns. The table of a vehicle covers only the options it has legs with (area
options are per vehicle, so one table over every option would be mostly empty).
"""

from __future__ import annotations

from collections.abc import ItemsView, Iterator, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

START = -1  # the "from" of a leg that leaves a vehicle's start


@dataclass(frozen=True, eq=False)
class VehicleTravel:
    """``times[i, j]``: ms from ``options[i]`` (row ``len(options)``: the vehicle's start) to
    ``options[j]``, -1 where there is no leg. ``options`` are instance option indices,
    ascending; ``local[k]`` is the position of option index ``k`` in them, or -1."""

    options: np.ndarray
    times: np.ndarray
    local: np.ndarray

    @property
    def start(self) -> int:
        """The row of the vehicle's start."""
        return len(self.options)


def vehicle_tables(
    n: int,
    count: int,
    vehicle: np.ndarray,
    frm: np.ndarray,
    to: np.ndarray,
    ms: np.ndarray,
) -> list[VehicleTravel]:
    """The tables of ``count`` vehicles from legs given as arrays: vehicle position, from
    (option index or :data:`START`), to (option index) and ms; of several legs with the same
    ends the last counts, and a negative one is no leg (as a dict filled in that order)."""
    order = np.argsort(vehicle, kind="stable")
    bounds = np.searchsorted(vehicle[order], np.arange(count + 1))
    tables = []
    for vi in range(count):
        rows = order[bounds[vi] : bounds[vi + 1]]
        f, t, d = frm[rows], to[rows], ms[rows]
        if len(rows):
            seen = _table(n, f, t, np.zeros(len(rows), dtype=np.int64))  # every option named
            m = seen.start
            flat = np.where(f == START, m, seen.local[np.maximum(f, 0)]) * m + seen.local[t]
            last = np.full((m + 1) * m, -1, dtype=np.int64)
            np.maximum.at(last, flat, np.arange(len(rows)))  # the last of equal legs wins
            keep = (last[flat] == np.arange(len(rows))) & (d >= 0)
            f, t, d = f[keep], t[keep], d[keep]
        tables.append(_table(n, f, t, d))
    return tables


def _table(n: int, f: np.ndarray, t: np.ndarray, d: np.ndarray) -> VehicleTravel:
    named = np.zeros(n, dtype=bool)
    named[t] = True
    named[f[f != START]] = True
    options = np.flatnonzero(named)
    local = np.full(n, -1, dtype=np.int64)
    local[options] = np.arange(len(options))
    m = len(options)
    times = np.full((m + 1, m), -1, dtype=np.int64)
    times[np.where(f == START, m, local[np.maximum(f, 0)]), local[t]] = d
    times.flags.writeable = False
    return VehicleTravel(options, times, local)


def tables_from_dict(
    vehicles: Sequence[int], n: int, travel: Mapping[tuple[int, int, int], int]
) -> list[VehicleTravel]:
    """The tables of a ``(vehicle, from, to) → ms`` dict (small instances)."""
    vindex = {v: i for i, v in enumerate(vehicles)}
    legs = [(vindex[v], a, b, t) for (v, a, b), t in travel.items() if v in vindex]
    cols = np.array(legs, dtype=np.int64).reshape(-1, 4).T
    return vehicle_tables(n, len(vehicles), *cols)


class TravelView(Mapping[tuple[int, int, int], int]):
    """``(vehicle, from, to) → ms`` over per-vehicle tables, with the keys and values the
    instance's dict would have (legs with no route are absent)."""

    def __init__(self, vehicles: Sequence[int], tables: Sequence[VehicleTravel]) -> None:
        self._vehicles = list(vehicles)
        self._tables = list(tables)
        self._index = {v: i for i, v in enumerate(self._vehicles)}

    def __getitem__(self, key: tuple[int, int, int]) -> int:
        v, frm, to = key
        vi = self._index.get(v)
        if vi is None:
            raise KeyError(key)
        tab = self._tables[vi]
        j = tab.local[to] if 0 <= to < len(tab.local) else -1
        i = tab.start if frm == START else (tab.local[frm] if 0 <= frm < len(tab.local) else -1)
        if i < 0 or j < 0 or tab.times[i, j] < 0:
            raise KeyError(key)
        return int(tab.times[i, j])

    def _triples(self) -> Iterator[tuple[tuple[int, int, int], int]]:
        for v, tab in zip(self._vehicles, self._tables, strict=True):
            rows, cols = np.nonzero(tab.times >= 0)
            frm = np.append(tab.options, START)[rows].tolist()
            to = tab.options[cols].tolist()
            for a, b, t in zip(frm, to, tab.times[rows, cols].tolist(), strict=True):
                yield (v, a, b), t

    def __iter__(self) -> Iterator[tuple[int, int, int]]:
        return (k for k, _ in self._triples())

    def __len__(self) -> int:
        return sum(int(np.count_nonzero(t.times >= 0)) for t in self._tables)

    def items(self) -> ItemsView:
        return _Items(self)

    def __reduce__(self) -> tuple:
        return (TravelView, (self._vehicles, self._tables))


class _Items(ItemsView):
    """The view's items without a lookup per key."""

    def __iter__(self) -> Iterator[tuple[tuple[int, int, int], int]]:
        return self._mapping._triples()  # type: ignore[attr-defined]
