"""Ten aircraft flown to the end (issue #17): a seeded scenario of ten aircraft and twenty point
searches (tools.fleet_scenario: AGL altitudes, repeated waypoints, two keep-outs) is planned,
uploaded and flown by one `gcs fly` until every task completes and the flight ends by itself.
Every aircraft must reach every waypoint of its mission (none left circling one) and stay within
30 m of its plan altitude (relative mission items count from the ground, not from the altitude
the sim started it at)."""

from __future__ import annotations

import math

from gcs.fly_command import fly_scenario, summary_table
from services.messages import cmasi
from services.scenario import load_scenario
from tools.fleet_scenario import write_fleet_scenario

AIRCRAFT, TASKS, SEED = 10, 20, 1
SPEEDUP = 20.0  # the sims hold about that with ten aircraft on two shared cores
TIMEOUT_S = 240.0  # a bound, not the expectation (~15-30 s wall)
ALTITUDE_TOLERANCE_M = 30.0
NEAR_M = 400.0  # about two turn diameters: at the final point, not circling elsewhere


def test_ten_aircraft_fly_every_task_to_the_end(tmp_path):
    cfg = write_fleet_scenario(tmp_path, AIRCRAFT, TASKS, SEED)
    scenario = load_scenario(cfg)
    station, ok = fly_scenario(scenario, speedup=SPEEDUP, timeout_s=TIMEOUT_S, quiet=True)
    table = summary_table(station)
    print(table)
    assert ok, f"the flight did not end by itself with every task complete\n{table}"

    progress = station.progress
    assert len(progress.assigned) == TASKS and set(progress.assigned) <= set(progress.completed)
    assert len(set(progress.assigned.values())) >= AIRCRAFT // 2, "the tasks were not spread"

    missions = {
        m.VehicleID: m
        for _, response in station.record.answered(station.run)
        for m in response.MissionCommandList
    }
    frame = scenario.context.frame
    for vid, rec in station.vehicles.items():
        link = station.fleet.vehicles[vid]
        mission = missions.get(vid)
        if mission is None:  # no task: it circles where it started
            plan_alt = rec.track[0][3]
        else:
            # The flight ends with the last task: only the repeats of the final point (the last
            # task's own waypoints) may still be ahead, with the aircraft there.
            last = mission.WaypointList[-1]
            reached = link.progress.waypoints_reached
            missed = [w for w in mission.WaypointList if w.Number not in reached]
            for w in missed:
                assert (w.Latitude, w.Longitude) == (last.Latitude, last.Longitude), (
                    f"vehicle {vid} missed waypoint {w.Number} of {[m.Number for m in missed]}"
                )
            if missed:
                _t, lat, lon, _alt = rec.track[-1]
                here, end = frame.to_ne(lat, lon), frame.to_ne(last.Latitude, last.Longitude)
                assert math.dist(here, end) < NEAR_M, f"vehicle {vid} is not at its last point"
            alts = {w.Altitude for w in mission.WaypointList}
            assert len(alts) == 1 and mission.WaypointList[0].AltitudeType in (
                cmasi.AltitudeType.AGL,
                cmasi.AltitudeType.MSL,
            )
            plan_alt = alts.pop()  # AGL over the 0 m ground is MSL
        worst = max(abs(alt - plan_alt) for _t, _lat, _lon, alt in rec.track)
        assert worst <= ALTITUDE_TOLERANCE_M, (
            f"vehicle {vid} flew {worst:.0f} m off its plan altitude {plan_alt:.0f} m"
        )
