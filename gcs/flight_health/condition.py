"""A condition that is reported once when it starts and once when it clears."""

from __future__ import annotations

RAISED, CLEARED = "raised", "cleared"


class Condition:
    """Raised once ``bad`` has held for ``hold_ms`` of scenario time; cleared at the first sample
    it no longer holds. ``update`` answers RAISED or CLEARED on those two samples only."""

    def __init__(self, hold_ms: int = 0) -> None:
        self.hold_ms = hold_ms
        self.active = False
        self._bad_since: int | None = None

    def update(self, bad: bool, t_ms: int) -> str | None:
        if not bad:
            self._bad_since = None
            if self.active:
                self.active = False
                return CLEARED
            return None
        if self._bad_since is None:
            self._bad_since = t_ms
        if not self.active and t_ms - self._bad_since >= self.hold_ms:
            self.active = True
            return RAISED
        return None
