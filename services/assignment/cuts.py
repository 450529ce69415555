"""Where a search's clock stopped it, kept so that a rerun stops at the same points.

The assignment search is deterministic but for its time checks. Each phase the budget ends
leaves a cut, (clock reading, limit); :class:`CutClock` gives a rerun the same answers at the
same readings, however fast the machine. A helper's chain of walks keeps its own (:class:`Helper`).
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class Helper:
    """How a helper's chain of walks went: where its clock cut it, or ``lost`` if its answer
    never came back (the search then kept its own)."""

    cuts: list[tuple[int, float]] = field(default_factory=list)
    lost: bool = False


class CutClock:
    """A clock that replays recorded cuts: reading number ``n`` (counting from 1, as the search
    counts) returns the limit of the last cut at or before ``n``, else 0, so each time check the
    search makes gives the answer it gave when the cuts were recorded."""

    def __init__(self, cuts: list[tuple[int, float]], readings: int = 0) -> None:
        self.cuts = sorted(cuts)
        self.readings = readings  # readings already made (a helper's chain starts mid-search)

    def __call__(self) -> float:
        self.readings += 1
        now = 0.0
        for reading, limit in self.cuts:
            if reading > self.readings:
                break
            now = limit
        return now
