"""Scenario time for the services: a timer heap that is advanced explicitly.

Services never read the wall clock. Tests advance a :class:`Clock` by hand; the live station
uses a :class:`WallClock`, which maps wall time (times a speed-up factor) to scenario time and is
advanced to it by the station's loop, so both run the very same timer code.
"""

from __future__ import annotations

import heapq
import itertools
import time
from collections.abc import Callable
from dataclasses import dataclass, field


@dataclass(order=True)
class Timer:
    """A pending callback; ``cancel()`` it to stop it (periodic timers re-arm themselves)."""

    due_ms: int
    seq: int
    callback: Callable[[], None] = field(compare=False)
    period_ms: int | None = field(default=None, compare=False)
    cancelled: bool = field(default=False, compare=False)

    def cancel(self) -> None:
        self.cancelled = True


class Clock:
    """Manual scenario clock in integer milliseconds."""

    def __init__(self, start_ms: int = 0):
        self._now = int(start_ms)
        self._heap: list[Timer] = []
        self._seq = itertools.count()

    def now_ms(self) -> int:
        return self._now

    def call_at(self, t_ms: int, callback: Callable[[], None]) -> Timer:
        timer = Timer(max(int(t_ms), self._now), next(self._seq), callback)
        heapq.heappush(self._heap, timer)
        return timer

    def call_later(self, delay_ms: int, callback: Callable[[], None]) -> Timer:
        return self.call_at(self._now + int(delay_ms), callback)

    def call_every(
        self, period_ms: int, callback: Callable[[], None], first_ms: int | None = None
    ) -> Timer:
        """Call ``callback`` every ``period_ms``, first at ``first_ms`` (default: one period on)."""
        if period_ms <= 0:
            raise ValueError(f"timer period must be positive, got {period_ms} ms")
        first = self._now + period_ms if first_ms is None else first_ms
        timer = self.call_at(first, callback)
        timer.period_ms = int(period_ms)
        return timer

    def next_due(self) -> int | None:
        while self._heap and self._heap[0].cancelled:
            heapq.heappop(self._heap)
        return self._heap[0].due_ms if self._heap else None

    def fire_next(self) -> bool:
        """Advance to the earliest timer and run it; False if there is none."""
        if self.next_due() is None:
            return False
        timer = heapq.heappop(self._heap)
        self._now = max(self._now, timer.due_ms)
        if timer.period_ms is not None:
            timer.due_ms += timer.period_ms
            timer.seq = next(self._seq)
            heapq.heappush(self._heap, timer)
        timer.callback()
        return True

    def set_now(self, t_ms: int) -> None:
        """Move time forward without firing anything (the caller fires due timers first)."""
        self._now = max(self._now, int(t_ms))

    def advance_to(self, t_ms: int) -> None:
        """Fire every timer due up to ``t_ms`` in order, then stand at ``t_ms``."""
        while (due := self.next_due()) is not None and due <= t_ms:
            self.fire_next()
        self.set_now(t_ms)


class WallClock(Clock):
    """Scenario time that follows the wall clock, sped up ``speedup`` times."""

    def __init__(self, speedup: float = 1.0, start_ms: int = 0):
        if speedup <= 0:
            raise ValueError(f"speed-up must be positive, got {speedup}")
        super().__init__(start_ms)
        self.speedup = speedup
        self._origin = time.monotonic()
        self._start = start_ms

    def wall_ms(self) -> int:
        """The scenario time the wall clock says it is now."""
        return self._start + int((time.monotonic() - self._origin) * 1000.0 * self.speedup)

    def resync(self) -> None:
        """Let scenario time run on from where it stands now (after a wait that should not
        count, such as connecting to the vehicles)."""
        self._origin = time.monotonic()
        self._start = self._now

    def seconds_until(self, t_ms: int) -> float:
        """Wall seconds until scenario time ``t_ms``."""
        return max(0.0, (t_ms - self.wall_ms()) / 1000.0 / self.speedup)
