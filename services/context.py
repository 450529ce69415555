"""What every service of one scenario shares: the UxAS entity id and where the scenario lives."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from services.geometry.frame import LocalFrame


@dataclass
class ScenarioContext:
    """Scenario-wide facts handed to each service when it is built (never process-wide state)."""

    entity_id: int = 100
    entity_type: str = "Aircraft"
    base_dir: Path = field(default_factory=Path.cwd)
    frame: LocalFrame = field(default_factory=lambda: LocalFrame(0.0, 0.0))
