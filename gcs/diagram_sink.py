"""Where AutomationDiagrams go (`--diagram-dir`, the cfg's AutomationDiagramDataService).

Kept apart from the drawing (gcs/diagram.py) so that a plan that draws nothing never imports
matplotlib, which alone costs most of a second of `gcs plan`'s start; the service's module
(6 ms) is imported only when there is a diagram to make.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from services.automation_diagram import AutomationDiagram
    from services.scenario import Scenario

NAME = re.compile(r"^(\d{4})_")
SERVICE_TYPE = "AutomationDiagramDataService"  # its cfg Type (a test holds it to the service's)
DEFAULT_DIR = "AutomationDiagramDataService"  # the original's work folder name


def install_diagram_sink(scenario: Scenario, directory: str | Path) -> list[Path]:
    """Have the scenario's AutomationDiagramDataService write every diagram into ``directory``
    as ``NNNN_AutomationDiagram_ID<request>.svg`` and ``.png`` (NNNN: the next 4-digit number
    there); returns the list the written paths are appended to."""
    folder = Path(directory)
    written: list[Path] = []
    name = scenario.path.stem

    def sink(diagram: AutomationDiagram) -> None:
        folder.mkdir(parents=True, exist_ok=True)
        stem = f"{next_number(folder):04d}_AutomationDiagram_ID{diagram.request_id}"
        from gcs.diagram import render

        named = dataclasses.replace(diagram, scenario=name)
        written.extend(render(named, folder / f"{stem}.png"))

    scenario.context.diagram_sink = sink
    return written


def diagrams_for(scenario: Scenario, directory: str | None) -> list[Path] | None:
    """What `--diagram-dir` means: diagrams go to ``directory``, or, when the cfg lists an
    AutomationDiagramDataService and no directory is given, to ./AutomationDiagramDataService/
    as OpenUxAS writes them into its work folder; None when neither asks for diagrams. With a
    directory the run gets the service even where the scenario does not list it."""
    listed = any(el.get("Type") == SERVICE_TYPE for el in scenario.services)
    if directory is None and not listed:
        return None
    return install_diagram_sink(scenario, directory or DEFAULT_DIR)


def next_number(folder: Path) -> int:
    """One more than the highest 4-digit prefix in the folder (1 in an empty one)."""
    found = [int(m.group(1)) for p in folder.iterdir() if (m := NAME.match(p.name))]
    return max(found, default=0) + 1
