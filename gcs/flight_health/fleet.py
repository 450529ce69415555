"""The station's flight-health monitor: one VehicleHealth per vehicle, fed from what the station
already sees (each AirVehicleState, its link's HEARTBEAT mode, HOME_POSITION, landed state and
STATUSTEXT lines, each mission uploaded), its findings said as events (gcs.flight_record.EventLog)
and put on the bus as ServiceStatus; a crashed vehicle's open tasks are reported lost."""

from __future__ import annotations

from collections.abc import Callable

from gcs.flight_health.limits import HealthLimits
from gcs.flight_health.monitor import ERROR, Finding, VehicleHealth
from gcs.flight_health.sample import Plan, Sample
from services.messages import cmasi

ON_GROUND, LANDING = 1, 4  # MAV_LANDED_STATE
STATUS_TYPE = {
    "INFO": cmasi.ServiceStatusType.Information,
    "WARNING": cmasi.ServiceStatusType.Warning,
    "ERROR": cmasi.ServiceStatusType.Error,
}


def service_status(f: Finding) -> cmasi.ServiceStatus:
    """The bus's copy of a finding: Warning/Error when it starts, Information when it clears."""
    kv = cmasi.KeyValuePair
    return cmasi.ServiceStatus(
        StatusType=STATUS_TYPE[f.level],
        Info=[
            kv(Key="VehicleID", Value=str(f.vehicle)),
            kv(Key="Check", Value=f.check),
            kv(Key="Status", Value="raised" if f.raised else "cleared"),
            kv(Key="Text", Value=f.text),
        ],
    )


class FleetHealth:
    """Flight health of every vehicle of a scenario. ``event(text, level, vehicle)`` reports,
    ``publish(msg)`` puts a message on the bus; ``frame`` turns lat/lon into local metres."""

    def __init__(
        self,
        scenario,
        event: Callable[..., None],
        publish: Callable[[object], None],
        ending: Callable[[int], bool] = lambda _vid: False,
        limits: HealthLimits | None = None,
    ) -> None:
        """``ending(vehicle)``: the gcs has begun the vehicle's end of flight (gcs.flight_end:
        the RTL or landing it flies then is asked for)."""
        self.ending = ending
        self.frame = scenario.context.frame
        self.event = event
        self.publish = publish
        self.limits = limits or HealthLimits()
        self.monitors: dict[int, VehicleHealth] = {}
        self.crashed: set[int] = set()
        self.lost: dict[int, int] = {}  # task → the crashed vehicle it was assigned to
        self.findings: list[Finding] = []
        self._ground: dict[int, float] = {}  # terrain MSL where a vehicle said it was on ground
        self._speeds = {
            c.ID: (c.MinimumSpeed, c.NominalSpeed)
            for c in scenario.objects(cmasi.AirVehicleConfiguration)
        }

    def monitor(self, vid: int) -> VehicleHealth:
        if vid not in self.monitors:
            self.monitors[vid] = VehicleHealth(vid, self.limits)
        return self.monitors[vid]

    def set_plan(self, vid: int, cmd: cmasi.MissionCommand) -> None:
        """The vehicle now flies ``cmd`` (its upload was accepted)."""
        self._report(self.monitor(vid).set_plan(Plan.of(cmd, self.frame)), None)

    def see(self, state: cmasi.AirVehicleState, link, progress, t_ms: int) -> None:
        """One telemetry state at scenario time ``t_ms``; ``progress``: the station's
        gcs.task_progress.Progress (whose tasks a crash loses)."""
        sample = self.sample(state, link, self.ending(state.ID), t_ms)
        if sample is not None:
            self._report(self.monitor(state.ID).see(sample), progress)

    def sample(self, state: cmasi.AirVehicleState, link, ending: bool, t_ms: int) -> Sample | None:
        """The Sample of a state and its link (None before the link's first HEARTBEAT: what
        the vehicle is doing is not known yet)."""
        a = getattr(link, "assembler", None)
        if a is None or not getattr(a, "heartbeat_seen", False):
            return None
        vid, loc = state.ID, state.Location
        landed = int(getattr(a, "landed_state", 0))
        if landed == ON_GROUND:
            self._ground[vid] = loc.Altitude
        n, e = self.frame.to_ne(loc.Latitude, loc.Longitude)
        home = a.home.get("altitude") if a.home else None
        min_speed, nominal = self._speeds.get(vid, (0.0, 0.0))
        mode = a.mode_name
        return Sample(
            t_ms=t_ms,
            north=n,
            east=e,
            alt_m=loc.Altitude,
            airspeed_mps=state.Airspeed,
            vertical_speed_mps=state.VerticalSpeed,
            energy_pct=state.EnergyAvailable,
            energy_rate_pct_s=state.ActualEnergyRate,
            waypoint=state.CurrentWaypoint,
            mode=mode,
            in_mission=a.in_mission_mode,
            mission_finished=a.mission is not None and a.progress.finished,
            gcs_ending=ending,
            landing=ending or landed == LANDING or "LAND" in mode,
            on_ground=landed == ON_GROUND,
            home_alt_m=None if home is None else home / 1000.0,
            ground_alt_m=self._ground.get(vid, 0.0),
            min_speed_mps=min_speed,
            nominal_speed_mps=nominal,
            statustext=tuple((t, text) for t, _severity, text in a.statustexts),
        )

    def _report(self, findings: list[Finding], progress) -> None:
        for f in findings:
            self.findings.append(f)
            self.event(f.text, f.level, f.vehicle)
            self.publish(service_status(f))
            if f.crashed:
                self._crashed(f.vehicle, progress)

    def _crashed(self, vid: int, progress) -> None:
        """Every task of the crashed vehicle not done yet is lost: one event each."""
        self.crashed.add(vid)
        if progress is None:
            return
        for task, owner in sorted(progress.assigned.items()):
            if owner == vid and not progress.done(task) and task not in self.lost:
                self.lost[task] = vid
                self.event(f"task {task} lost: vehicle {vid} crashed", ERROR, vid)

    def cannot_complete(self, progress) -> bool:
        """True when tasks were lost and every other assigned task is done: nothing left to
        wait for."""
        if not self.lost:
            return False
        return all(progress.done(t) or t in self.lost for t in progress.assigned)

    def end_text(self) -> str:
        """The one line that says why the flight cannot complete."""
        by = sorted(set(self.lost.values()))
        return (
            f"flight cannot complete: tasks {sorted(self.lost)} lost with crashed vehicle"
            f"{'s' if len(by) > 1 else ''} {', '.join(map(str, by))}"
        )
