"""What `gcs plan` writes besides JSON: QGroundControl .plan files and a Rerun recording."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from gcs.mission_items import mission_items, region_zones
from gcs.qgc_plan import plan_document
from services.messages import cmasi
from services.scenario import Scenario


@dataclass
class World:
    """The scenario's entities, zones, regions and tasks, by id (last message wins)."""

    configs: dict[int, cmasi.EntityConfiguration] = field(default_factory=dict)
    states: dict[int, cmasi.EntityState] = field(default_factory=dict)
    keep_in: dict[int, cmasi.KeepInZone] = field(default_factory=dict)
    keep_out: dict[int, cmasi.KeepOutZone] = field(default_factory=dict)
    regions: dict[int, cmasi.OperatingRegion] = field(default_factory=dict)
    tasks: dict[int, cmasi.Task] = field(default_factory=dict)
    requests: list[cmasi.AutomationRequest] = field(default_factory=list)

    @classmethod
    def of(cls, scenario: Scenario) -> World:
        w = cls()
        for obj in scenario.objects():
            if isinstance(obj, cmasi.EntityConfiguration):
                w.configs[obj.ID] = obj
            elif isinstance(obj, cmasi.EntityState):
                w.states[obj.ID] = obj
            elif isinstance(obj, cmasi.KeepInZone):
                w.keep_in[obj.ZoneID] = obj
            elif isinstance(obj, cmasi.KeepOutZone):
                w.keep_out[obj.ZoneID] = obj
            elif isinstance(obj, cmasi.OperatingRegion):
                w.regions[obj.ID] = obj
            elif isinstance(obj, cmasi.Task):
                w.tasks[obj.TaskID] = obj
            elif isinstance(obj, cmasi.AutomationRequest):
                w.requests.append(obj)
        return w

    def zones_for(self, region_id: int, vehicle_id: int | None = None):
        return region_zones(self.regions.get(region_id), self.keep_in, self.keep_out, vehicle_id)


def write_plan_dir(
    folder: Path,
    scenario: Scenario,
    world: World,
    answered: list[tuple[cmasi.AutomationRequest | None, cmasi.AutomationResponse]],
) -> list[Path]:
    """One .plan per vehicle and response; named vehicle_<ID>.plan (request_<k>_… if several)."""
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    frame = scenario.context.frame
    for k, (request, response) in enumerate(answered, start=1):
        region = request.OperatingRegion if request is not None else 0
        for cmd in response.MissionCommandList:
            if cmd is None:
                continue
            keep_in, keep_out = world.zones_for(region, cmd.VehicleID)
            state = world.states.get(cmd.VehicleID)
            loc = state.Location if state is not None else cmasi.Location3D()
            cfg = world.configs.get(cmd.VehicleID)
            doc = plan_document(
                mission_items(cmd),
                (loc.Latitude, loc.Longitude, loc.Altitude),
                keep_in,
                keep_out,
                frame,
                cruise_speed=cfg.NominalSpeed if cfg is not None and cfg.NominalSpeed else 22.0,
            )
            name = f"vehicle_{cmd.VehicleID}.plan"
            if len(answered) > 1:
                name = f"request_{k}_{name}"
            path = folder / name
            path.write_text(json.dumps(doc, indent=1) + "\n")
            written.append(path)
    return written


def write_plan_rrd(
    path: str,
    scenario: Scenario,
    world: World,
    answered: list[tuple[cmasi.AutomationRequest | None, cmasi.AutomationResponse]],
) -> None:
    """A Rerun recording of the plan: zones, tasks and each vehicle's route on a map view."""
    from gcs.viz import Viz

    viz = Viz(rrd=path)
    frame = scenario.context.frame
    viz.zones(world.keep_in.values(), world.keep_out.values(), frame)
    viz.tasks(world.tasks.values(), frame)
    for v, s in sorted(world.states.items()):
        viz.position(v, s.Location.Latitude, s.Location.Longitude)
    for k, (_, response) in enumerate(answered, start=1):
        viz.set_time(k)
        viz.plan(m for m in response.MissionCommandList if m is not None)
        viz.event(f"plan {k}: {len(response.MissionCommandList)} mission(s)")
    viz.close()
