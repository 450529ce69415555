"""How a task answers a TaskImplementationRequest (§6.7): the chosen option's legs and the
transition from the vehicle are routed with waypoints, then assembled into numbered, tagged
waypoints ending in the untagged terminal copy.

A mixin of TaskService: it uses the task's stores, routing round trip and publishing.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from services.messages import cmasi, route, uxtask
from services.tasks import implementation
from services.tasks.states import TaskState

if TYPE_CHECKING:
    from services.tasks.task_service import OptionPlan


class TaskImplementing:
    """TaskImplementationRequest → routes → TaskImplementationResponse."""

    def _on_implementation_request(self, req: uxtask.TaskImplementationRequest) -> None:
        if req.TaskID != self.task_id:
            return
        plans = self.options_by_request.get(req.CorrespondingAutomationRequestID, self.options)
        plan = plans.get(req.OptionID)
        config = self.configs.get(req.VehicleID)
        if plan is None or config is None:
            what = f"option {req.OptionID}" if plan is None else f"vehicle {req.VehicleID}"
            self.error(f"implementation request {req.RequestID}: unknown {what}")
            self._respond(req, plan, [], req.StartPosition, req.StartHeading, req.StartTime)
            return
        self._go(TaskState.FinalRoutes)
        legs = [_renumbered(leg, k + 2) for k, leg in enumerate(plan.legs)] + [
            self.transition_leg(req, plan)
        ]
        self.request_routes(
            req.VehicleID,
            legs,
            False,
            req.RegionID,
            lambda r: self._implement(req, plan, config, r),
        )

    def _implement(
        self,
        req: uxtask.TaskImplementationRequest,
        plan: OptionPlan,
        config: cmasi.EntityConfiguration,
        resp: route.RoutePlanResponse,
    ) -> None:
        by_id = {p.RouteID: p for p in resp.RouteResponses}
        wanted = range(1, len(plan.legs) + 2)
        failed = [k for k in wanted if k not in by_id or by_id[k].RouteCost < 0]
        if failed:
            self.error(
                f"vehicle {req.VehicleID} option {plan.option.OptionID}: no route for "
                f"leg(s) {failed} (1 = transition)"
            )
            self._respond(req, plan, [], req.StartPosition, req.StartHeading, req.StartTime)
            return
        routes = [(k, by_id[k].Waypoints, k != 1 or self.TAG_TRANSITION) for k in wanted]
        waypoints = implementation.assemble(routes, req.StartingWaypointID, config, self.task_id)
        self.adjust_waypoints(waypoints, plan, req)
        implementation.finish(waypoints, self.task_id)
        on_task = self.on_task_time(plan, [by_id[k].RouteCost for k in wanted if k != 1])
        final_time = req.StartTime + by_id[1].RouteCost + on_task
        opt = plan.option
        self._respond(req, plan, waypoints, opt.EndLocation, opt.EndHeading, final_time)
        self._go(TaskState.OptionSelected)

    def _respond(self, req, plan, waypoints, location, heading, final_time) -> None:
        self.publish(
            uxtask.TaskImplementationResponse(
                ResponseID=req.RequestID,
                CorrespondingAutomationRequestID=req.CorrespondingAutomationRequestID,
                TaskID=self.task_id,
                OptionID=req.OptionID,
                VehicleID=req.VehicleID,
                TaskWaypoints=waypoints,
                FinalLocation=location,
                FinalHeading=heading,
                FinalTime=int(final_time),
            )
        )


def _renumbered(leg: route.RouteConstraints, route_id: int) -> route.RouteConstraints:
    return leg.with_changes(RouteID=route_id)
