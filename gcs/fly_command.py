"""`gcs fly`, `gcs connect` and `gcs demo`: plan, upload, fly and report (▶ flight JSON)."""

from __future__ import annotations

import asyncio
import json
import math
import socket
import sys
import time
from pathlib import Path

from gcs.bus_log_file import open_log_writer
from gcs.cli import load_and_warn, report_diagrams, report_faults
from gcs.fly_variations import FlightVariation, impaired_link, jittered_starts
from gcs.scenario_vehicles import sim_specs
from gcs.station import Station, min_clearance_m
from services.messages import cmasi
from services.scenario import Scenario
from vehicles.signing import read_key_option

DEMO = Path(__file__).resolve().parent / "demo" / "cfg_Demo.xml"
DEMO_SPEEDUP = 10.0  # the demo's ~10 min of flight in about a minute


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def flight_json(station: Station) -> dict:
    """The ▶ flight JSON: the plan JSON plus Vehicles, TasksCompleted, Events, and (additions)
    TasksActive, TasksLost and OnTask."""
    out = station.record.plan_json(station.run)
    out["Vehicles"] = [
        {
            "ID": vid,
            "ItemsUploaded": rec.items_uploaded,
            "WaypointsReached": _waypoints_reached(station, vid),
            "Uploads": len(rec.uploads),
            "Replacements": rec.replacements,
            **rec.dialect_json(),
            **station.ends.json_of(vid),  # "End", "Landed" (gcs.flight_end)
            "EnergyLeftPct": _energy_left_pct(station, vid),
            "SimTimeMs": _sim_time_ms(station, vid),
            "Crashed": vid in station.health.crashed,  # gcs.flight_health
            "LatencyMs": _latency_json(rec.latency_ms),
            "Track": [[t, lat, lon, alt] for t, lat, lon, alt in rec.track],
        }
        for vid, rec in sorted(station.vehicles.items())
    ]
    out["TasksCompleted"] = sorted(station.progress.completed)
    out["TasksActive"] = sorted(station.progress.active)
    out["TasksLost"] = sorted(station.health.lost)  # their vehicle crashed
    out["OnTask"] = station.progress.on_task_json()
    out["Events"] = [dict(e) for e in station.events]
    return out


def _waypoints_reached(station: Station, vid: int) -> int:
    fleet = station.fleet
    if fleet is None or vid not in fleet.vehicles:
        return 0
    return len(fleet.vehicles[vid].progress.waypoints_reached)


def _last_state(station: Station, vid: int):
    link = station.fleet.vehicles.get(vid) if station.fleet is not None else None
    return getattr(link, "last_state", None)


def _energy_left_pct(station: Station, vid: int) -> float | None:
    """The vehicle's last EnergyAvailable (SYS_STATUS / BATTERY_STATUS), None before any state."""
    state = _last_state(station, vid)
    return None if state is None else state.EnergyAvailable


def _sim_time_ms(station: Station, vid: int) -> int | None:
    """The vehicle's own clock at its last state (sim time for our sims): how long it flew, even
    where a loaded machine kept the sim behind the station's wall-paced clock."""
    state = _last_state(station, vid)
    return None if state is None else state.Time


def _latency_json(latency_ms: list[int]) -> dict | None:
    """Telemetry → EntityState latency in scenario ms: {"mean", "max"}, None with no sample."""
    if not latency_ms:
        return None
    return {"mean": sum(latency_ms) / len(latency_ms), "max": max(latency_ms)}


def _distance_m(track, frame) -> float:
    pts = [frame.to_ne(lat, lon) for _, lat, lon, _ in track]
    return sum(math.dist(a, b) for a, b in zip(pts, pts[1:], strict=False))


def summary_table(station: Station) -> str:
    """One row per vehicle: items uploaded, waypoints reached, tasks completed, distance flown,
    least distance to any keep-out zone."""
    frame = station.scenario.context.frame
    keep_out = list(station.world.keep_out.values())
    rows = [
        f"{'vehicle':>7} {'items':>6} {'waypoints':>9} {'tasks done':>10} "
        f"{'flown km':>8} {'min keep-out m':>14}"
    ]
    for vid, rec in sorted(station.vehicles.items()):
        done = [
            t for t, v in station.progress.assigned.items() if v == vid and station.progress.done(t)
        ]
        mine = [t for t, v in station.progress.assigned.items() if v == vid]
        clear = min_clearance_m(rec.track, keep_out, frame) if keep_out and rec.track else math.inf
        rows.append(
            f"{vid:>7} {rec.items_uploaded:>6} {_waypoints_reached(station, vid):>9} "
            f"{len(done):>4}/{len(mine):<5} {_distance_m(rec.track, frame) / 1000:>8.2f} "
            f"{clear:>14.1f}"
        )
    latencies = [x for rec in station.vehicles.values() for x in rec.latency_ms]
    if latencies:
        rows.append(
            f"telemetry → EntityState latency: mean {sum(latencies) / len(latencies):.0f} ms, "
            f"max {max(latencies)} ms (scenario time)"
        )
    return "\n".join(rows)


def _open_viz(rrd: str | None, spawn: bool, serve: bool):
    if not (rrd or spawn or serve):
        return None
    from gcs.viz import Viz

    return Viz(rrd=rrd, spawn=spawn, serve=serve)


def fly_scenario(
    scenario: Scenario,
    *,
    speedup: float,
    timeout_s: float,
    log_path: str | None = None,
    rrd: str | None = None,
    spawn: bool = False,
    serve: bool = False,
    urls: list[str] | None = None,
    quiet: bool = False,
    signing_key: bytes | None = None,
    standing_s: float = 120.0,
    lmcp_server: str | None = None,
    wind: tuple[float, float] | None = None,
    end: str = "loiter",
    autopilot: str | None = None,
    verify_upload: bool = False,
    variation: FlightVariation | None = None,
    started: float | None = None,
) -> tuple[Station, bool]:
    """Fly a scenario: with simulated aircraft (``urls`` None) or against external vehicles;
    with ``signing_key`` every MAVLink message both ways is signed (the sims' too);
    ``standing_s``: how long a task that never completes must stay Active (gcs.task_progress);
    ``lmcp_server`` "[HOST:]PORT": serve as AMASE does until the timeout (gcs.external_planner);
    ``wind`` (from_deg, speed_mps): the steady wind every simulated aircraft flies in;
    ``end`` loiter|rtl|land: what each vehicle does once its plan is flown (gcs.flight_end);
    ``autopilot`` ardupilot|px4: every simulated aircraft keeps that autopilot's conventions
    (None: each vehicle's own, sim.dialects); ``verify_upload``: download each mission back and
    warn of any item that differs (gcs.vehicle_link.VehicleLink.verify); ``variation``: a lossy,
    delayed link to the simulated aircraft and moved starts (gcs.fly_variations); ``started``:
    the time.monotonic() ``timeout_s`` counts from (default now), the command's start."""
    from sim.runner import SimProcess

    # ``timeout_s`` bounds the whole flight, the sims' start included
    started = time.monotonic() if started is None else started
    station_class, extra = Station, {}
    if lmcp_server is not None:
        from gcs.external_planner import ServedStation
        from gcs.network.lmcp_server import listen

        station_class, extra = ServedStation, {"server_socket": listen(lmcp_server)}
    log = open_log_writer(log_path) if log_path else None
    viz = _open_viz(rrd, spawn, serve)
    say = (lambda _text: None) if quiet else None
    try:
        specs = sim_specs(scenario, wind) if urls is None else []
        if autopilot is not None:
            from dataclasses import replace

            specs = [replace(s, autopilot=autopilot) for s in specs]
        variation = variation or FlightVariation()
        specs = jittered_starts(specs, variation.start_jitter_m, variation.seed)
        station = station_class(
            scenario,
            speedup=speedup,
            log=log,
            viz=viz,
            say=say,
            standing_s=standing_s,
            vehicle_ids=[s.id for s in specs] if urls is None else None,
            end=end,
            ground_ids=[s.id for s in specs if s.on_ground] if urls is None else None,
            **extra,
        )
        if urls is not None:
            ok = asyncio.run(
                station.fly(
                    urls,
                    timeout_s,
                    signing_key=signing_key,
                    verify_uploads=verify_upload,
                    started=started,
                )
            )
        else:
            port = free_udp_port()
            url = f"udpin://127.0.0.1:{port}"
            with (
                impaired_link(port, variation, speedup, timeout_s) as sim_port,
                SimProcess(specs, gcs_port=sim_port, speedup=speedup, signing_key=signing_key),
            ):
                ok = asyncio.run(
                    station.fly(
                        [url],
                        timeout_s,
                        signing_key=signing_key,
                        verify_uploads=verify_upload,
                        started=started,
                    )
                )
    finally:
        if log is not None:
            log.close()
        if viz is not None:
            viz.close()
        if extra:
            extra["server_socket"].close()
    return station, ok


def report(station: Station, ok: bool, as_json: bool) -> int:
    if as_json:
        json.dump(flight_json(station), sys.stdout)
        sys.stdout.write("\n")
    else:
        print(summary_table(station))
        p = station.progress
        done, total = sum(1 for t in p.assigned if p.done(t)), len(p.assigned)
        standing = f" ({len(p.standing())} standing)" if p.standing() else ""
        print(
            f"tasks completed: {done}/{total}{standing}" + ("" if ok else " (not all: see above)")
        )
    failed = report_faults(station.bus, "gcs")  # a service that raised: named on stderr
    return 0 if ok and not failed else 1


def run_fly(args) -> int:
    from gcs.diagram_sink import diagrams_for

    started = time.monotonic()  # --timeout counts from here, the scenario's loading included
    scenario = load_and_warn(args.scenario)
    diagrams = diagrams_for(scenario, args.diagram_dir)
    station, ok = fly_scenario(
        scenario,
        speedup=args.speedup,
        timeout_s=args.timeout,
        log_path=args.log,
        rrd=args.rrd,
        serve=args.serve,
        signing_key=read_key_option(args.signing_key),  # before anything starts
        standing_s=args.standing,
        lmcp_server=args.lmcp_server,
        wind=args.wind,
        end=args.end,
        autopilot=getattr(args, "autopilot", None),
        verify_upload=args.verify_upload,
        variation=FlightVariation(
            udp_loss=args.udp_loss,
            udp_delay_ms=args.udp_delay_ms,
            start_jitter_m=args.start_jitter_m,
            seed=args.seed,
        ),
        started=started,
    )
    report_diagrams(diagrams)
    return report(station, ok, args.json)


def run_connect(args) -> int:
    *urls, scenario_path = args.targets
    if not urls:
        raise ValueError("gcs connect needs at least one MAVLink URL before the SCENARIO")
    from gcs.diagram_sink import diagrams_for

    scenario = load_and_warn(scenario_path)
    diagrams = diagrams_for(scenario, args.diagram_dir)
    station, ok = fly_scenario(
        scenario,
        speedup=1.0,
        timeout_s=args.timeout,
        log_path=args.log,
        rrd=args.rrd,
        serve=args.serve,
        urls=urls,
        signing_key=read_key_option(args.signing_key),  # before anything starts
        standing_s=args.standing,
        lmcp_server=args.lmcp_server,
        end=args.end,
        verify_upload=args.verify_upload,
    )
    report_diagrams(diagrams)
    return report(station, ok, args.json)


def run_demo(args) -> int:
    scenario = load_and_warn(DEMO)
    spawn = _viewer_can_open() and not args.rrd
    rrd = args.rrd or (None if spawn else "demo.rrd")
    print(
        f"gcs demo: {len(scenario.objects(cmasi.AirVehicleConfiguration))} simulated aircraft, "
        f"{DEMO_SPEEDUP:g}x real time; "
        + ("live in the Rerun viewer" if spawn else f"recording to {rrd}"),
        file=sys.stderr,
    )
    station, ok = fly_scenario(
        scenario, speedup=DEMO_SPEEDUP, timeout_s=args.timeout, rrd=rrd, spawn=spawn
    )
    code = report(station, ok, False)
    if rrd:
        print(f"recording saved to {rrd} (open it with: rerun {rrd})")
    return code


def _viewer_can_open() -> bool:
    import os
    import shutil

    has_display = bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return has_display and shutil.which("rerun") is not None
