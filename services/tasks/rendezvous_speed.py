"""The speed trim of a RendezvousTask while on task (uxas-tasks-extended §12, active hook).

Every entity's on-task distance left is kept from its states; an aircraft on the task aims at the
mean time to go of the participants still on their way, within what every one of them can fly,
and gets a SpeedOverrideAction (the gcs makes it MAV_CMD_DO_CHANGE_SPEED).

Differences from the original, on purpose: distances are compared with distances (the original
compares a distance with a speed: a neighbour counts when it has distance left and more than a
second to go); a neighbour without a configuration gets [v0, v0] (the original crashes), one with a
non-air configuration its own nominal speed; an empty time window gives its midpoint; a vehicle is
commanded only when its speed changes by more than 0.5 m/s, else at most every 2 s of scenario
time (not on every state: each is a MAVLink command), and back to nominal speed when it leaves.

A mixin of TaskService, like TaskProgress: it uses the task's stores and publishing.
"""

from __future__ import annotations

import math

from services.messages import cmasi, uxnative, uxtask

SPEED_STEP_MPS = 0.5  # a change worth a command at once
SPEED_REFRESH_MS = 2000  # smaller changes: one command per this much scenario time at most
SAME_SPEED_MPS = 0.01
NEIGHBOUR_STALE_MS = 5000


class RendezvousSpeed:
    """Remaining distances of every entity and speed commands for the vehicles on the task."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.routes: dict[int, dict[int, cmasi.Waypoint]] = {}
        self.remaining: dict[int, tuple[float, int]] = {}  # entity → (on-task metres, Time)
        self.sent: dict[int, tuple[float, int]] = {}  # vehicle → (speed, when) last commanded

    def _on_unique_response(self, msg: uxtask.UniqueAutomationResponse) -> None:
        super()._on_unique_response(msg)
        req = self.requests.get(msg.ResponseID)
        if req is not None and not req.SandBoxRequest:
            for mission in msg.OriginalResponse.MissionCommandList:
                self._remember_mission(mission)

    def _remember_mission(self, msg: cmasi.MissionCommand) -> None:
        super()._remember_mission(msg)
        fresh = {w.Number: w for w in msg.WaypointList}
        known = self.routes.get(msg.VehicleID)
        if known is not None and all(n in known for n in fresh):
            known.update(fresh)  # a segment of the plan (WaypointPlanManager)
        else:
            self.routes[msg.VehicleID] = fresh

    def _on_state(self, msg: cmasi.EntityState) -> None:
        self.remaining[msg.ID] = (self._remaining_m(msg), msg.Time)
        was_active = msg.ID in self.active
        super()._on_state(msg)
        if was_active and msg.ID not in self.active:
            self._restore_speed(msg.ID)

    def _remaining_m(self, state: cmasi.EntityState) -> float:
        """On-task distance left: to the current waypoint, then along the tagged ones."""
        route_ = self.routes.get(state.ID, {})
        frame = self.context.frame
        here = frame.to_ne(state.Location.Latitude, state.Location.Longitude)
        d, seen = 0.0, set()
        wp = route_.get(state.CurrentWaypoint)
        while wp is not None and self.task_id in wp.AssociatedTasks and wp.Number not in seen:
            seen.add(wp.Number)
            there = frame.to_ne(wp.Latitude, wp.Longitude)
            d, here = d + math.dist(here, there), there
            wp = route_.get(wp.NextWaypoint)
        return d

    def _limits(self, vid: int, default: float) -> tuple[float, float, float]:
        """(nominal, min, max) speeds; fixed at the nominal without an air configuration."""
        config = self.configs.get(vid)
        v0 = float(config.NominalSpeed) if config is not None else 0.0
        v0 = v0 if v0 >= 1e-4 else default
        if not isinstance(config, cmasi.AirVehicleConfiguration):
            return v0, v0, v0
        lo = config.MinimumSpeed if 1e-4 <= config.MinimumSpeed <= v0 else v0
        hi = config.MaximumSpeed if config.MaximumSpeed >= v0 else v0
        return v0, lo, hi

    def while_active(self, state: cmasi.EntityState, first: bool) -> None:
        """Trim the speed so that the participants still on their way arrive together."""
        if not isinstance(self.configs.get(state.ID), cmasi.AirVehicleConfiguration):
            return
        fallback = getattr(state, "Airspeed", 0.0) or state.Groundspeed
        v0, lo, hi = self._limits(state.ID, float(fallback))
        if v0 < 1e-4:
            return
        d = self.remaining[state.ID][0]
        tmid, tmax, tmin = d / v0 * 1000.0, d / lo * 1000.0, d / hi * 1000.0
        desired = [tmid]
        for n, (dn, t_n) in sorted(self.remaining.items()):
            if n == state.ID or dn <= 0.0:
                continue  # not on its way to the rendezvous
            nv, nlo, nhi = self._limits(n, v0)
            dt = max(0, state.Time - t_n)
            nmid = dn / nv * 1000.0 - dt
            if nmid > 1000.0 and dt < NEIGHBOUR_STALE_MS:
                desired.append(nmid)
                tmax = min(tmax, dn / nlo * 1000.0 - dt)
                tmin = max(tmin, dn / nhi * 1000.0 - dt)
        mean = sum(desired) / len(desired)
        rtime = min(max(mean, tmin), tmax) if tmin <= tmax else (tmin + tmax) / 2.0
        speed = v0
        if rtime > 1000.0 and tmid > 1000.0:  # more than a second to go
            speed = min(max(d / (rtime / 1000.0), lo), hi)
            speed = min(max(speed + 2.0 * (speed - v0), lo), hi)
        last = self.sent.get(state.ID, (v0, None))  # nothing sent yet: flying nominal
        change, now = abs(speed - last[0]), self.now_ms()
        if change < SAME_SPEED_MPS:
            return
        if change <= SPEED_STEP_MPS and last[1] is not None and now - last[1] < SPEED_REFRESH_MS:
            return
        self.sent[state.ID] = (speed, now)
        self._send_speed(state.ID, speed)

    def _restore_speed(self, vid: int) -> None:
        """Off the task: back to nominal speed if it was changed."""
        last = self.sent.pop(vid, None)
        v0 = self._limits(vid, 0.0)[0]
        if last is not None and abs(last[0] - v0) >= SAME_SPEED_MPS and v0 > 0.0:
            self._send_speed(vid, v0)

    def _send_speed(self, vid: int, speed: float) -> None:
        action = uxnative.SpeedOverrideAction(
            VehicleID=vid, Speed=float(speed), AssociatedTaskList=[self.task_id]
        )
        self.command(vid, [action])
