"""What every route planner answers a RoutePlanRequest with: the response (return-to-sender),
and for a request it cannot serve, an error status plus every leg marked failed, so that no
requester waits for an answer that will not come."""

from __future__ import annotations

from collections.abc import Sequence

from services.messages import cmasi, route
from services.service import Service


def not_found(reason: str) -> list[cmasi.KeyValuePair]:
    """The RouteError of a leg with no route."""
    return [cmasi.KeyValuePair(Key="RouteNotFound", Value=reason)]


def failed(route_id: int, reason: str) -> route.RoutePlan:
    """A leg with no route: cost -1 and the reason."""
    return route.RoutePlan(RouteID=route_id, RouteCost=-1, RouteError=not_found(reason))


def refuse(planner: Service, req: route.RoutePlanRequest, why: str) -> None:
    """Report why the request cannot be planned and answer it with every leg failed."""
    planner.status(
        cmasi.ServiceStatusType.Error,
        planner.TYPE_NAME,
        f"RoutePlanRequest {req.RequestID}: {why}",
    )
    answer(planner, req, [failed(c.RouteID, why) for c in req.RouteRequests])


def answer(planner: Service, req: route.RoutePlanRequest, plans: Sequence[route.RoutePlan]) -> None:
    """Reply to the requester with the plans, one per RouteConstraints, in order."""
    planner.reply(
        route.RoutePlanResponse(
            ResponseID=req.RequestID,
            AssociatedTaskID=req.AssociatedTaskID,
            VehicleID=req.VehicleID,
            OperatingRegion=req.OperatingRegion,
            RouteResponses=plans,
        )
    )
