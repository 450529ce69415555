"""Turning a task option's routes into TaskImplementationResponse waypoints (§6.7).

Kept apart from the state machine because every task type shares it unchanged and it is the part
other services depend on most: numbering, tagging and the terminal untagged copy.
"""

from __future__ import annotations

import copy

from services.messages import cmasi

SAME_POINT_DEG = 1e-6


def assemble(
    routes: list[tuple[int, list[cmasi.Waypoint], bool]],
    start_number: int,
    config: cmasi.EntityConfiguration,
    task_id: int,
) -> list[cmasi.Waypoint]:
    """Concatenate routes in RouteID order, numbered from ``start_number``.

    ``routes`` holds (RouteID, waypoints, tagged); tagged waypoints get AssociatedTasks=[task].
    Every waypoint flies at the vehicle's nominal altitude and speed. A waypoint within 1e-6° of
    the previous one replaces it, keeping its number, so joins between routes do not stutter."""
    out: list[cmasi.Waypoint] = []
    number = start_number
    for _route_id, waypoints, tagged in sorted(routes, key=lambda r: r[0]):
        for src in waypoints:
            wp = copy.deepcopy(src)
            wp.Altitude = float(config.NominalAltitude)
            wp.AltitudeType = config.NominalAltitudeType
            wp.Speed = float(config.NominalSpeed)
            wp.AssociatedTasks = [task_id] if tagged else []
            if out and _same_place(out[-1], wp):
                prev = out.pop()
                wp.Number = prev.Number
            else:
                wp.Number = number
                number += 1
            wp.NextWaypoint = 0
            if out:
                out[-1].NextWaypoint = wp.Number
            out.append(wp)
    return out


def finish(waypoints: list[cmasi.Waypoint], task_id: int) -> list[cmasi.Waypoint]:
    """Tag the last waypoint and append its untagged terminal copy (pointing at itself), so the
    vehicle visibly leaves the task when it gets there and TaskComplete fires."""
    if not waypoints:
        return waypoints
    last = waypoints[-1]
    if not last.AssociatedTasks:
        last.AssociatedTasks = [task_id]
    if last.NextWaypoint == 0:
        terminal = copy.deepcopy(last)
        terminal.Number = last.Number + 1
        terminal.NextWaypoint = terminal.Number
        terminal.AssociatedTasks = []
        # the copy keeps payload actions but must not fly the loiter a second time
        terminal.VehicleActionList = [
            a for a in terminal.VehicleActionList if not isinstance(a, cmasi.LoiterAction)
        ]
        last.NextWaypoint = terminal.Number
        waypoints.append(terminal)
    return waypoints


def _same_place(a: cmasi.Waypoint, b: cmasi.Waypoint) -> bool:
    return (
        abs(a.Latitude - b.Latitude) < SAME_POINT_DEG
        and abs(a.Longitude - b.Longitude) < SAME_POINT_DEG
    )
