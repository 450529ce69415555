"""Sorted distinct values of an array, without numpy importing numpy.ma for it."""

from __future__ import annotations

import numpy as np


def distinct(values: np.ndarray) -> np.ndarray:
    """np.unique(values). Asked for the inverse too: np.unique without any return_* flag
    first asks numpy.ma whether the array is masked, and importing numpy.ma for that is
    ~12 ms of a `gcs plan` that otherwise never needs it."""
    return np.unique(values, return_inverse=True)[0]
