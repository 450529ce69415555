"""RouteAggregatorService: fans route requests out to the planners and gathers the answers.

Two roles, as in UxAS. The *aggregator* turns a multi-vehicle RouteRequest into one
RoutePlanRequest per vehicle (to the ``GroundPathPlanner`` or ``AircraftPathPlanner`` group) and
publishes one RouteResponse once every plan is back. The *collector* turns a
UniqueAutomationRequest plus the TaskPlanOptions of its tasks into vehicle→option and
option→option legs and publishes the AssignmentCostMatrix (which legs, and the matrix from the
answers: ``cost_matrix``). Every job is keyed by request id, so several may be in flight at
once; options are kept per (request, task), not per task only, and a matrix is built once per
request. ``MergeEquivalentOptions`` (default true) gives options that differ by heading only one
column; ``ShareVehicleLegs`` (default true) asks the option→option legs once per group of
vehicles that plan alike and once per pair of places. Both off give the full matrix.
``PruneDominatedOptions`` (default true) first asks the legs between the options of each task
and drops the options another one of the task dominates (``dominance``), then asks the
matrix legs of the rest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from services.geometry.zones import to_xy
from services.messages import cmasi, route, uxtask, vehicles
from services.routing.cost_matrix import (
    MatrixJob,
    cost_matrix,
    kept_options,
    matrix_requests,
    plan_key,
    prepare,
    pure_alternatives,
)
from services.routing.dominance import dominance_requests, drop_dominated
from services.routing.leg_columns import CostOnlyPlans
from services.service import Service, register

AIRCRAFT_GROUP = "AircraftPathPlanner"
GROUND_GROUP = "GroundPathPlanner"
FIRST_ROUTE_ID = 1_000_000


@dataclass
class _RouteJob:
    """A RouteRequest waiting for its vehicles' plans."""

    request: route.RouteRequest
    plan_ids: list[int] = field(default_factory=list)
    answers: dict[int, route.RoutePlanResponse] = field(default_factory=dict)


@register
class RouteAggregatorService(Service):
    TYPE_NAME = "RouteAggregatorService"

    def configure(self, element=None, **attrs: str) -> None:
        super().configure(element, **attrs)
        self.fast_plan = bool(self.param("FastPlan", False, bool))
        self.merge_options = bool(self.param("MergeEquivalentOptions", True, bool))
        self.share_legs = bool(self.param("ShareVehicleLegs", True, bool))
        self.prune_dominated = bool(self.param("PruneDominatedOptions", True, bool))

    def start(self) -> None:
        if not hasattr(self, "fast_plan"):
            self.configure()
        self.configs: dict[int, cmasi.EntityConfiguration] = {}
        self.states: dict[int, cmasi.EntityState] = {}
        self.requests: dict[int, uxtask.UniqueAutomationRequest] = {}
        self.options: dict[tuple[int, int], uxtask.TaskPlanOptions] = {}
        self.built: set[int] = set()
        self.route_jobs: dict[int, _RouteJob] = {}
        self.matrix_jobs: dict[int, MatrixJob] = {}
        self.owner: dict[int, tuple[str, int]] = {}  # plan request id -> (role, job id)
        self._next_plan_id = 1
        self._next_route_id = FIRST_ROUTE_ID
        self.on(cmasi.EntityConfiguration, self._on_config)
        self.on(cmasi.EntityState, self._on_state)
        self.on(uxtask.UniqueAutomationRequest, self._on_unique_request)
        self.on(uxtask.TaskPlanOptions, self._on_options)
        self.on(route.RouteRequest, self._on_route_request)
        self.on(route.RoutePlanResponse, self._on_plan_response)

    def busy(self) -> bool:
        return bool(self.owner)

    def _on_config(self, cfg: cmasi.EntityConfiguration) -> None:
        self.configs[cfg.ID] = cfg

    def _on_state(self, state: cmasi.EntityState) -> None:
        self.states[state.ID] = state

    # -- planning -----------------------------------------------------------------------------
    def _claim(self, req: route.RoutePlanRequest, role: str, job: int) -> int:
        """Give a plan request its id and remember whose it is."""
        req.RequestID = self._next_plan_id
        self._next_plan_id += 1
        self.owner[req.RequestID] = (role, job)
        return req.RequestID

    def _dispatch(self, req: route.RoutePlanRequest) -> None:
        """Send a claimed request to the planner group of its vehicle's kind."""
        cfg = self.configs.get(req.VehicleID)
        if isinstance(cfg, vehicles.GroundVehicleConfiguration):
            if self.fast_plan:
                self._on_plan_response(self._euclidean(req, cfg))
            else:
                self.send(req, GROUND_GROUP)
        else:
            self.send(req, AIRCRAFT_GROUP)

    def _euclidean(
        self, req: route.RoutePlanRequest, cfg: cmasi.EntityConfiguration
    ) -> route.RoutePlanResponse:
        """Straight-line plans for FastPlan ground vehicles, at the vehicle's own speed."""
        frame = self.context.frame
        speed = float(cfg.NominalSpeed)
        plans = []
        for c in req.RouteRequests:
            a, b = to_xy(frame, c.StartLocation), to_xy(frame, c.EndLocation)
            cost = int(math.dist(a, b) / speed * 1000) if speed > 0 else -1
            plan = route.RoutePlan(RouteID=c.RouteID, RouteCost=cost)
            if not req.IsCostOnlyRequest and speed > 0:
                plan.Waypoints = [
                    cmasi.Waypoint(
                        Latitude=p.Latitude,
                        Longitude=p.Longitude,
                        Altitude=p.Altitude,
                        AltitudeType=p.AltitudeType,
                    )
                    for p in (c.StartLocation, c.EndLocation)
                ]
            plans.append(plan)
        return route.RoutePlanResponse(
            ResponseID=req.RequestID,
            AssociatedTaskID=req.AssociatedTaskID,
            VehicleID=req.VehicleID,
            OperatingRegion=req.OperatingRegion,
            RouteResponses=plans,
        )

    def _on_plan_response(self, resp: route.RoutePlanResponse) -> None:
        who = self.owner.pop(resp.ResponseID, None)
        if who is None:
            return  # not one of ours
        role, job_id = who
        if role == "route":
            job = self.route_jobs[job_id]
            job.answers[resp.ResponseID] = resp
            if len(job.answers) == len(job.plan_ids):
                del self.route_jobs[job_id]
                routes = [job.answers[i] for i in job.plan_ids]
                self.publish(route.RouteResponse(ResponseID=job_id, Routes=routes))
        else:
            mjob = self.matrix_jobs[job_id]
            mjob.plan_ids.discard(resp.ResponseID)
            plans = resp.RouteResponses
            if isinstance(plans, CostOnlyPlans):
                mjob.costs.update(zip(plans.ids.tolist(), plans.costs.tolist(), strict=True))
            else:
                for plan in plans:
                    mjob.costs[plan.RouteID] = plan.RouteCost
            if not mjob.plan_ids:
                self._round_done(mjob)

    # -- aggregator role ----------------------------------------------------------------------
    def _on_route_request(self, req: route.RouteRequest) -> None:
        if req.RequestID in self.route_jobs:
            self.status(
                cmasi.ServiceStatusType.Warning,
                self.TYPE_NAME,
                f"RouteRequest {req.RequestID} is already being planned; duplicate ignored",
            )
            return
        ids = list(req.VehicleID) or sorted(self.states)
        job = _RouteJob(req)
        self.route_jobs[req.RequestID] = job
        plans = [
            route.RoutePlanRequest(
                AssociatedTaskID=req.AssociatedTaskID,
                VehicleID=vid,
                OperatingRegion=req.OperatingRegion,
                RouteRequests=list(req.RouteRequests),
                IsCostOnlyRequest=req.IsCostOnlyRequest,
            )
            for vid in ids
        ]
        job.plan_ids = [self._claim(p, "route", req.RequestID) for p in plans]
        for p in plans:
            self._dispatch(p)
        if not ids:
            del self.route_jobs[req.RequestID]
            self.publish(route.RouteResponse(ResponseID=req.RequestID))

    # -- collector role -----------------------------------------------------------------------
    def _on_unique_request(self, req: uxtask.UniqueAutomationRequest) -> None:
        if req.RequestID in self.built or req.RequestID in self.matrix_jobs:
            return
        self.requests[req.RequestID] = req
        self._try_build(req.RequestID)

    def _on_options(self, opts: uxtask.TaskPlanOptions) -> None:
        rid = opts.CorrespondingAutomationRequestID
        if rid in self.built:
            return  # the matrix of that request is already done
        self.options[(rid, opts.TaskID)] = opts
        if rid in self.requests:
            self._try_build(rid)

    def _try_build(self, rid: int) -> None:
        req = self.requests[rid]
        tasks = req.OriginalRequest.TaskList
        if any((rid, t) not in self.options for t in tasks):
            return
        del self.requests[rid]
        self.built.add(rid)
        ar = req.OriginalRequest
        if not ar.EntityList:
            ar.EntityList = sorted(self.states)
        starts = {p.EntityID: (p.PlanningPosition, p.PlanningHeading) for p in req.PlanningStates}
        plans = [self.options[(rid, t)] for t in tasks]
        pick = kept_options if self.merge_options else (lambda p: list(p.Options))
        options = [o for p in plans for o in pick(p)]
        # a task whose options are only alternatives never flies one option after another of
        # its own, so those legs are not asked for
        chained = {p.TaskID for p in plans if not pure_alternatives(p)}
        job = MatrixJob(req, chained)
        self.matrix_jobs[rid] = job
        fleet = []
        for vid in ar.EntityList:
            if vid in starts:
                start, heading = starts[vid]
            elif vid in self.states:
                start, heading = self.states[vid].Location, self.states[vid].Heading
            else:
                self.status(
                    cmasi.ServiceStatusType.Warning,
                    self.TYPE_NAME,
                    f"request {rid}: vehicle {vid} has no state; left out of the cost matrix",
                )
                continue
            fleet.append((vid, plan_key(vid, self.configs.get(vid)), start, heading))
        prepare(job, fleet, options, self.share_legs)
        first = dominance_requests(job, self._route_id) if self.prune_dominated else []
        if first:
            job.pruning = True
            self._ask(job, first)
        else:
            self._ask(job, matrix_requests(job, self._route_id))

    def _ask(self, job: MatrixJob, plan_list: list[route.RoutePlanRequest]) -> None:
        """Claim and send one round of a matrix job's requests (none: the round is done)."""
        rid = job.request.RequestID
        for plan in plan_list:
            job.plan_ids.add(self._claim(plan, "matrix", rid))
        if not plan_list:
            self._round_done(job)
        for plan in plan_list:
            self._dispatch(plan)

    def _round_done(self, job: MatrixJob) -> None:
        """After the dominance legs, ask the matrix legs of the options kept; after those,
        publish the matrix."""
        if job.pruning:
            job.pruning = False
            drop_dominated(job)
            self._ask(job, matrix_requests(job, self._route_id))
        else:
            self._finish_matrix(job)

    def _route_id(self) -> int:
        rid = self._next_route_id
        self._next_route_id += 1
        return rid

    def _finish_matrix(self, job: MatrixJob) -> None:
        rid = job.request.RequestID
        self.matrix_jobs.pop(rid, None)
        matrix, missing = cost_matrix(job)
        self.publish(matrix)
        for key in [k for k in self.options if k[0] == rid]:
            del self.options[key]
        info = cmasi.ServiceStatusType.Information
        if missing:
            key = "RoutesNotFound - [VehicleId](StartTaskId,StartOptionId)-(EndTaskId,EndOptionId)"
            self.status(info, key, "".join(missing))
        else:
            self.status(info, "AssignmentMatrix - full")
