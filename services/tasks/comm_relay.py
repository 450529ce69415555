"""CommRelayTask (uxas-tasks-extended §9): hold a vehicle halfway between a radio tower and the
entity (or destination) it must keep in touch with.

The supported point is the supported entity's latest position, or the task's
DestinationLocation when SupportedEntityID is 0; the tower is where its latest state says, else
its RadioTowerConfiguration's Position. Difference from the original: the tower and the supported
entity never get an option themselves (the original offers them one when EligibleEntities is
empty). Radio Range and Enabled are not used, as in the original.
"""

from __future__ import annotations

from services.messages import cmasi, impact
from services.tasks import task_geometry as geo
from services.tasks.dynamic_task import DynamicTaskService
from services.tasks.task_service import register_task


@register_task
class CommRelayTaskService(DynamicTaskService):
    """Options and re-plans at the midpoint of the tower and the supported point."""

    TYPE_NAME = "CommRelayTaskService"
    TASK_TYPE = impact.CommRelayTask

    def non_participants(self) -> set[int]:
        return {self.task.TowerID, self.task.SupportedEntityID} - {0}

    def start(self) -> None:
        super().start()
        if self.supported_point() is None:
            what = (
                "no DestinationLocation"
                if self.task.SupportedEntityID == 0
                else f"no state of supported entity {self.task.SupportedEntityID} yet"
            )
            self.warn(f"{what}; each vehicle's target is its own position until one is known")
        if self.tower_location() is None:
            self.warn(f"tower {self.task.TowerID} has neither a state nor a configuration yet")

    def supported_point(self) -> cmasi.Location3D | None:
        if self.task.SupportedEntityID == 0:
            return self.task.DestinationLocation
        state = self.states.get(self.task.SupportedEntityID)
        return None if state is None else state.Location

    def tower_location(self) -> cmasi.Location3D | None:
        state = self.states.get(self.task.TowerID)
        if state is not None:
            return state.Location
        config = self.configs.get(self.task.TowerID)
        if isinstance(config, impact.RadioTowerConfiguration):
            return config.Position
        return None

    def target(self, state: cmasi.EntityState) -> cmasi.Location3D | None:
        """The flat-earth midpoint of tower and supported point, at the vehicle's nominal
        altitude; the vehicle's own position while either end is unknown."""
        supported = self.supported_point()
        tower = self.tower_location()
        if supported is None or tower is None:
            return state.Location
        frame = self.context.frame
        (n1, e1), (n2, e2) = geo.to_ne(frame, tower), geo.to_ne(frame, supported)
        config = self.configs.get(state.ID)
        if config is not None:
            altitude, kind = float(config.NominalAltitude), config.NominalAltitudeType
        else:
            altitude, kind = state.Location.Altitude, state.Location.AltitudeType
        return geo.location(frame, ((n1 + n2) / 2.0, (e1 + e2) / 2.0), altitude, kind)
