"""BlockadeTask (uxas-tasks-extended §11): NumberVehicles vehicles put themselves between a blocked
entity and the location it threatens, side by side across its path, and stay there.

Options and composition are MultiVehicleWatch's (:class:`TrackedTeamTask`). Once a vehicle is on
task it is sent its own two-waypoint mission to its block point, the second waypoint loitering
there with the gimbals staring at the blocked entity.

Differences from the original, on purpose (§11 quirks):
- The vehicles abreast are offset Standoff·(k − (n − 1)/2) across the path (k = active vehicles
  with a greater id, n = active vehicles, this one included from its first active state), so
  the line is centred on the path: two vehicles at ±Standoff/2 (the original: 0 and −Standoff).
- A new MissionCommand only when the block point has moved more than 50 m from the one last
  sent to that vehicle (the original sends one on every state update).
- A vehicle within 10 m of the standoff point but just farther than it from the protected
  location blocks at the standoff point (the original tests the distance first and sends it
  back to the protected location).
"""

from __future__ import annotations

import math

from services.messages import cmasi, impact
from services.tasks import task_geometry as geo
from services.tasks.holding import HOVERING
from services.tasks.multi_vehicle_watch import TrackedTeamTask
from services.tasks.task_service import register_task

DEFAULT_PROTECTED_WEST_M = 100.0  # no ProtectedLocation: the point 100 m west of the entity
AT_ENEMY_M = 10.0
AIR_LOITER_M = 300.0
UNKNOWN_LOITER_M = 100.0


def block_point(
    blocked: tuple[float, float],
    protected: tuple[float, float],
    standoff: float,
    vehicle: tuple[float, float],
) -> tuple[float, float]:
    """Where on the segment protected → blocked (all (north, east)) the vehicle should block.

    With E = blocked − protected and e = |E| − standoff (the point ``standoff`` short of the
    entity): the protected point itself when |E| ≤ standoff; the point e when the vehicle is
    within 10 m of it; the protected point when the vehicle is farther than e from it (checked
    after the 10 m, unlike the original, so that a vehicle just past e stays there instead of
    being sent back to the protected point); else the point of the segment
    as far from the vehicle as from point e, which the vehicle reaches no later than the entity
    (the original's isosceles construction, angle β = π − 2δ, solved in closed form)."""
    en, ee = blocked[0] - protected[0], blocked[1] - protected[1]
    dist = math.hypot(en, ee)
    if dist <= standoff or dist == 0.0:
        return protected
    un, ue = en / dist, ee / dist
    e = dist - standoff
    vn, ve = vehicle[0] - protected[0], vehicle[1] - protected[1]
    along, across = vn * un + ve * ue, -vn * ue + ve * un
    if math.hypot(e - along, across) < AT_ENEMY_M:
        f = 1.0  # tested first: the original sends a vehicle just past e back to O (quirk)
    elif math.hypot(along, across) > e:
        f = 0.0
    else:
        # |e − x| = |(along, across) − (x, 0)|; e − along > 0 here since |v| ≤ e and v ≠ (e, 0)
        x = (e * e - along * along - across * across) / (2.0 * (e - along))
        f = max(0.0, x) / e
    return protected[0] + f * e * un, protected[1] + f * e * ue


def abreast_offset(standoff: float, vehicle_id: int, active: list[int]) -> float:
    """Signed distance of this vehicle from the path, in metres along the bearing 90° clockwise
    from protected → blocked: Standoff·(k − (n − 1)/2), k = active vehicles with a greater id."""
    n = len(set(active) | {vehicle_id})
    k = sum(1 for v in set(active) if v > vehicle_id)
    return standoff * (k - (n - 1) / 2.0)


@register_task
class BlockadeTaskService(TrackedTeamTask):
    """Block points between the blocked entity and the protected location, one vehicle each."""

    TYPE_NAME = "BlockadeTaskService"
    TASK_TYPE = impact.BlockadeTask

    def check_task(self, task: impact.BlockadeTask) -> str | None:
        if task.StandoffDistance < 0:
            return f"StandoffDistance {task.StandoffDistance:g} m is negative"
        return None

    def tracked_id(self) -> int:
        return int(self.task.BlockedEntityID)

    def protected_ne(self, blocked_ne: tuple[float, float]) -> tuple[float, float]:
        where = self.task.ProtectedLocation
        if geo.missing(where):
            return blocked_ne[0], blocked_ne[1] - DEFAULT_PROTECTED_WEST_M
        return geo.to_ne(self.context.frame, where)

    def vehicle_block_point(self, state: cmasi.EntityState) -> tuple[float, float] | None:
        """The block point of this vehicle now, abreast offset included; None without a
        blocked-entity state."""
        blocked = self.tracked_state()
        if blocked is None:
            return None
        frame = self.context.frame
        b = geo.to_ne(frame, blocked.Location)
        o = self.protected_ne(b)
        standoff = float(self.task.StandoffDistance)
        p = block_point(b, o, standoff, geo.to_ne(frame, state.Location))
        heading = math.radians(geo.bearing_deg(o, b)) if b != o else 0.0
        side = abreast_offset(standoff, state.ID, sorted(self.active))
        return p[0] - side * math.sin(heading), p[1] + side * math.cos(heading)

    def while_active(self, state: cmasi.EntityState, first: bool) -> None:
        point = self.vehicle_block_point(state)
        if point is None or not self.needs_command(state.ID, point, first):
            return
        mission = self.block_mission(state, point)
        self.publish(mission)
        # our own mission: keep following the vehicle on it (its re-served segments included)
        self._remember_mission(mission)
        self._plans[state.ID] = self._tags(mission)

    def block_mission(
        self, state: cmasi.EntityState, point: tuple[float, float]
    ) -> cmasi.MissionCommand:
        """Fly to the block point, then loiter there staring at the blocked entity."""
        alt, alt_type = state.Location.Altitude, state.Location.AltitudeType
        where = geo.location(self.context.frame, point, alt, alt_type)
        speed = self.speed_of(state)
        config = self.configs.get(state.ID)
        if isinstance(config, HOVERING):
            kind, radius = cmasi.LoiterType.Hover, 0.0
        else:
            kind = cmasi.LoiterType.Circular
            radius = AIR_LOITER_M if config is not None else UNKNOWN_LOITER_M
        first = cmasi.Waypoint(
            Latitude=where.Latitude,
            Longitude=where.Longitude,
            Altitude=alt,
            AltitudeType=alt_type,
            Number=1,
            NextWaypoint=2,
            Speed=speed,
            TurnType=cmasi.TurnType.TurnShort,
            AssociatedTasks=[self.task_id],
        )
        second = first.with_changes(
            Number=2,
            AssociatedTasks=[self.task_id],
            VehicleActionList=[
                cmasi.LoiterAction(
                    LoiterType=kind,
                    Radius=radius,
                    Direction=cmasi.LoiterDirection.CounterClockwise,
                    Duration=-1,
                    Airspeed=speed,
                    Location=where,
                    AssociatedTaskList=[self.task_id],
                ),
                *self.stares(state.ID, self.tracked_state().Location),
            ],
        )
        return cmasi.MissionCommand(
            CommandID=next(self._command_ids),
            VehicleID=state.ID,
            FirstWaypoint=1,
            WaypointList=[first, second],
        )
