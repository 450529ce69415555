"""Each flight-health check fed hand-made sample sequences: it raises once when its condition
has held long enough, stays quiet while it holds, clears once, and respects its threshold."""

from __future__ import annotations

from dataclasses import replace

from gcs.flight_health import HealthLimits, Plan, Sample, VehicleHealth
from gcs.flight_health.sample import PlanPoint
from services.geometry.frame import LocalFrame
from services.messages import cmasi

LIM = HealthLimits()
FRAME = LocalFrame(45.0, 7.0)
VID = 3


def _plan(*points: tuple[float, float, float], speed: float = 20.0, loiter_s: float = 0) -> Plan:
    """Waypoints 1..n at (north, east, alt MSL), flown in order."""
    wps = []
    for i, (n, e, alt) in enumerate(points, start=1):
        lat, lon = FRAME.to_latlon(n, e)
        actions = [cmasi.LoiterAction(Duration=int(loiter_s * 1000))] if loiter_s else []
        wps.append(cmasi.Waypoint(Latitude=lat, Longitude=lon, Altitude=alt, Number=i,
                                  NextWaypoint=min(i + 1, len(points)), Speed=speed,
                                  VehicleActionList=actions))  # fmt: skip
    return Plan.of(cmasi.MissionCommand(CommandID=7, VehicleID=VID, WaypointList=wps), FRAME)


BASE = Sample(
    t_ms=0,
    north=0.0,
    east=0.0,
    alt_m=500.0,
    airspeed_mps=20.0,
    vertical_speed_mps=0.0,
    energy_pct=90.0,
    energy_rate_pct_s=0.0,
    waypoint=1,
    mode="AUTO",
    in_mission=True,
    min_speed_mps=15.0,
    nominal_speed_mps=20.0,
)


def _health(plan: Plan) -> VehicleHealth:
    h = VehicleHealth(VID)
    h.set_plan(plan)
    return h


def _run(h: VehicleHealth, samples) -> list:
    out = []
    for s in samples:
        out += h.see(s)
    return out


def _checks(findings, check: str) -> list[tuple[str, bool]]:
    return [(f.level, f.raised) for f in findings if f.check == check]


def test_plan_reads_the_mission_command_in_local_metres():
    plan = _plan((0, 2000, 500), (1000, 2000, 600))
    p1 = plan.points[1]
    assert abs(p1.east - 2000) < 0.5 and abs(p1.north) < 0.5 and p1.next_number == 2
    assert abs(plan.remaining_m(1, 0, 0) - 3000) < 1.0
    agl = PlanPoint(1, 0, 0, 100.0, True, 0, 1)
    assert agl.altitude_msl(None) is None and agl.altitude_msl(40.0) == 140.0


def test_no_progress_raises_once_after_k_times_the_leg_and_clears_at_the_next_waypoint():
    h = _health(_plan((0, 2000, 500), (0, 4000, 500)))
    # 2 km at 20 m/s: 100 s expected; allowed 3 x 100 + 60 = 360 s. It circles near the start.
    stuck = [replace(BASE, t_ms=t * 1000, north=100.0 * (t % 2)) for t in range(0, 400, 5)]
    found = _run(h, stuck)
    assert _checks(found, "no_progress") == [("WARNING", True)]
    first = next(f for f in found if f.check == "no_progress")
    assert "waypoint 1 not reached" in first.text and "vehicle 3" in first.text
    cleared = h.see(replace(BASE, t_ms=401_000, east=2000.0, waypoint=2))
    assert _checks(cleared, "no_progress") == [("INFO", False)]
    assert h.see(replace(BASE, t_ms=402_000, east=2040.0, waypoint=2)) == []


def test_no_progress_respects_its_threshold_and_the_time_away_from_the_mission():
    h = _health(_plan((0, 2000, 500), (0, 4000, 500)))
    on_time = [replace(BASE, t_ms=t * 1000, east=t * 5.0) for t in range(0, 355, 5)]
    assert _checks(_run(h, on_time), "no_progress") == []
    h = _health(_plan((0, 2000, 500), (0, 4000, 500)))
    away = [replace(BASE, t_ms=t * 1000, mode="RTL", in_mission=False) for t in range(0, 600, 5)]
    back = [replace(BASE, t_ms=600_000 + t * 1000) for t in range(0, 300, 5)]
    found = _run(h, [replace(BASE)] + away + back)
    assert _checks(found, "no_progress") == []  # the leg restarted when it came back


def test_no_progress_waits_for_a_loiter_and_never_judges_an_endless_one():
    h = _health(_plan((0, 200, 500), speed=20.0, loiter_s=600))
    circling = [replace(BASE, t_ms=t * 1000) for t in range(0, 650, 5)]
    assert _checks(_run(h, circling), "no_progress") == []
    plan = _plan((0, 200, 500))
    plan.points[1] = replace(plan.points[1], loiter_ms=-1)
    h = _health(plan)
    assert _checks(_run(h, [replace(BASE, t_ms=t * 1000) for t in range(0, 5000, 50)]),
                   "no_progress") == []  # fmt: skip


def test_altitude_off_plan_for_longer_than_the_hold_raises_once_and_clears_once():
    h = _health(_plan((0, 20000, 500)))
    level = [replace(BASE, t_ms=t * 1000, east=t * 20.0) for t in range(0, 30)]
    high = [replace(BASE, t_ms=t * 1000, east=t * 20.0, alt_m=545.0) for t in range(30, 80)]
    found = _run(h, level + high)
    assert _checks(found, "altitude") == [("WARNING", True)]
    f = next(f for f in found if f.check == "altitude")
    assert "45 m above the 500 m (MSL) of waypoint 1" in f.text
    back = _run(h, [replace(BASE, t_ms=t * 1000, east=t * 20.0) for t in range(80, 90)])
    assert _checks(back, "altitude") == [("INFO", False)]


def test_altitude_within_threshold_or_hold_is_on_plan():
    h = _health(_plan((0, 20000, 500)))
    near = [replace(BASE, t_ms=t * 1000, east=t * 20.0, alt_m=528.0) for t in range(0, 200)]
    assert _checks(_run(h, near), "altitude") == []
    h = _health(_plan((0, 20000, 500)))
    gusts = [
        replace(BASE, t_ms=t * 1000, east=t * 20.0, alt_m=560.0 if (t // 15) % 2 else 500.0)
        for t in range(0, 200)
    ]
    assert _checks(_run(h, gusts), "altitude") == []  # never off for 20 s in a row


def test_a_climb_to_a_new_waypoint_altitude_is_granted_its_time():
    h = _health(_plan((0, 20000, 900)))
    # 400 m at 3 m/s takes 133 s; the allowance at 2 m/s is 200 s
    climb = [replace(BASE, t_ms=t * 1000, east=t * 20.0, alt_m=min(900.0, 500.0 + 3 * t))
             for t in range(0, 300)]  # fmt: skip
    assert _checks(_run(h, climb), "altitude") == []


def test_an_altitude_above_home_is_judged_against_home():
    h = _health(_plan((0, 20000, 500)))
    h.plan.points[1] = replace(h.plan.points[1], above_home=True, altitude=100.0)
    at = [replace(BASE, t_ms=t * 1000, east=t * 20.0, alt_m=140.0, home_alt_m=40.0)
          for t in range(0, 100)]  # fmt: skip
    assert _checks(_run(h, at), "altitude") == []


def test_cross_track_raises_after_the_turn_grace_and_hold_and_clears():
    h = _health(_plan((0, 0, 500), (0, 20000, 500)))
    h.see(BASE)  # at waypoint 1: the leg to 2 starts there
    off = [replace(BASE, t_ms=t * 1000, east=t * 20.0, north=400.0, waypoint=2)
           for t in range(1, 120)]  # fmt: skip
    found = _run(h, off)
    assert _checks(found, "cross_track") == [("WARNING", True)]
    raised = next(f for f in found if f.check == "cross_track")
    assert "400 m off the leg to waypoint 2" in raised.text
    on = _run(h, [replace(BASE, t_ms=t * 1000, east=t * 20.0, north=50.0, waypoint=2)
                  for t in range(120, 125)])  # fmt: skip
    assert _checks(on, "cross_track") == [("INFO", False)]


def test_cross_track_within_threshold_or_in_the_turn_grace_is_quiet():
    h = _health(_plan((0, 20000, 500)))
    near = [replace(BASE, t_ms=t * 1000, east=t * 20.0, north=250.0) for t in range(0, 300)]
    assert _checks(_run(h, near), "cross_track") == []
    h = _health(_plan((0, 20000, 500)))
    turning = [replace(BASE, t_ms=t * 1000, north=600.0) for t in range(0, 44)]
    assert _checks(_run(h, turning), "cross_track") == []


def test_a_mode_the_gcs_did_not_ask_for_warns_with_the_autopilots_reason_and_clears():
    h = _health(_plan((0, 20000, 500)))
    h.see(replace(BASE, t_ms=0))
    texts = ((1000, "Mission accepted: 3 items"), (9000, "GCS failsafe: RTL after 5 s"))
    rtl = replace(BASE, t_ms=10_000, mode="RTL", in_mission=False, statustext=texts)
    found = h.see(rtl) + h.see(replace(rtl, t_ms=11_000))
    assert _checks(found, "mode") == [("WARNING", True)]
    assert found[0].text == ('vehicle 3: mode AUTO -> RTL, not asked for by the gcs (autopilot: '
                             '"GCS failsafe: RTL after 5 s")')  # fmt: skip
    loiter = h.see(replace(rtl, t_ms=12_000, mode="LOITER"))
    assert _checks(loiter, "mode") == [("WARNING", True)] and "RTL -> LOITER" in loiter[0].text
    back = h.see(replace(BASE, t_ms=13_000)) + h.see(replace(BASE, t_ms=14_000))
    assert _checks(back, "mode") == [("INFO", False)]


def test_modes_the_gcs_asked_for_or_the_autopilot_documents_are_not_warned():
    stale = ((0, "old news"),)
    for case in (
        {"gcs_ending": True},  # --end rtl / land
        {"mission_finished": True},  # ArduPlane RTLs once the mission is complete
    ):
        h = _health(_plan((0, 20000, 500)))
        h.see(BASE)
        assert h.see(replace(BASE, t_ms=1000, mode="RTL", in_mission=False, **case)) == []
    h = _health(_plan((0, 20000, 500)))  # before the gcs started its mission: its own LOITER
    assert h.see(replace(BASE, mode="LOITER", in_mission=False)) == []
    h = _health(_plan((0, 20000, 500)))
    h.see(BASE)
    late = h.see(replace(BASE, t_ms=60_000, mode="RTL", in_mission=False, statustext=stale))
    assert "autopilot" not in late[0].text  # a line a minute old is no reason


def test_low_energy_raises_below_the_threshold_once_and_clears_above_the_hysteresis():
    h = _health(_plan((0, 20000, 500)))
    levels = [25, 21, 20, 19.5, 19, 18, 21, 21.9, 19, 22, 23]
    found = _run(h, [replace(BASE, t_ms=i * 1000, energy_pct=e) for i, e in enumerate(levels)])
    assert _checks(found, "low_energy") == [("WARNING", True), ("INFO", False)]
    assert "19.5 % left (below 20 %)" in found[0].text


def test_energy_short_of_the_route_left_at_the_present_burn():
    h = _health(_plan((0, 10000, 500), (0, 20000, 500)))
    # 20 km at 20 m/s = 1000 s; at 0.05 %/s that needs 50 %
    short = [replace(BASE, t_ms=i * 1000, energy_pct=40.0, energy_rate_pct_s=0.05)
             for i in range(3)]  # fmt: skip
    found = _run(h, short)
    assert _checks(found, "energy_short") == [("WARNING", True)]
    assert "40 % left, the 20.0 km of route left need 50 % at the present burn" in found[0].text
    enough = h.see(replace(BASE, t_ms=5000, energy_pct=60.0, energy_rate_pct_s=0.05))
    assert _checks(enough, "energy_short") == [("INFO", False)]
    unmeasured = _health(_plan((0, 10000, 500)))
    quiet = unmeasured.see(replace(BASE, energy_pct=21.0, energy_rate_pct_s=0.0))
    assert quiet == []  # no burn measured yet: no judgement


def test_a_sink_into_the_ground_is_a_crash_reported_once_and_the_end_of_all_checks():
    h = _health(_plan((0, 20000, 500)))
    glide = [replace(BASE, t_ms=t * 1000, alt_m=500.0 - 3.2 * t, vertical_speed_mps=-3.2)
             for t in range(0, 160)]  # fmt: skip
    found = _run(h, glide)
    crashes = [f for f in found if f.check == "crashed"]
    assert len(crashes) == 1 and crashes[0].level == "ERROR" and crashes[0].crashed
    assert "sinking 3.2 m/s" in crashes[0].text and h.crashed
    assert h.see(replace(BASE, t_ms=999_000, alt_m=0.0, airspeed_mps=0.0)) == []


def test_a_stall_near_the_ground_or_a_stop_on_it_is_a_crash():
    h = _health(_plan((0, 20000, 500)))
    h.see(BASE)
    stalled = h.see(replace(BASE, t_ms=1000, alt_m=10.0, airspeed_mps=9.0))
    assert [f.check for f in stalled] == ["crashed"] and "airspeed 9.0 m/s" in stalled[0].text
    h = _health(_plan((0, 20000, 500)))
    h.see(BASE)
    stopped = h.see(replace(BASE, t_ms=1000, alt_m=300.0, airspeed_mps=0.0, on_ground=True))
    assert [f.check for f in stopped] == ["crashed"]  # the ground is where it says it is
    assert "down on the ground with no landing flown" in stopped[0].text


def test_landings_take_offs_and_low_passes_are_no_crash():
    h = _health(_plan((0, 20000, 500)))
    h.see(BASE)
    landing = [replace(BASE, t_ms=t * 1000, alt_m=max(0.0, 100 - 4.0 * t),
                       vertical_speed_mps=-4.0, airspeed_mps=12.0, landing=True)
               for t in range(1, 40)]  # fmt: skip
    assert _checks(_run(h, landing), "crashed") == []
    ground_start = VehicleHealth(VID)  # on the ground before take-off: never airborne yet
    assert ground_start.see(replace(BASE, alt_m=0.0, airspeed_mps=0.0, on_ground=True)) == []
    h = _health(_plan((0, 20000, 500)))
    h.see(BASE)
    low_pass = h.see(replace(BASE, t_ms=1000, alt_m=14.0, vertical_speed_mps=-2.4))
    assert low_pass == []  # sinking slower than impact_sink_mps, at flying speed


def test_thresholds_are_overridable():
    lim = replace(LIM, altitude_m=10.0, altitude_hold_ms=0)
    h = VehicleHealth(VID, lim)
    h.set_plan(_plan((0, 20000, 500)))
    h.see(BASE)
    found = _run(h, [replace(BASE, t_ms=t * 1000, east=20.0 * t, alt_m=512.0) for t in (1, 2)])
    assert _checks(found, "altitude") == [("WARNING", True)]


def test_a_new_mission_clears_what_the_old_one_raised():
    h = _health(_plan((0, 20000, 500)))
    h.see(BASE)
    _run(h, [replace(BASE, t_ms=t * 1000, east=20.0 * t, alt_m=600.0) for t in range(1, 60)])
    cleared = h.set_plan(_plan((0, 20000, 600)))
    assert [(f.check, f.raised) for f in cleared] == [("altitude", False)]


def test_energy_short_when_a_headwind_leaves_no_way_made_along_the_route():
    h = _health(_plan((0, 10000, 500), (0, 20000, 500)))
    # 60 % left would fly the 20 km at 20 m/s (needs 5 %), but the vehicle is blown back
    blown = [replace(BASE, t_ms=t * 1000, east=-4.0 * t, energy_pct=60.0, energy_rate_pct_s=0.005)
             for t in range(0, 62)]  # fmt: skip
    found = _run(h, blown)
    assert _checks(found, "energy_short") == [("WARNING", True)]
    assert "the 20.2 km of route left need 202 % at the present burn" in found[0].text
    assert "0.5 m/s along the route" in found[0].text
    h = _health(_plan((0, 10000, 500), (0, 20000, 500)))
    flying = [replace(BASE, t_ms=t * 1000, east=20.0 * t, energy_pct=60.0, energy_rate_pct_s=0.005)
              for t in range(0, 62)]  # fmt: skip
    assert _checks(_run(h, flying), "energy_short") == []


def test_off_the_missions_mode_the_plan_checks_wait_and_report_no_clear():
    h = _health(_plan((0, 2000, 500), (0, 4000, 500)))
    stuck = [replace(BASE, t_ms=t * 1000) for t in range(0, 400, 5)]
    assert _checks(_run(h, stuck), "no_progress") == [("WARNING", True)]
    rtl = [replace(BASE, t_ms=t * 1000, mode="RTL", in_mission=False) for t in range(400, 500, 5)]
    found = _run(h, rtl)
    assert _checks(found, "no_progress") == [] and _checks(found, "mode") == [("WARNING", True)]
    flown = h.see(replace(BASE, t_ms=500_000, mode="RTL", in_mission=False, mission_finished=True))
    assert _checks(flown, "no_progress") == [("INFO", False)]


def test_a_take_off_leg_is_granted_its_climb_and_its_roll():
    h = _health(_plan((0, 20, 300)))
    roll = [replace(BASE, t_ms=t * 1000, alt_m=0.0, airspeed_mps=t * 2.0, on_ground=True)
            for t in range(0, 15)]  # fmt: skip
    climb = [replace(BASE, t_ms=t * 1000, alt_m=2.0 * (t - 15), north=20.0 * (t - 15) % 400)
             for t in range(15, 165)]  # fmt: skip
    found = _run(h, roll + climb)
    assert [f for f in found if f.check in ("no_progress", "altitude", "crashed")] == []
