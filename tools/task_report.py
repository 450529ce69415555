"""Every task type planned and flown: the table of tests/scenarios/tasks, measured.

    python -m tools.task_report [--speedup X] [--only NAME…] [--no-fly]

For each scenario of tools/gen_task_scenarios.py: plan it through the services (as `gcs plan`)
and, unless it needs vehicles the sim cannot fly (ground vehicles), fly it with simulated
aircraft (as `gcs fly`). One row per task: its type, whether it planned (assigned vehicle(s), no
error), waypoints tagged with it, whether it flew, went Active, Completed, and how many in-flight
mission updates its vehicles received (re-plans); then the rendezvous arrival spread.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass, field

from gcs.fly_command import flight_json, fly_scenario
from gcs.plan_record import PlanRecord
from gcs.task_progress import is_standing
from services.bus import Bus
from services.messages import cmasi, uxtask, vehicles
from services.runner import build
from services.scenario import load_scenario
from tools.gen_task_scenarios import OUT, SCENARIOS


@dataclass
class Row:
    scenario: str
    task_id: int
    kind: str
    vehicles: list[int] = field(default_factory=list)
    waypoints: int = 0
    planned: bool = False
    flown: str = ""
    active: str = ""
    completed: str = ""
    replans: str = ""


def _tasks(scenario) -> dict[int, cmasi.Task]:
    return {t.TaskID: t for t in scenario.objects(cmasi.Task)}


def plan(name: str) -> tuple[list[Row], int]:
    """Rows of one scenario, planned; and its number of ServiceStatus errors."""
    scenario = load_scenario(OUT / name / f"cfg_{name}.xml")
    bus = Bus()
    record = PlanRecord(bus)
    run = build(scenario, bus)
    run.run()
    errors = sum(1 for s in record.statuses if s.StatusType == cmasi.ServiceStatusType.Error)
    first: dict[int, int] = {}
    for summary in record.summaries:
        for a in summary.TaskList:
            first.setdefault(a.TaskID, a.AssignedVehicle)
    rows = []
    responses = [r for _, r in record.answered(run)]
    for tid, task in sorted(_tasks(scenario).items()):
        if isinstance(task, uxtask.AssignmentCoordinatorTask):
            continue
        row = Row(name, tid, type(task).__name__)
        for resp in responses:
            for m in resp.MissionCommandList:
                tagged = [w for w in m.WaypointList if tid in w.AssociatedTasks]
                if tagged:
                    row.vehicles.append(m.VehicleID)
                    row.waypoints += len(tagged)
        row.planned = tid in first and bool(row.vehicles) and errors == 0
        rows.append(row)
    return rows, errors


def fly(name: str, rows: list[Row], speedup: float) -> dict:
    scenario = load_scenario(OUT / name / f"cfg_{name}.xml")
    if scenario.objects(vehicles.GroundVehicleConfiguration):
        for row in rows:
            row.flown = "no: ground vehicles (the sim flies aircraft)"
        return {}
    t0 = time.monotonic()
    station, ok = fly_scenario(scenario, speedup=speedup, timeout_s=300, quiet=True)
    out = flight_json(station)
    out["wall_s"] = time.monotonic() - t0
    replaced = {v["ID"]: v["Replacements"] for v in out["Vehicles"]}
    for row in rows:
        row.flown = "yes" if ok else "timeout"
        row.active = "yes" if row.task_id in out["TasksActive"] else "no"
        standing = is_standing(_tasks(scenario)[row.task_id])
        done = row.task_id in out["TasksCompleted"]
        row.completed = "standing" if standing and not done else ("yes" if done else "no")
        row.replans = str(sum(replaced.get(v, 0) for v in row.vehicles))
        row.vehicles = sorted(set(row.vehicles))
    out["station"] = station
    return out


def rendezvous_spread(out: dict) -> str:
    """Arrival at the rendezvous: when each vehicle left the task (reached its rendezvous
    waypoint), from the vehicles' own state times."""
    left = {}
    for o in out.get("OnTask", []):
        task = o["TaskID"]
        if o["Left_ms"] is not None:
            left.setdefault(task, {})[o["VehicleID"]] = o["Left_ms"]
    station = out.get("station")
    parts = []
    for task in sorted(left):
        kinds = {t.TaskID: t for t in station.scenario.objects(uxtask.RendezvousTask)}
        if task not in kinds:
            continue
        times = left[task]
        parts.append(
            f"task {task}: vehicles {sorted(times)} left at {sorted(times.values())} ms, "
            f"spread {(max(times.values()) - min(times.values())) / 1000:.1f} s"
        )
        frame = station.scenario.context.frame
        for s in kinds[task].RendezvousStates:
            point = frame.to_ne(s.PlanningPosition.Latitude, s.PlanningPosition.Longitude)
            track = station.vehicles[s.EntityID].track
            t, lat, lon, _ = min(track, key=lambda x: math.dist(frame.to_ne(x[1], x[2]), point))
            d = math.dist(frame.to_ne(lat, lon), point)
            parts.append(f"  vehicle {s.EntityID} nearest its point ({d:.0f} m) at {t} ms")
    return "\n".join(parts)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--speedup", type=float, default=60.0)
    ap.add_argument("--only", nargs="*", help="scenario names (default: all)")
    ap.add_argument("--no-fly", action="store_true", help="plan only")
    args = ap.parse_args(argv)
    names = [m().name for m in SCENARIOS]
    names = [n for n in names if not args.only or n in args.only]
    rows, notes = [], []
    for name in names:
        planned, errors = plan(name)
        if not args.no_fly:
            out = fly(name, planned, args.speedup)
            if out:
                notes.append(f"{name}: flown in {out['wall_s']:.1f} s wall")
                spread = rendezvous_spread(out)
                if spread:
                    notes.append(spread)
        notes.append(f"{name}: {errors} ServiceStatus errors while planning")
        rows += planned
    head = (
        f"{'scenario':<15}{'task':>5} {'type':<22}{'plans':<6}{'vehicles':<10}{'wps':>5}  "
        f"{'flown':<8}{'Active':<7}{'Completed':<10}{'re-plans':>8}"
    )
    print(head)
    print("-" * len(head))
    for r in rows:
        print(
            f"{r.scenario:<15}{r.task_id:>5} {r.kind:<22}{'yes' if r.planned else 'NO':<6}"
            f"{','.join(map(str, sorted(set(r.vehicles)))):<10}{r.waypoints:>5}  "
            f"{r.flown[:7]:<8}{r.active:<7}{r.completed:<10}{r.replans:>8}"
        )
    print()
    print("\n".join(notes))
    return 0 if all(r.planned for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
