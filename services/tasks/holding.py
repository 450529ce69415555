"""Holding on task: the endless loiter that a task which never ends (Watch, Escort, the team
tasks) puts on its last waypoint, so the vehicle stays there, on task, instead of flying on to
the untagged terminal copy."""

from __future__ import annotations

from services.geometry.move_out import r25
from services.messages import cmasi, vehicles

HOVERING = (vehicles.GroundVehicleConfiguration, vehicles.SurfaceVehicleConfiguration)


def endless_loiter(
    config: cmasi.EntityConfiguration, where: cmasi.Location3D, task_id: int
) -> cmasi.LoiterAction:
    """Endless counter-clockwise loiter at ``where`` (ground and surface vehicles: hover), at the
    vehicle's nominal speed on the 25° bank turn radius."""
    hover = isinstance(config, HOVERING)
    return cmasi.LoiterAction(
        LoiterType=cmasi.LoiterType.Hover if hover else cmasi.LoiterType.Circular,
        Radius=0.0 if hover else r25(config.NominalSpeed),
        Direction=cmasi.LoiterDirection.CounterClockwise,
        Duration=-1,
        Airspeed=float(config.NominalSpeed),
        Location=where,
        AssociatedTaskList=[task_id],
    )
