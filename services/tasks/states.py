"""The nine states of a task in the assignment pipeline."""

from __future__ import annotations

import enum


class TaskState(enum.IntEnum):
    """Where a task is in the assignment pipeline (wiki's nine states)."""

    Init = 0
    Idle = 1
    SensorRequest = 2
    OptionRoutes = 3
    OptionsPublished = 4
    FinalRoutes = 5
    OptionSelected = 6
    Active = 7
    Completed = 8
