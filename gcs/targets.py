"""Targets: the scenario vehicles that no automation request names fly as AMASE flies a vehicle
without a plan, straight on along their initial heading, so that the tasks that follow them
(Watch, Escort, Blockade…) have something that moves.

A target's cruise is one MissionCommand: a single waypoint where its initial course (heading,
airspeed, altitude) leaves the map (the bounding box of every location in the scenario's
messages, grown by ``MAP_MARGIN_M``), carrying an unlimited LoiterAction of radius r25(speed)
there, so the target circles at the map's edge instead of flying on out of the scenario.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable

from services.geometry.frame import LocalFrame
from services.geometry.move_out import r25
from services.messages import LmcpObject, cmasi, impact, uxtask

MAP_MARGIN_M = 2000.0

Box = tuple[float, float, float, float]  # north_min, east_min, north_max, east_max (m)


def _request_of(obj: LmcpObject) -> cmasi.AutomationRequest | None:
    """The AutomationRequest an automation request message carries (itself, or its inner one)."""
    if isinstance(obj, cmasi.AutomationRequest):
        return obj
    if isinstance(obj, impact.ImpactAutomationRequest):
        return obj.TrialRequest
    if isinstance(obj, uxtask.TaskAutomationRequest | uxtask.CoordinatedAutomationRequest):
        return obj.OriginalRequest
    return None


def target_ids(objects: Iterable[LmcpObject], vehicle_ids: Iterable[int]) -> list[int]:
    """The vehicles no request's EntityList names, sorted; none if a request has an empty
    EntityList (which names every vehicle)."""
    named: set[int] = set()
    for obj in objects:
        request = _request_of(obj)
        if request is None:
            continue
        if not request.EntityList:
            return []
        named.update(request.EntityList)
    return sorted(set(vehicle_ids) - named)


def _locations(obj: object) -> Iterable[cmasi.Location3D]:
    if isinstance(obj, cmasi.Location3D):
        yield obj
    if isinstance(obj, LmcpObject):
        for spec in obj.LMCP_FIELDS:
            if spec.kind == "struct":
                value = getattr(obj, spec.name)
                for item in value if spec.array else (value,):
                    yield from _locations(item)


def map_box(
    objects: Iterable[LmcpObject], frame: LocalFrame, margin_m: float = MAP_MARGIN_M
) -> Box:
    """The bounding box (local metres) of every location in the messages, grown by margin_m."""
    points = [frame.to_ne(loc.Latitude, loc.Longitude) for o in objects for loc in _locations(o)]
    if not points:
        points = [(0.0, 0.0)]
    north = [p[0] for p in points]
    east = [p[1] for p in points]
    return (
        min(north) - margin_m,
        min(east) - margin_m,
        max(north) + margin_m,
        max(east) + margin_m,
    )


def exit_point(north: float, east: float, heading_deg: float, box: Box) -> tuple[float, float]:
    """Where the straight course from (north, east) along heading_deg leaves the box."""
    dn, de = math.cos(math.radians(heading_deg)), math.sin(math.radians(heading_deg))
    n_min, e_min, n_max, e_max = box
    reach = math.inf
    for pos, step, lo, hi in ((north, dn, n_min, n_max), (east, de, e_min, e_max)):
        if step > 1e-12:
            reach = min(reach, (hi - pos) / step)
        elif step < -1e-12:
            reach = min(reach, (lo - pos) / step)
    reach = max(reach, 0.0)
    return north + reach * dn, east + reach * de


def cruise_speed(state: cmasi.EntityState, config: cmasi.EntityConfiguration | None) -> float:
    """The initial airspeed, else the nominal speed (0 when the scenario gives neither)."""
    speed = getattr(state, "Airspeed", 0.0) or 0.0
    if speed <= 0 and config is not None:
        speed = config.NominalSpeed or 0.0
    return float(speed)


def cruise_command(
    state: cmasi.EntityState,
    config: cmasi.EntityConfiguration | None,
    box: Box,
    frame: LocalFrame,
    command_id: int,
) -> cmasi.MissionCommand:
    """The target's cruise: to where its initial course leaves the map, then loiter there.

    Altitudes are MSL, as the simulated aircraft are started (gcs.scenario_vehicles)."""
    loc = state.Location
    speed = cruise_speed(state, config)
    north, east = frame.to_ne(loc.Latitude, loc.Longitude)
    lat, lon = frame.to_latlon(*exit_point(north, east, state.Heading, box))
    edge = cmasi.Location3D(
        Latitude=lat, Longitude=lon, Altitude=loc.Altitude, AltitudeType=cmasi.AltitudeType.MSL
    )
    loiter = cmasi.LoiterAction(
        LoiterType=cmasi.LoiterType.Circular,
        Radius=r25(speed),
        Duration=-1,
        Airspeed=speed,
        Location=edge,
    )
    waypoint = cmasi.Waypoint(
        Latitude=lat,
        Longitude=lon,
        Altitude=loc.Altitude,
        AltitudeType=cmasi.AltitudeType.MSL,
        Number=1,
        NextWaypoint=1,
        Speed=speed,
        SpeedType=cmasi.SpeedType.Airspeed,
        VehicleActionList=[loiter],
    )
    return cmasi.MissionCommand(
        CommandID=command_id,
        VehicleID=state.ID,
        Status=cmasi.CommandStatusType.Approved,
        WaypointList=[waypoint],
        FirstWaypoint=1,
    )


def cruise_commands(
    objects: list[LmcpObject],
    vehicle_ids: Iterable[int],
    frame: LocalFrame,
    next_command_id: Callable[[], int],
) -> list[cmasi.MissionCommand]:
    """One cruise MissionCommand per target that has an initial state, by vehicle ID."""
    states = {o.ID: o for o in objects if isinstance(o, cmasi.EntityState)}
    configs = {o.ID: o for o in objects if isinstance(o, cmasi.EntityConfiguration)}
    box = map_box(objects, frame)
    return [
        cruise_command(states[vid], configs.get(vid), box, frame, next_command_id())
        for vid in target_ids(objects, vehicle_ids)
        if vid in states
    ]
