"""ImpactPointSearchTask (extended §2): a PointSearch flown to a loiter point kept clear of
keep-out zones, where the vehicle then flies the task's DesiredAction.

The point comes from a PointOfInterest (SearchLocationID > 0) or the task's SearchLocation; the
loiter point is DesiredAction.Location (the search location if none), moved out of keep-out zones
so the loiter circle stays clear. Options are approach headings as in §6.1; the camera is told to
stare at the search location from the first waypoint, so there is no active hook.
"""

from __future__ import annotations

import copy
import math

from services.geometry.finite import non_finite
from services.geometry.move_out import keep_out_polygons, move_out, r25
from services.messages import cmasi, impact, route, uxtask, vehicles
from services.tasks import task_geometry as geo
from services.tasks.payloads import gimbal_ids, has_camera
from services.tasks.task_service import OptionPlan, TaskService, register_task
from services.tasks.zone_limits import allowed_area, inside

MOVE_OUT_FACTOR = 1.5  # the loiter point goes 1.5 loiter radii beyond a keep-out boundary
INFEASIBLE_MS = (2**63 - 1) // 1000  # the cost the base gives an option no route reaches


def flyable(config: cmasi.EntityConfiguration) -> bool:
    """A vehicle whose nominal speed and altitude can make geometry and costs."""
    return (
        math.isfinite(config.NominalSpeed)
        and config.NominalSpeed > 0.0
        and math.isfinite(config.NominalAltitude)
    )


def on_earth(location: cmasi.Location3D) -> bool:
    """A reported position that geometry can use (telemetry can carry garbage)."""
    lat, lon = location.Latitude, location.Longitude
    return math.isfinite(lat) and math.isfinite(lon) and abs(lat) <= 90.0 and abs(lon) <= 360.0


def cost_ms(length_m: float, speed: float) -> int:
    """Flying time in ms, capped at the infeasible cost (absurd lengths or speeds)."""
    return int(min(length_m / speed * 1000.0, INFEASIBLE_MS))


def check_search_location(task: impact.ImpactPointSearchTask | impact.PatternSearchTask) -> str:
    """Why the task names no point at all ("" if it does); a POI is checked once bundled."""
    if task.SearchLocationID <= 0 and geo.missing(task.SearchLocation):
        return "SearchLocationID is 0 and there is no SearchLocation"
    return ""


def search_location(
    task: impact.ImpactPointSearchTask | impact.PatternSearchTask,
    points: dict[int, impact.PointOfInterest],
) -> tuple[cmasi.Location3D | None, str]:
    """(where the task looks, "") or (None, why not): the bundled PointOfInterest of a
    SearchLocationID > 0, else the task's own SearchLocation.

    The MDM comment says SearchLocation is used when the id is non-zero; the original does the
    opposite, which is also the only reading that makes sense (§2)."""
    pid = task.SearchLocationID
    if pid <= 0:
        return copy.deepcopy(task.SearchLocation), ""
    poi = points.get(pid)
    if poi is None:
        return None, (
            f"PointOfInterest {pid} (SearchLocationID) is unknown; send it before the task"
        )
    if geo.missing(poi.Location) or non_finite(poi.Location):
        return None, f"PointOfInterest {pid} has no usable Location"
    return copy.deepcopy(poi.Location), ""


@register_task
class ImpactPointSearchTaskService(TaskService):
    """Approach-heading options to the loiter point; the loiter is flown at the last waypoint."""

    TYPE_NAME = "ImpactPointSearchTaskService"
    TASK_TYPE = impact.ImpactPointSearchTask

    def __init__(self, context=None, name: str | None = None, task: cmasi.Task | None = None):
        super().__init__(context, name, task)
        self.search_location: cmasi.Location3D | None = None
        self.unresolved = ""

    def check_task(self, task: impact.ImpactPointSearchTask) -> str | None:
        return check_search_location(task) or None

    def start(self) -> None:
        """Resolve the point once, from what CreateNewService bundled (§1.1)."""
        super().start()
        self.search_location, self.unresolved = search_location(self.task, self.points)
        if self.unresolved:
            self.error(self.unresolved)

    def capable(self, config: cmasi.EntityConfiguration) -> bool:
        return flyable(config) and has_camera(config, self.task.DesiredWavelengthBands)

    def headings(self) -> list[float]:
        """Directions (from the loiter point) the vehicle may come from."""
        if self.task.StandoffDistance < 0.0:
            return [0.0]
        if self.task.ViewAngleList:
            samples = geo.wedge_samples(self.task.ViewAngleList, -90.0, 90.0)
            return list(dict.fromkeys(az for az, _ in samples))
        return geo.all_headings()

    def loiter_action(self, configs: list[cmasi.EntityConfiguration]) -> cmasi.LoiterAction:
        """The DesiredAction (a radius-0 loiter at the search location if none) with its
        location moved out of every keep-out zone the task knows.

        A radius-0 loiter is flown at the vehicle's own radius, so the ring that must stay clear
        is then the 25° bank turn of the fastest vehicle; the original uses 0 and leaves an inside
        point on the zone boundary."""
        given = self.task.DesiredAction
        action = copy.deepcopy(given) if given is not None else cmasi.LoiterAction()
        if given is not None and geo.missing(given.Location):
            self.warn("DesiredAction has no Location; it loiters at the search location")
        if given is None or geo.missing(given.Location):
            action.Location = copy.deepcopy(self.search_location)
        ring = float(action.Radius)
        if ring <= 0.0:
            ring = r25(max(c.NominalSpeed for c in configs))
        frame = self.context.frame
        polygons = keep_out_polygons(self.zones.values(), frame)
        action.Location = move_out(action.Location, polygons, ring, MOVE_OUT_FACTOR * ring, frame)
        return action

    def build_options(self, configs: list[cmasi.EntityConfiguration]) -> None:
        if self.search_location is None:
            self.error(f"no options: {self.unresolved}")
            return
        frame = self.context.frame
        action = self.loiter_action(configs)
        where = action.Location
        wn, we = geo.to_ne(frame, where)
        allowed = allowed_area(self, self.request_region())
        if not inside(allowed, wn, we):
            self.error(
                f"no options: the loiter point ({wn:.0f} m N, {we:.0f} m E) is outside the "
                f"airspace of operating region {self.request_region()}"
            )
            return
        standoff = float(self.task.StandoffDistance)
        for h in self.headings():
            heading = geo.norm_deg(h + 180.0)  # coming from direction h
            if standoff <= 0.0:
                plan = self.add_option(where, heading, where, heading, [c.ID for c in configs])
                plan.extra["loiter"] = action
                continue
            start_ne = (
                wn + standoff * math.cos(math.radians(h)),
                we + standoff * math.sin(math.radians(h)),
            )
            if not inside(allowed, *start_ne):
                self.warn(f"heading {h:g}°: the standoff point is not in allowed airspace")
                continue
            for group in self.speed_groups(configs):
                lead = group[0]
                start = geo.location(
                    frame, start_ne, lead.NominalAltitude, lead.NominalAltitudeType
                )
                leg = route.RouteConstraints(
                    RouteID=2,
                    StartLocation=start,
                    StartHeading=heading,
                    UseStartHeading=False,
                    EndLocation=where,
                    EndHeading=heading,
                    UseEndHeading=False,
                )
                cost = cost_ms(standoff, lead.NominalSpeed)  # ms; the original forgets ×1000
                plan = self.add_option(
                    start, heading, where, heading, [c.ID for c in group], cost, [leg]
                )
                plan.extra["loiter"] = action

    def adjust_waypoints(
        self,
        waypoints: list[cmasi.Waypoint],
        plan: OptionPlan,
        req: uxtask.TaskImplementationRequest,
    ) -> None:
        """The camera stares at the search location from the first waypoint; the last one
        carries the DesiredAction (a surface vehicle first gets a waypoint to hold at)."""
        if not waypoints:
            return
        config = self.configs[req.VehicleID]
        if self.task.DesiredAction is not None:
            action = copy.deepcopy(plan.extra["loiter"])
            if self.task_id not in action.AssociatedTaskList:
                action.AssociatedTaskList.append(self.task_id)
            surface = isinstance(config, vehicles.SurfaceVehicleConfiguration) or isinstance(
                self.states.get(req.VehicleID), vehicles.SurfaceVehicleState
            )
            waypoints[-1].AssociatedTasks = [self.task_id]
            if surface:
                hold = copy.deepcopy(waypoints[-1])
                hold.Number = waypoints[-1].Number + 1
                hold.NextWaypoint = hold.Number
                waypoints[-1].NextWaypoint = hold.Number
                waypoints.append(hold)
            last = waypoints[-1]
            action.Location.Altitude = last.Altitude
            action.Location.AltitudeType = last.AltitudeType
            last.VehicleActionList.append(action)
            last.TurnType = cmasi.TurnType.TurnShort
        gimbals = gimbal_ids(config)
        waypoints[0].VehicleActionList.append(
            cmasi.GimbalStareAction(
                PayloadID=gimbals[-1] if gimbals else 0,
                Starepoint=copy.deepcopy(self.search_location),
                Duration=0,
            )
        )
