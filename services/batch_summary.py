"""BatchSummaryService (uxas-tasks-extended §15.4): "what would it take?" for an operator.

A BatchSummaryRequest asks, for each vehicle and task, how long the vehicle needs to get to the
task and to do it, how much energy it would have left, whether it stays in radio range and
whether it would loiter over a keep-out zone. The service plans each (vehicle, task) pair, or each
ordered pair of tasks when relationships are given, as a sandbox TaskAutomationRequest through
the normal pipeline (sandbox: the tasks do not take the plan as the vehicle's), reads the times
off the planned waypoints and answers with one BatchSummaryResponse.

Fixes and decisions over the original, on purpose:
- request ids start at 2**40 and skip every id seen on the bus, so they never meet the
  validator's own (counted from 1) or anyone else's; the original counts from 1 and collides;
- each VehicleSummary is filled once, so a repeated or overlapping answer does not append its
  waypoints a second time;
- the generated requests keep the batch's OperatingRegion (the original plans them in region 0);
- a LoiterAction's Duration counts as time on task (the original counts only legs flown);
  otherwise times follow the tags, so a task that tags its approach (PointSearch) reports the
  approach as time on task, as the original does;
- with no radio tower known BeyondCommRange is False: nothing says the vehicle is out of range
  (the original says True); a disabled tower covers nothing (the original gives it 1 m);
- ConflictsWithROZ tests the whole loiter circle against the keep-out polygons (not 20
  samples) and ROZIDs lists the zones it crosses;
- an empty Vehicles list means every vehicle with a configuration and a state.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field

from shapely.geometry import Point

from services.geometry.move_out import keep_out_polygons
from services.messages import cmasi, impact, uxtask
from services.service import Service, register

FIRST_REQUEST_ID = 2**40
Key = tuple[int, int, int]  # (vehicle, initial task, destination task)


@dataclass
class Batch:
    """One BatchSummaryRequest in progress."""

    response: impact.BatchSummaryResponse
    summaries: dict[Key, impact.VehicleSummary] = field(default_factory=dict)
    filled: set[Key] = field(default_factory=set)
    pending: set[int] = field(default_factory=set)


@dataclass
class Tower:
    location: cmasi.Location3D
    range_m: float
    enabled: bool


@register
class BatchSummaryService(Service):
    TYPE_NAME = "BatchSummaryService"

    def configure(self, element=None, **attrs) -> None:
        super().configure(element, **attrs)
        # read so that a malformed value is reported; like the original, nothing depends on it
        self.fast_plan = bool(self.param("FastPlan", False, bool))

    def start(self) -> None:
        self.configs: dict[int, cmasi.EntityConfiguration] = {}
        self.states: dict[int, cmasi.EntityState] = {}
        self.towers: dict[int, Tower] = {}
        self.keep_out: dict[int, cmasi.KeepOutZone] = {}
        self.pending: dict[int, Batch] = {}
        self.used_ids: set[int] = set()
        self._next_id = FIRST_REQUEST_ID
        self.on(cmasi.EntityConfiguration, self._config)
        self.on(cmasi.EntityState, self._state)
        self.on(cmasi.KeepOutZone, lambda m: self.keep_out.__setitem__(m.ZoneID, m))
        self.on(impact.BatchSummaryRequest, self._batch_request)
        self.on(uxtask.TaskAutomationResponse, self._task_response)
        self.on(uxtask.UniqueAutomationRequest, lambda m: self.used_ids.add(m.RequestID))
        self.on(uxtask.TaskAutomationRequest, lambda m: self.used_ids.add(m.RequestID))
        self.on(impact.ImpactAutomationRequest, lambda m: self.used_ids.add(m.RequestID))

    def busy(self) -> bool:
        return bool(self.pending)

    # -- stores ---------------------------------------------------------------------------------
    def _config(self, msg: cmasi.EntityConfiguration) -> None:
        if isinstance(msg, impact.RadioTowerConfiguration):
            self.towers[msg.ID] = Tower(msg.Position, float(msg.Range), msg.Enabled)
        else:
            self.configs[msg.ID] = msg

    def _state(self, msg: cmasi.EntityState) -> None:
        tower = self.towers.get(msg.ID)
        if isinstance(msg, impact.RadioTowerState):
            if tower is not None:
                tower.location, tower.enabled = msg.Location, msg.Enabled
            return
        self.states[msg.ID] = msg

    # -- the batch ------------------------------------------------------------------------------
    def _fresh_id(self) -> int:
        while self._next_id in self.used_ids:
            self._next_id += 1
        rid = self._next_id
        self._next_id += 1
        self.used_ids.add(rid)
        return rid

    def _batch_request(self, msg: impact.BatchSummaryRequest) -> None:
        vehicles_ = list(msg.Vehicles) or [v for v in sorted(self.configs) if v in self.states]
        tasks = list(dict.fromkeys(msg.TaskList))
        batch = Batch(
            impact.BatchSummaryResponse(
                ResponseID=msg.RequestID,
                Summaries=[impact.TaskSummary(TaskID=t, BestEffort=100.0) for t in tasks],
            )
        )
        by_task = {s.TaskID: s for s in batch.response.Summaries}
        requests: list[cmasi.AutomationRequest] = []

        def summary(v: int, initial: int, destination: int) -> None:
            vs = impact.VehicleSummary(
                VehicleID=v,
                DestinationTaskID=destination,
                InitialTaskID=initial,
                TimeToArrive=-1,
                TimeOnTask=-1,
            )
            batch.summaries[(v, initial, destination)] = vs
            by_task[destination].PerformingVehicles.append(vs)

        region = msg.OperatingRegion
        if not msg.TaskRelationships.strip():
            for t in tasks:
                for v in vehicles_:
                    summary(v, 0, t)
                    requests.append(_request([t], "", v, region))
        else:
            for v in vehicles_:
                for i in tasks:
                    summary(v, 0, i)  # filled by the first leg of the pairs below
                for i in tasks:
                    for j in tasks:
                        if j != i:
                            summary(v, i, j)
                            requests.append(_request([i, j], f".(p{i} p{j})", v, region))
        if not requests:
            self.publish(batch.response)
            return
        for ar in requests:
            rid = self._fresh_id()
            batch.pending.add(rid)
            self.pending[rid] = batch
            self.publish(
                uxtask.TaskAutomationRequest(RequestID=rid, OriginalRequest=ar, SandBoxRequest=True)
            )

    def _task_response(self, msg: uxtask.TaskAutomationResponse) -> None:
        batch = self.pending.pop(msg.ResponseID, None)
        if batch is None:
            return  # not ours, or an answer repeated
        batch.pending.discard(msg.ResponseID)
        for mission in (msg.OriginalResponse or cmasi.AutomationResponse()).MissionCommandList:
            if mission is not None:
                self._read_mission(batch, mission)
        if not batch.pending:
            self._finish(batch)

    def _read_mission(self, batch: Batch, mission: cmasi.MissionCommand) -> None:
        """Cut the mission into task segments (each from the end of the previous one through the
        task's last tagged waypoint) and time each into its VehicleSummary."""
        wps = mission.WaypointList
        previous, start = 0, 0
        for task, end in _segment_ends(wps):
            key = (mission.VehicleID, previous, task)
            if key in batch.summaries and key not in batch.filled:
                batch.filled.add(key)
                self._fill(batch.summaries[key], wps[start : end + 1], task, mission.VehicleID)
            previous, start = task, end

    def _fill(self, vs: impact.VehicleSummary, wps: list[cmasi.Waypoint], task: int, vid: int):
        config = self.configs.get(vid)
        nominal = float(config.NominalSpeed) if config is not None else 0.0
        frame = self.context.frame
        arrive = on_task = 0.0
        for a, b in zip(wps, wps[1:], strict=False):
            speed = b.Speed if b.Speed > 0 else nominal
            dist = math.dist(
                frame.to_ne(a.Latitude, a.Longitude), frame.to_ne(b.Latitude, b.Longitude)
            )
            ms = dist / speed * 1000.0 if speed > 0 else 0.0
            if task in a.AssociatedTasks:
                on_task += ms
            else:
                arrive += ms
        for w in wps:
            if task in w.AssociatedTasks:
                on_task += sum(
                    max(a.Duration, 0)
                    for a in w.VehicleActionList
                    if isinstance(a, cmasi.LoiterAction)
                )
        vs.WaypointList = [copy.deepcopy(w) for w in wps]
        vs.FirstWaypoint = wps[0].Number if wps else 0
        vs.TimeToArrive = _ms(arrive)
        vs.TimeOnTask = _ms(on_task)

    # -- what the plans mean ----------------------------------------------------------------------
    def _finish(self, batch: Batch) -> None:
        polygons = keep_out_polygons(self.keep_out.values(), self.context.frame)
        for summary in batch.response.Summaries:
            for vs in summary.PerformingVehicles:
                vs.ROZIDs = self._conflicts(vs.WaypointList, polygons)
                vs.ConflictsWithROZ = bool(vs.ROZIDs)
                vs.EnergyRemaining = self._energy(vs)
                vs.BeyondCommRange = self._beyond_comm_range(vs)
        self.publish(batch.response)

    def _conflicts(self, wps: list[cmasi.Waypoint], polygons) -> list[int]:
        frame = self.context.frame
        hit: set[int] = set()
        for w in wps:
            for a in w.VehicleActionList:
                if not isinstance(a, cmasi.LoiterAction) or a.Location is None:
                    continue
                n, e = frame.to_ne(a.Location.Latitude, a.Location.Longitude)
                if not (math.isfinite(n) and math.isfinite(e) and math.isfinite(a.Radius)):
                    continue
                circle = Point(e, n).buffer(a.Radius).exterior if a.Radius > 0 else Point(e, n)
                hit.update(zid for zid, poly in polygons if poly.intersects(circle))
        return sorted(hit)

    def _energy(self, vs: impact.VehicleSummary) -> float:
        state = self.states.get(vs.VehicleID)
        if state is None:
            return 100.0
        spent_s = (max(vs.TimeToArrive, 0) + max(vs.TimeOnTask, 0)) / 1000.0
        left = state.EnergyAvailable - spent_s * state.ActualEnergyRate
        return max(left, 0.0) if math.isfinite(left) else 0.0

    def _beyond_comm_range(self, vs: impact.VehicleSummary) -> bool:
        if not self.towers:
            return False
        towers = [t for _, t in sorted(self.towers.items()) if t.enabled]
        config = self.configs.get(vs.VehicleID)
        radio = max(
            (
                p.Range
                for p in (config.PayloadConfigurationList if config is not None else [])
                if isinstance(p, impact.RadioConfiguration)
            ),
            default=0.0,
        )
        points = [(w, _loiter_radius(w)) for w in vs.WaypointList]
        state = self.states.get(vs.VehicleID)
        if state is not None:
            points.append((state.Location, 0.0))
        frame = self.context.frame
        for tower in towers:
            reach = max(tower.range_m, radio)
            tn, te = frame.to_ne(tower.location.Latitude, tower.location.Longitude)
            if all(
                math.dist((tn, te), frame.to_ne(p.Latitude, p.Longitude)) + extra <= reach
                for p, extra in points
            ):
                return False
        return True


def _segment_ends(wps: list[cmasi.Waypoint]) -> list[tuple[int, int]]:
    """(task, index of its segment's last waypoint) in flight order: a tagged waypoint that is
    not the last starts a segment for its first task; the next waypoint without that task (or
    the last one) ends it."""
    out: list[tuple[int, int]] = []
    current = None
    for i, w in enumerate(wps):
        first = w.AssociatedTasks[0] if w.AssociatedTasks else None
        if current is not None and current not in w.AssociatedTasks:
            out.append((current, i if first is None else i - 1))
            current = None
        if current is None and first is not None and i < len(wps) - 1:
            current = first
    if current is not None:
        out.append((current, len(wps) - 1))
    return out


def _request(tasks: list[int], relationships: str, vehicle: int, region: int):
    return cmasi.AutomationRequest(
        EntityList=[vehicle],
        TaskList=list(tasks),
        TaskRelationships=relationships,
        OperatingRegion=region,
    )


def _loiter_radius(w: cmasi.Waypoint) -> float:
    return max(
        (max(a.Radius, 0.0) for a in w.VehicleActionList if isinstance(a, cmasi.LoiterAction)),
        default=0.0,
    )


def _ms(value: float) -> int:
    return int(round(value)) if math.isfinite(value) else -1
