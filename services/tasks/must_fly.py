"""MustFlyTask (§6.5): pass over a point, from whichever direction suits the plan."""

from __future__ import annotations

from services.messages import cmasi, route, uxtask
from services.tasks import task_geometry as geo
from services.tasks.task_service import OptionPlan, TaskService, register_task

MUST_FLY_COST_MS = 1


@register_task
class MustFlyTaskService(TaskService):
    """16 heading options at the point; implemented as a straight-in transition."""

    TYPE_NAME = "MustFlyTaskService"
    TASK_TYPE = cmasi.MustFlyTask

    def check_task(self, task: cmasi.MustFlyTask) -> str | None:
        return "no Position" if geo.missing(task.Position) else None

    def build_options(self, configs: list[cmasi.EntityConfiguration]) -> None:
        where = self.task.Position
        ids = [c.ID for c in configs]
        for h in geo.all_headings():
            self.add_option(where, h, where, h, ids, MUST_FLY_COST_MS)

    def transition_leg(
        self, req: uxtask.TaskImplementationRequest, plan: OptionPlan
    ) -> route.RouteConstraints:
        """Arrive from wherever the vehicle is, heading straight at the point."""
        frame = self.context.frame
        leg = super().transition_leg(req, plan)
        leg.UseEndHeading = False
        leg.EndHeading = geo.bearing_deg(
            geo.to_ne(frame, req.StartPosition), geo.to_ne(frame, self.task.Position)
        )
        return leg

    def adjust_waypoints(
        self,
        waypoints: list[cmasi.Waypoint],
        plan: OptionPlan,
        req: uxtask.TaskImplementationRequest,
    ) -> None:
        """Fly at the point's altitude when the task asks for it (the original always does)."""
        if not self.task.UseAltitude:
            return
        for wp in waypoints:
            wp.Altitude = self.task.Position.Altitude
            wp.AltitudeType = self.task.Position.AltitudeType
