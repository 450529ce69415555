"""What every service of one scenario shares: the UxAS entity id and where the scenario lives."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from services.geometry.frame import LocalFrame

if TYPE_CHECKING:
    from services.automation_diagram import AutomationDiagram


@dataclass
class ScenarioContext:
    """Scenario-wide facts handed to each service when it is built (never process-wide state)."""

    entity_id: int = 100
    entity_type: str = "Aircraft"
    base_dir: Path = field(default_factory=Path.cwd)
    frame: LocalFrame = field(default_factory=lambda: LocalFrame(0.0, 0.0))
    # where AutomationDiagramDataService hands each diagram (the gcs draws it); None: nowhere
    diagram_sink: Callable[[AutomationDiagram], None] | None = None
