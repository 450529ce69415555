"""A sequence of LMCP structs stored as numpy columns, one array per field.

An AssignmentCostMatrix of a large fleet holds millions of TaskOptionCost entries; as Python
objects they cost ~120 bytes and ~3 us each to make. :class:`StructColumns` keeps them as one
array per field and is still a ``Sequence`` of the struct: indexing and iteration materialise
objects on demand, so every codec (JSON, LMCP binary, XML), equality and the bus treat it as the
list it stands for, while readers that know it use :attr:`StructColumns.columns` directly.
Only structs whose fields are all scalar primitives can be stored this way.
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Iterator, Sequence
from typing import Generic, TypeVar, overload

import numpy as np

from services.messages.model import LmcpObject

T = TypeVar("T", bound=LmcpObject)

_DTYPES = {
    "bool": np.bool_,
    "byte": np.int64,
    "int16": np.int64,
    "uint16": np.int64,
    "int32": np.int64,
    "uint32": np.int64,
    "int64": np.int64,
    "real32": np.float64,
    "real64": np.float64,
}


def column_dtypes(cls: type[LmcpObject]) -> dict[str, type]:
    """The numpy dtype of each field of ``cls``; raises TypeError if a field cannot be a
    column (an array, a string, an enum or a nested object)."""
    out = {}
    for spec in cls.LMCP_FIELDS:
        dtype = _DTYPES.get(spec.type) if spec.kind == "prim" and not spec.array else None
        if dtype is None:
            raise TypeError(f"{cls.__name__}.{spec.name} ({spec.type}) cannot be a column")
        out[spec.name] = dtype
    return out


class RowSequence(Sequence[T], Generic[T]):
    """A sequence of structs made on demand from columns, equal to the list they stand for:
    subclasses say how to make row ``i`` and a slice."""

    __slots__ = ()

    @abstractmethod
    def _row(self, i: int) -> T: ...

    @abstractmethod
    def _rows(self, index: slice) -> RowSequence[T]: ...

    @overload
    def __getitem__(self, index: int) -> T: ...
    @overload
    def __getitem__(self, index: slice) -> RowSequence[T]: ...
    def __getitem__(self, index: int | slice) -> T | RowSequence[T]:
        if isinstance(index, slice):
            return self._rows(index)
        i = int(index)
        n = len(self)
        if i < 0:
            i += n
        if not 0 <= i < n:
            raise IndexError(f"row {index} of {n}")
        return self._row(i)

    def __iter__(self) -> Iterator[T]:
        return (self._row(i) for i in range(len(self)))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Sequence) or isinstance(other, str | bytes):
            return NotImplemented
        return len(other) == len(self) and all(a == b for a, b in zip(self, other, strict=True))

    __hash__ = None  # type: ignore[assignment]  # a sequence of values, compared by content

    def __repr__(self) -> str:
        return f"{type(self).__name__}({len(self)} rows)"


class StructColumns(RowSequence[T]):
    """``len`` structs of class ``cls``; a field not given is its default in every row."""

    __slots__ = ("_cls", "_columns", "_len")

    def __init__(self, cls: type[T], **columns: np.ndarray | Sequence) -> None:
        dtypes = column_dtypes(cls)
        unknown = set(columns) - set(dtypes)
        if unknown:
            raise TypeError(f"{cls.__name__} has no field {sorted(unknown)[0]}")
        lengths = {len(c) for c in columns.values()}
        if len(lengths) > 1:
            raise ValueError(f"{cls.__name__} columns of different lengths: {sorted(lengths)}")
        n = lengths.pop() if lengths else 0
        defaults = cls()
        cols: dict[str, np.ndarray] = {}
        for name, dtype in dtypes.items():
            if name in columns:
                arr = np.asarray(columns[name], dtype=dtype)
                if arr.ndim != 1:
                    raise ValueError(f"{cls.__name__}.{name}: a column must be one-dimensional")
            else:
                arr = np.full(n, getattr(defaults, name), dtype=dtype)
            arr.flags.writeable = False  # rows are values: a change would bypass the struct
            cols[name] = arr
        self._cls = cls
        self._columns = cols
        self._len = n

    @classmethod
    def from_objects(cls, struct: type[T], items: Sequence[T]) -> StructColumns[T]:
        """The columns of a list of structs (one Python pass per field)."""
        names = column_dtypes(struct)
        return cls(struct, **{n: [getattr(o, n) for o in items] for n in names})

    @property
    def struct(self) -> type[T]:
        return self._cls

    @property
    def columns(self) -> dict[str, np.ndarray]:
        """Field name → read-only array of that field, in row order."""
        return dict(self._columns)

    def __len__(self) -> int:
        return self._len

    def _rows(self, index: slice) -> StructColumns[T]:
        return StructColumns(self._cls, **{n: c[index] for n, c in self._columns.items()})

    def _row(self, i: int) -> T:
        return self._cls(**{n: c[i].item() for n, c in self._columns.items()})

    def __iter__(self) -> Iterator[T]:
        cls, names = self._cls, list(self._columns)
        chunk = 65536  # plain Python values a slice at a time: tolist() of all would double RAM
        for lo in range(0, self._len, chunk):
            values = [c[lo : lo + chunk].tolist() for c in self._columns.values()]
            for row in zip(*values, strict=True):
                yield cls(**dict(zip(names, row, strict=True)))

    def __eq__(self, other: object) -> bool:
        if isinstance(other, StructColumns):
            return other._cls is self._cls and all(
                np.array_equal(c, other._columns[n]) for n, c in self._columns.items()
            )
        return super().__eq__(other)

    __hash__ = None  # type: ignore[assignment]  # a sequence of values, compared by content

    def __repr__(self) -> str:
        return f"StructColumns({self._cls.__name__}, {self._len} rows)"

    def __reduce__(self) -> tuple:
        return (_rebuild, (self._cls, self._columns))


def _rebuild(cls: type[T], columns: dict[str, np.ndarray]) -> StructColumns[T]:
    return StructColumns(cls, **columns)


__all__ = ["RowSequence", "StructColumns", "column_dtypes"]
