"""AutomationDiagramDataService (uxas-tasks-extended §15.3): a picture of each planned request.

On every UniqueAutomationResponse of a request it has seen, the service gathers what a person
needs to judge the plan (the request's zones, each task's geometry, each vehicle's start and
route) into a plain :class:`AutomationDiagram` in local metres and hands it to the context's
``diagram_sink``; the gcs draws it (gcs/diagram.py). Services stay pure, so where the original
writes XML files and plotting scripts into its work directory, this one only collects: with no
sink it does nothing. Missing items (an unknown task, zone or entity) are noted in the diagram,
not fatal. Sandbox requests are drawn too, marked as such, as the original draws them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from services.geometry.frame import LocalFrame
from services.messages import LmcpObject, cmasi, impact, uxtask
from services.service import Service, register
from services.tasks.task_geometry import boundary_ne

XY = tuple[float, float]  # (east, north) metres in the scenario's local frame


@dataclass
class ZoneOutline:
    zone_id: int
    keep_out: bool
    ring: list[XY]
    label: str = ""


@dataclass
class TaskFigure:
    """A task's geometry: points, lines and area rings it is about, and the entities it
    follows (watched, blocked, escorted, relayed, towers) by id."""

    task_id: int
    kind: str  # the LMCP type name, e.g. "LoiterTask"
    label: str
    points: list[XY] = field(default_factory=list)
    lines: list[list[XY]] = field(default_factory=list)
    areas: list[list[XY]] = field(default_factory=list)
    entities: list[tuple[int, XY]] = field(default_factory=list)


@dataclass
class RoutePoint:
    number: int
    east: float
    north: float
    tasks: tuple[int, ...] = ()
    loiter_radius: float = 0.0  # a LoiterAction there (0: none)


@dataclass
class VehicleRoute:
    vehicle_id: int
    start: XY | None  # the planning state, else the last EntityState; None if unknown
    start_heading: float
    waypoints: list[RoutePoint] = field(default_factory=list)  # in flight order


@dataclass
class AutomationDiagram:
    request_id: int
    frame: LocalFrame
    region_id: int
    sandbox: bool
    requested_ms: int
    answered_ms: int
    keep_in: list[ZoneOutline] = field(default_factory=list)
    keep_out: list[ZoneOutline] = field(default_factory=list)
    tasks: list[TaskFigure] = field(default_factory=list)
    vehicles: list[VehicleRoute] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # missing items, response errors
    scenario: str = ""  # set by whoever draws it


@register
class AutomationDiagramDataService(Service):
    TYPE_NAME = "AutomationDiagramDataService"

    def start(self) -> None:
        self.states: dict[int, cmasi.EntityState] = {}
        self.requests: dict[int, tuple[int, uxtask.UniqueAutomationRequest]] = {}
        self.regions: dict[int, cmasi.OperatingRegion] = {}
        self.zones: dict[int, cmasi.AbstractZone] = {}
        self.tasks: dict[int, cmasi.Task] = {}
        self.areas: dict[int, impact.AreaOfInterest] = {}
        self.lines: dict[int, impact.LineOfInterest] = {}
        self.points: dict[int, impact.PointOfInterest] = {}
        self.on(cmasi.EntityState, lambda m: self.states.__setitem__(m.ID, m))
        self.on(cmasi.OperatingRegion, lambda m: self.regions.__setitem__(m.ID, m))
        self.on(cmasi.AbstractZone, lambda m: self.zones.__setitem__(m.ZoneID, m))
        self.on(cmasi.Task, lambda m: self.tasks.__setitem__(m.TaskID, m))
        self.on(impact.AreaOfInterest, lambda m: self.areas.__setitem__(m.AreaID, m))
        self.on(impact.LineOfInterest, lambda m: self.lines.__setitem__(m.LineID, m))
        self.on(impact.PointOfInterest, lambda m: self.points.__setitem__(m.PointID, m))
        self.on(
            uxtask.UniqueAutomationRequest,
            lambda m: self.requests.__setitem__(m.RequestID, (self.now_ms(), m)),
        )
        self.on(uxtask.UniqueAutomationResponse, self._response)

    def _response(self, msg: uxtask.UniqueAutomationResponse) -> None:
        sink = self.context.diagram_sink
        known = self.requests.get(msg.ResponseID)
        if sink is None or known is None:
            return
        sink(self.diagram(known[1], msg, known[0]))

    # -- gathering ------------------------------------------------------------------------------
    def diagram(
        self,
        request: uxtask.UniqueAutomationRequest,
        response: uxtask.UniqueAutomationResponse,
        requested_ms: int = 0,
    ) -> AutomationDiagram:
        """Everything about one planned request, in local (east, north) metres."""
        original = request.OriginalRequest or cmasi.AutomationRequest()
        answer = response.OriginalResponse or cmasi.AutomationResponse()
        d = AutomationDiagram(
            request_id=request.RequestID,
            frame=self.context.frame,
            region_id=original.OperatingRegion,
            sandbox=request.SandBoxRequest,
            requested_ms=requested_ms,
            answered_ms=self.now_ms(),
        )
        self._zones(d, original.OperatingRegion)
        for tid in original.TaskList:
            task = self.tasks.get(tid)
            if task is None:
                d.notes.append(f"task {tid} unknown")
            else:
                d.tasks.append(self._task_figure(task, d.notes))
        missions = {m.VehicleID: m for m in answer.MissionCommandList if m is not None}
        planned = {p.EntityID: p for p in request.PlanningStates}
        listed = list(original.EntityList) or sorted(self.states)
        for vid in sorted(set(listed) | set(missions)):
            d.vehicles.append(self._vehicle(vid, planned.get(vid), missions.get(vid), d.notes))
        d.notes += [f"{kv.Key}: {kv.Value.strip()}" for kv in answer.Info]
        return d

    def _zones(self, d: AutomationDiagram, region_id: int) -> None:
        if region_id == 0:
            ids = sorted(self.zones)
        else:
            region = self.regions.get(region_id)
            if region is None:
                d.notes.append(f"operating region {region_id} unknown")
                return
            ids = sorted({*region.KeepInAreas, *region.KeepOutAreas})
        for zid in ids:
            zone = self.zones.get(zid)
            if zone is None:
                d.notes.append(f"zone {zid} of region {region_id} unknown")
                continue
            ring = self._ring(zone.Boundary)
            if len(ring) < 3:
                d.notes.append(f"zone {zid} has no drawable boundary")
                continue
            out = isinstance(zone, cmasi.KeepOutZone)
            outline = ZoneOutline(zid, out, ring, zone.Label)
            (d.keep_out if out else d.keep_in).append(outline)

    def _vehicle(self, vid, planning, mission, notes) -> VehicleRoute:
        state = self.states.get(vid)
        start, heading = None, 0.0
        if planning is not None and planning.PlanningPosition is not None:
            start, heading = self._xy(planning.PlanningPosition), planning.PlanningHeading
        elif state is not None:
            start, heading = self._xy(state.Location), state.Heading
        else:
            notes.append(f"vehicle {vid} has no state")
        route = VehicleRoute(vid, start, float(heading))
        for w in _flight_order(mission) if mission is not None else []:
            p = self._xy(w)
            if p is None:
                continue
            radius = max(
                (a.Radius for a in w.VehicleActionList if isinstance(a, cmasi.LoiterAction)),
                default=0.0,
            )
            tasks = tuple(sorted(set(w.AssociatedTasks)))
            route.waypoints.append(RoutePoint(w.Number, p[0], p[1], tasks, max(radius, 0.0)))
        return route

    def _task_figure(self, task: cmasi.Task, notes: list[str]) -> TaskFigure:
        kind = type(task).LMCP_NAME
        fig = TaskFigure(task.TaskID, kind, task.Label or f"{kind} {task.TaskID}")

        def point(loc: cmasi.Location3D | None) -> None:
            p = self._xy(loc)
            if p is not None:
                fig.points.append(p)

        def line(locs: list[cmasi.Location3D]) -> None:
            pts = [p for p in (self._xy(x) for x in locs) if p is not None]
            if len(pts) >= 2:
                fig.lines.append(pts)

        def area(geometry: cmasi.AbstractGeometry | None) -> None:
            ring = self._ring(geometry)
            if len(ring) >= 3:
                fig.areas.append(ring)

        def circle(loc: cmasi.Location3D | None, radius: float) -> None:
            if loc is not None and radius > 0:
                area(cmasi.Circle(CenterPoint=loc, Radius=radius))

        def entity(eid: int, role: str) -> None:
            state = self.states.get(eid)
            p = self._xy(state.Location) if state is not None else None
            if p is None:
                notes.append(f"task {task.TaskID}: {role} entity {eid} has no state")
            else:
                fig.entities.append((eid, p))

        def interest(store: dict, ident: int, what: str) -> LmcpObject | None:
            found = store.get(ident)
            if found is None:
                notes.append(f"task {task.TaskID}: {what} {ident} unknown")
            return found

        if isinstance(task, cmasi.PointSearchTask):
            point(task.SearchLocation)
        elif isinstance(task, cmasi.MustFlyTask):
            point(task.Position)
        elif isinstance(task, cmasi.LineSearchTask):
            line(task.PointList)
        elif isinstance(task, cmasi.AreaSearchTask):
            area(task.SearchArea)
        elif isinstance(task, cmasi.LoiterTask):
            action = task.DesiredAction or cmasi.LoiterAction()
            point(action.Location)
            circle(action.Location, action.Radius)
        elif isinstance(task, impact.ImpactPointSearchTask | impact.PatternSearchTask):
            where = task.SearchLocation
            if task.SearchLocationID > 0:
                poi = interest(self.points, task.SearchLocationID, "point of interest")
                where = poi.Location if poi is not None else where
            point(where)
            if isinstance(task, impact.PatternSearchTask):
                circle(where, task.Extent)
        elif isinstance(task, impact.ImpactLineSearchTask):
            loi = interest(self.lines, task.LineID, "line of interest")
            line(loi.Line if loi is not None else [])
        elif isinstance(task, impact.AngledAreaSearchTask):
            aoi = interest(self.areas, task.SearchAreaID, "area of interest")
            area(aoi.Area if aoi is not None else None)
        elif isinstance(task, impact.WatchTask | impact.MultiVehicleWatchTask):
            entity(task.WatchedEntityID, "watched")
        elif isinstance(task, impact.BlockadeTask):
            entity(task.BlockedEntityID, "blocked")
            point(task.ProtectedLocation)
        elif isinstance(task, impact.EscortTask):
            entity(task.SupportedEntityID, "escorted")
            if task.RouteID:
                loi = interest(self.lines, task.RouteID, "route line")
                line(loi.Line if loi is not None else [])
            line(list(task.PrescribedWaypoints))
        elif isinstance(task, impact.CommRelayTask):
            entity(task.SupportedEntityID, "supported")
            point(task.DestinationLocation)
            if task.TowerID:
                entity(task.TowerID, "tower")
        elif isinstance(task, impact.CordonTask):
            point(task.CordonLocation)
            circle(task.CordonLocation, task.StandoffDistance)
        elif isinstance(task, uxtask.RendezvousTask):
            for s in task.RendezvousStates:
                point(s.PlanningPosition)
        return fig

    # -- geometry -------------------------------------------------------------------------------
    def _xy(self, loc: cmasi.Location3D | None) -> XY | None:
        if loc is None:
            return None
        n, e = self.context.frame.to_ne(loc.Latitude, loc.Longitude)
        return (e, n) if math.isfinite(n) and math.isfinite(e) else None

    def _ring(self, geometry: cmasi.AbstractGeometry | None) -> list[XY]:
        pts = [(e, n) for n, e in boundary_ne(self.context.frame, geometry)]
        return [p for p in pts if math.isfinite(p[0]) and math.isfinite(p[1])]


def _flight_order(mission: cmasi.MissionCommand) -> list[cmasi.Waypoint]:
    """Waypoints from FirstWaypoint along NextWaypoint; list order if the links break off."""
    wps = [w for w in mission.WaypointList if w is not None]
    by_number = {w.Number: w for w in wps}
    order, seen = [], set()
    n = mission.FirstWaypoint if mission.FirstWaypoint in by_number else None
    if n is None and wps:
        n = wps[0].Number
    while n in by_number and n not in seen:
        seen.add(n)
        order.append(by_number[n])
        n = by_number[n].NextWaypoint
    return order if len(order) == len(wps) else wps
