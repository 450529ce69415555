"""MultiVehicleWatchTask (uxas-tasks-extended §7): a team of vehicles circles over a watched
entity and stares at it, re-centring the circle as the entity moves.

Also the shape BlockadeTask (§11) shares, :class:`TrackedTeamTask`: one option per requested
vehicle at the tracked entity's last location, and a composition that takes exactly
NumberVehicles of them.

Differences from the original, on purpose (§7 quirks):
- NumberVehicles is honoured: the composition takes N = min(NumberVehicles, vehicles) vehicles
  (the original assigns every requested vehicle).
- The tracked entity itself is never one of the team.
- No tracked-entity state: an error and TaskPlanOptions without options (the original sends
  nothing and the request times out).
- The loiter command goes out when the vehicle becomes active and then only when the watched
  entity has moved more than 50 m since the last command to that vehicle (the original sends one
  on every state), with the 25° bank radius R25 (the original overwrites it with 300 m).
"""

from __future__ import annotations

import abc
import itertools
import math

from services.geometry.move_out import r25
from services.messages import cmasi, impact, uxtask
from services.tasks import task_geometry as geo
from services.tasks.holding import HOVERING, endless_loiter
from services.tasks.payloads import gimbal_ids
from services.tasks.task_service import OptionPlan, TaskService, register_task

RECOMMAND_M = 50.0  # how far the tracked entity moves before a vehicle is commanded anew
MAX_TEAMS = 64  # alternatives offered when only some of the vehicles are needed


def teams(vehicle_ids: list[int], size: int, cap: int = MAX_TEAMS) -> list[tuple[int, ...]]:
    """The ``size``-vehicle teams in lexicographic order of the (sorted) ids, at most ``cap``."""
    return list(itertools.islice(itertools.combinations(sorted(vehicle_ids), size), cap))


def team_option_ids(team_list: list[tuple[int, ...]]) -> list[list[int]]:
    """OptionIDs for each vehicle of each team: the entity id for its first team, then the id
    plus M, 2M… for its later ones (M the power of ten above every id), so that no option
    appears twice in the composition, which the process algebra forbids (§4), and the vehicle
    stays readable in the id (OptionID mod M)."""
    top = max((v for team in team_list for v in team), default=0)
    step = 10 ** max(1, len(str(abs(top))))
    seen: dict[int, int] = {}
    out = []
    for team in team_list:
        ids = []
        for v in team:
            ids.append(v + step * seen.get(v, 0))
            seen[v] = seen.get(v, 0) + 1
        out.append(ids)
    return out


class TrackedTeamTask(TaskService):
    """NumberVehicles vehicles, each with its own option at a tracked entity's last location."""

    def __init__(self, context=None, name: str | None = None, task: cmasi.Task | None = None):
        super().__init__(context, name, task)
        self.commanded_at: dict[int, tuple[float, float]] = {}  # last commanded point (N, E)

    @abc.abstractmethod
    def tracked_id(self) -> int:
        """The entity the team works on (WatchedEntityID, BlockedEntityID)."""

    def team_size(self) -> int:
        return max(1, int(self.task.NumberVehicles))

    def eligible_ids(self) -> list[int]:
        ids = super().eligible_ids()
        tracked = self.tracked_id()
        wanted = self.request.OriginalRequest.EntityList if self.request else []
        if tracked in wanted:
            self.warn(f"entity {tracked} is the tracked entity; it is not one of the team")
        return [v for v in ids if v != tracked]

    def tracked_state(self) -> cmasi.EntityState | None:
        return self.states.get(self.tracked_id())

    def build_options(self, configs: list[cmasi.EntityConfiguration]) -> None:
        state = self.tracked_state()
        if state is None:
            self.error(f"no EntityState of entity {self.tracked_id()}; no options")
            return
        ids = sorted(c.ID for c in configs)
        size = min(self.team_size(), len(ids))
        team_list = teams(ids, size)
        possible = math.comb(len(ids), size)
        if possible > len(team_list):
            self.warn(f"{possible} teams of {size} possible; the first {len(team_list)} offered")
        for k, (team, option_ids) in enumerate(
            zip(team_list, team_option_ids(team_list), strict=True)
        ):
            for vid, oid in zip(team, option_ids, strict=True):
                where = _copy_location(state.Location)
                plan = self.add_option(
                    where, state.Heading, where, state.Heading, [vid], option_id=oid
                )
                plan.extra["team"] = k

    def composition(self, plans: list[OptionPlan]) -> str:
        """``.(…)`` of the whole team when every vehicle is needed, else ``+( .(…) .(…) … )``
        over the teams (the order `.` sets is not time-enforced: the team works together)."""
        if not plans:
            return ""
        by_team: dict[int, list[OptionPlan]] = {}
        for p in plans:
            by_team.setdefault(p.extra["team"], []).append(p)
        parts = []
        for k in sorted(by_team):
            members = sorted(by_team[k], key=lambda p: p.option.EligibleEntities)
            parts.append(".(" + " ".join(f"p{p.option.OptionID}" for p in members) + ")")
        return parts[0] if len(parts) == 1 else "+(" + " ".join(parts) + ")"

    def adjust_waypoints(
        self,
        waypoints: list[cmasi.Waypoint],
        plan: OptionPlan,
        req: uxtask.TaskImplementationRequest,
    ) -> None:
        """The arrival waypoint holds the vehicle there, on task, until the task's own command
        (loiter or block mission) replaces it. The original flies straight on to the untagged
        terminal copy, so on a real link the task 'completes' before that command is flown."""
        config = self.configs.get(req.VehicleID)
        if not waypoints or config is None:
            return
        last = waypoints[-1]
        where = cmasi.Location3D(
            Latitude=last.Latitude,
            Longitude=last.Longitude,
            Altitude=last.Altitude,
            AltitudeType=last.AltitudeType,
        )
        last.VehicleActionList.append(endless_loiter(config, where, self.task_id))

    def needs_command(self, vid: int, location: tuple[float, float], first: bool) -> bool:
        """Whether ``vid`` needs a new command for ``location`` (north, east), remembering it."""
        last = self.commanded_at.get(vid)
        if not first and last is not None and math.dist(last, location) <= RECOMMAND_M:
            return False
        self.commanded_at[vid] = location
        return True

    def stares(self, vid: int, where: cmasi.Location3D) -> list[cmasi.GimbalStareAction]:
        """One endless GimbalStareAction at ``where`` per gimbal of the vehicle."""
        config = self.configs.get(vid)
        return [
            cmasi.GimbalStareAction(
                PayloadID=pid,
                Starepoint=_copy_location(where),
                Duration=-1,
                AssociatedTaskList=[self.task_id],
            )
            for pid in (gimbal_ids(config) if config is not None else [])
        ]

    def speed_of(self, state: cmasi.EntityState) -> float:
        config = self.configs.get(state.ID)
        return float(config.NominalSpeed) if config is not None else float(state.Groundspeed)


@register_task
class MultiVehicleWatchTaskService(TrackedTeamTask):
    """The team flies to the watched entity, then circles it (one shared circle, as the
    original: LoiterAction has no phase to space several watchers around it) and stares."""

    TYPE_NAME = "MultiVehicleWatchTaskService"
    TASK_TYPE = impact.MultiVehicleWatchTask

    def tracked_id(self) -> int:
        return int(self.task.WatchedEntityID)

    def while_active(self, state: cmasi.EntityState, first: bool) -> None:
        watched = self.tracked_state()
        if watched is None:
            return
        where = geo.to_ne(self.context.frame, watched.Location)
        if not self.needs_command(state.ID, where, first):
            return
        loiter = self.loiter(state, watched.Location)
        self.command(state.ID, [loiter, *self.stares(state.ID, watched.Location)])

    def loiter(self, state: cmasi.EntityState, centre: cmasi.Location3D) -> cmasi.LoiterAction:
        """Circle (hover, for ground and surface vehicles) over ``centre`` at the vehicle's
        current altitude, for ever."""
        speed = self.speed_of(state)
        ground = isinstance(self.configs.get(state.ID), HOVERING)
        return cmasi.LoiterAction(
            LoiterType=cmasi.LoiterType.Hover if ground else cmasi.LoiterType.Circular,
            Radius=0.0 if ground else r25(speed),
            Direction=cmasi.LoiterDirection.CounterClockwise,
            Duration=-1,
            Airspeed=speed,
            Location=cmasi.Location3D(
                Latitude=centre.Latitude,
                Longitude=centre.Longitude,
                Altitude=state.Location.Altitude,
                AltitudeType=state.Location.AltitudeType,
            ),
            AssociatedTaskList=[self.task_id],
        )


def _copy_location(loc: cmasi.Location3D) -> cmasi.Location3D:
    return cmasi.Location3D(
        Latitude=loc.Latitude,
        Longitude=loc.Longitude,
        Altitude=loc.Altitude,
        AltitudeType=loc.AltitudeType,
    )
