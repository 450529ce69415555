"""Cyclic garbage collection paused while many small acyclic messages are built."""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def gc_paused() -> Iterator[None]:
    """No cyclic garbage collection meanwhile: building hundreds of thousands of small
    acyclic messages would trigger full collections of the whole (large) heap again and
    again for nothing."""
    paused = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if paused:
            gc.enable()
