"""Judging a flight: the campaign's metrics measured from the ▶ flight JSON and the scenario's
zones, and the failures of the SPEC's expectations against them.

``scenario_s`` is the latest vehicle clock (the flight JSON's per-vehicle SimTimeMs: sim time),
else the latest track sample. Zones are taken in two dimensions (their altitude bands are not
checked). The keep-out clearance is the station's own (gcs.flight_record.min_clearance_m, every
keep-out zone, as `gcs fly`'s summary prints it); a fence breach is a track sample inside a
keep-out zone (grown by its Padding) or outside every keep-in zone of the requests' operating
regions that affect that vehicle, as the vehicle's fence has them."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from gcs.flight_record import min_clearance_m
from gcs.plan_outputs import World
from services.scenario import Scenario, load_scenario

METRICS = (
    "tasks_assigned",
    "tasks_completed",
    "scenario_s",
    "wall_s",
    "min_keepout_clearance_m",
    "fence_breaches",
    "energy_left_pct",
    "max_telemetry_latency_ms",
    "exit_status",
)


@lru_cache(maxsize=32)
def scenario_of(path: str) -> Scenario:
    """The scenario a run flew, loaded once per process however many of its runs are judged."""
    return load_scenario(path)


def empty_metrics() -> dict:
    """Every metric unmeasured (null in runs.jsonl): a run with no flight JSON."""
    return dict.fromkeys(METRICS)


def assigned_tasks(flight: dict) -> set[int]:
    """Every task the assignment gave a vehicle (TaskAssignmentSummaries)."""
    return {
        t["TaskID"]
        for summary in flight.get("TaskAssignmentSummaries", [])
        for t in summary.get("TaskList", [])
    }


def measure(flight: dict, scenario: Scenario) -> dict:
    """The metrics of one flight (wall_s and exit_status are the runner's to fill)."""
    world = World.of(scenario)
    frame = scenario.context.frame
    vehicles = flight.get("Vehicles", [])
    tracks = {v["ID"]: v.get("Track", []) for v in vehicles}
    assigned = assigned_tasks(flight)
    # the vehicles' own clocks where the flight JSON has them: the station's clock runs ahead
    # of sims that fall behind their speed-up on a loaded machine
    ends = [v["SimTimeMs"] for v in vehicles if v.get("SimTimeMs") is not None]
    ends = ends or [t[-1][0] for t in tracks.values() if t]
    keep_out = list(world.keep_out.values())
    clearances = [min_clearance_m(t, keep_out, frame) for t in tracks.values() if t]
    energy = [v["EnergyLeftPct"] for v in vehicles if v.get("EnergyLeftPct") is not None]
    latency = [v["LatencyMs"]["max"] for v in vehicles if v.get("LatencyMs")]
    out = empty_metrics()
    out.update(
        tasks_assigned=len(assigned),
        tasks_completed=len(assigned & set(flight.get("TasksCompleted", []))),
        scenario_s=max(ends) / 1000.0 if ends else None,
        min_keepout_clearance_m=round(min(clearances), 2) if keep_out and clearances else None,
        fence_breaches=sum(fence_breaches(t, world, vid, frame) for vid, t in tracks.items()),
        energy_left_pct=min(energy) if energy else None,
        max_telemetry_latency_ms=max(latency) if latency else None,
    )
    return out


def fence_breaches(track, world: World, vid: int, frame) -> int:
    """Track samples outside the vehicle's keep-in zones or inside its keep-out zones."""
    import shapely

    from services.geometry.zones import zone_polygon

    keep_in, keep_out = {}, {}
    for request in world.requests:
        ins, outs = world.zones_for(request.OperatingRegion, vid)
        keep_in.update((z.ZoneID, z) for z in ins)
        keep_out.update((z.ZoneID, z) for z in outs)
    if not track or not (keep_in or keep_out):
        return 0
    points = shapely.points([frame.to_ne(lat, lon)[::-1] for _, lat, lon, _ in track])
    bad = np.zeros(len(points), dtype=bool)
    if keep_in:
        allowed = shapely.union_all([zone_polygon(z, frame) for z in keep_in.values()])
        bad |= ~shapely.covers(allowed, points)
    if keep_out:
        banned = shapely.union_all([zone_polygon(z, frame) for z in keep_out.values()])
        bad |= shapely.contains(banned, points)
    return int(bad.sum())


def judge(metrics: dict, expect: dict, has_keep_out: bool = True) -> list[dict]:
    """One failure per expectation not met: {"expect", "limit", "value", "text"}. A metric that
    could not be measured fails its expectation, except a keep-out clearance in a scenario with
    no keep-out zone (nothing to keep clear of)."""
    out = []

    def fail(key: str, value, text: str) -> None:
        out.append({"expect": key, "limit": expect[key], "value": value, "text": f"{key}: {text}"})

    done, total = metrics["tasks_completed"], metrics["tasks_assigned"]
    if expect.get("all_tasks_complete"):
        if not total:
            fail("all_tasks_complete", done, "no task was assigned")
        elif done < total:
            fail("all_tasks_complete", done, f"{done}/{total} assigned tasks complete")
    if expect.get("no_fence_breach") and metrics["fence_breaches"]:
        n = metrics["fence_breaches"]
        fail("no_fence_breach", n, f"{n} track samples outside the keep-in or inside a keep-out")
    bounds = (
        ("max_scenario_s", "scenario_s", max, "s"),
        ("min_keepout_clearance_m", "min_keepout_clearance_m", min, "m"),
        ("min_energy_left_pct", "energy_left_pct", min, "%"),
        ("max_telemetry_latency_ms", "max_telemetry_latency_ms", max, "ms"),
    )
    for key, metric, kind, unit in bounds:
        if key not in expect:
            continue
        value, limit = metrics[metric], expect[key]
        if value is None:
            if metric != "min_keepout_clearance_m" or has_keep_out:
                fail(key, None, "not measured")
        elif kind is max and value > limit:
            fail(key, value, f"{value:g} {unit} > {limit:g} {unit}")
        elif kind is min and value < limit:
            fail(key, value, f"{value:g} {unit} < {limit:g} {unit}")
    return out
