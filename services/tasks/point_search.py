"""PointSearchTask (§6.1): look at a point from one of 16 (or the wedges') approach headings."""

from __future__ import annotations

import math

from services.messages import cmasi, route
from services.tasks import task_geometry as geo
from services.tasks.payloads import gimbal_ids, has_camera
from services.tasks.task_service import TaskService, register_task


@register_task
class CmasiPointSearchTaskService(TaskService):
    """Options are approach headings; with a standoff the on-task leg flies in to the point."""

    TYPE_NAME = "CmasiPointSearchTaskService"
    TASK_TYPE = cmasi.PointSearchTask
    TAG_TRANSITION = True  # as the original: the approach itself is on task

    def check_task(self, task: cmasi.PointSearchTask) -> str | None:
        if geo.missing(task.SearchLocation):
            return "no SearchLocation"
        return None

    def capable(self, config: cmasi.EntityConfiguration) -> bool:
        return has_camera(config, self.task.DesiredWavelengthBands)

    def headings(self) -> list[float]:
        """Directions (from the point) the vehicle may come from."""
        if self.task.ViewAngleList:
            return [az for az, _ in geo.wedge_samples(self.task.ViewAngleList, -90.0, 90.0)]
        return geo.all_headings()

    def build_options(self, configs: list[cmasi.EntityConfiguration]) -> None:
        frame = self.context.frame
        target = self.task.SearchLocation
        tn, te = geo.to_ne(frame, target)
        standoff = float(self.task.StandoffDistance)
        ids = [c.ID for c in configs]
        for h in self.headings():
            heading = geo.norm_deg(h + 180.0)
            if standoff <= 0.0:
                self.add_option(target, heading, target, heading, ids)
                continue
            start_ne = (
                tn + standoff * math.cos(math.radians(h)),
                te + standoff * math.sin(math.radians(h)),
            )
            for group in self.speed_groups(configs):
                speed = group[0].NominalSpeed
                start = geo.location(
                    frame, start_ne, group[0].NominalAltitude, group[0].NominalAltitudeType
                )
                leg = route.RouteConstraints(
                    RouteID=2,
                    StartLocation=start,
                    StartHeading=heading,
                    UseStartHeading=False,
                    EndLocation=target,
                    EndHeading=heading,
                    UseEndHeading=False,
                )
                cost = int(standoff / speed * 1000.0) if speed > 0 else 0
                self.add_option(start, heading, target, heading, [c.ID for c in group], cost, [leg])

    def while_active(self, state: cmasi.EntityState, first: bool) -> None:
        """Stare at the point once the vehicle is on task."""
        config = self.configs.get(state.ID)
        if not first or config is None:
            return
        gimbals = gimbal_ids(config)
        stare = cmasi.GimbalStareAction(
            AssociatedTaskList=[self.task_id],
            PayloadID=gimbals[-1] if gimbals else 0,
            Starepoint=self.task.SearchLocation,
        )
        self.command(state.ID, [stare])
