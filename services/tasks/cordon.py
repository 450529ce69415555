"""CordonTask (uxas-tasks-extended §10): ground vehicles close the roads that leave a circle.

The road planner (OsmPlannerService) names the egress nodes, the road nodes just outside the
circle on every road that crosses it; each alternative of the composition sends the requested
vehicles to distinct nodes. Implementation is the base one: drive to the node and stop there.

Differences from the original, on purpose (§10 quirks):
- The composition is over the requested eligible vehicles, not the request's raw EntityList.
- Each (alternative, vehicle) pair is its own option: the process algebra (§4) forbids an option
  twice in one composition, so the original's options per (node, vehicle), repeated across
  alternatives, cannot be used. At most 64 alternatives are offered, the first in order.
- No egress answer within ``EgressTimeout_ms`` (TaskOptions, default 3000 ms of scenario time,
  under the validator's 5 s default) → an error and TaskPlanOptions without options, instead of
  waiting for ever; no egress node → the same, at once.
"""

from __future__ import annotations

import itertools
import math

from services.clock import Timer
from services.messages import cmasi, impact, route
from services.tasks import task_geometry as geo
from services.tasks.task_service import OptionPlan, TaskService, register_task

MAX_ALTERNATIVES = 64
EGRESS_TIMEOUT_MS = 3000  # the warning below says "3 s"


def ordered_selections(
    vehicle_ids: list[int], locations: int, cap: int = MAX_ALTERNATIVES
) -> list[list[tuple[int, int]]]:
    """Alternatives as (vehicle, location index) pairs, every vehicle or every location used.

    K vehicles ≤ N locations: each ordered choice of K locations, vehicle i taking the i-th;
    K > N: each ordered choice of N vehicles, the i-th taking location i. Choices come
    combination by combination (lexicographic in positions), each followed by its permutations
    in lexicographic order, as the original enumerates them; at most ``cap``."""
    k = len(vehicle_ids)
    out: list[list[tuple[int, int]]] = []
    if k == 0 or locations == 0:
        return out
    if k <= locations:
        choices = (
            perm
            for combo in itertools.combinations(range(locations), k)
            for perm in itertools.permutations(combo)
        )
        pairs = ([(vehicle_ids[i], loc) for i, loc in enumerate(c)] for c in choices)
    else:
        choices = (
            perm
            for combo in itertools.combinations(range(k), locations)
            for perm in itertools.permutations(combo)
        )
        pairs = ([(vehicle_ids[v], i) for i, v in enumerate(c)] for c in choices)
    return list(itertools.islice(pairs, cap))


@register_task
class CordonTaskService(TaskService):
    """Options appear when the road planner's EgressRouteResponse comes back."""

    TYPE_NAME = "CordonTaskService"
    TASK_TYPE = impact.CordonTask

    def __init__(self, context=None, name: str | None = None, task: cmasi.Task | None = None):
        super().__init__(context, name, task)
        self.vehicle_ids: list[int] = []
        self.egress_nodes: list[cmasi.Location3D] = []
        self._egress_wait: int | None = None  # RequestID of the request waiting for nodes
        self._egress_timer: Timer | None = None

    def check_task(self, task: impact.CordonTask) -> str | None:
        if geo.missing(task.CordonLocation):
            return "no CordonLocation"
        if task.StandoffDistance <= 0:
            return f"StandoffDistance {task.StandoffDistance:g} m: the cordon circle is empty"
        return None

    def start(self) -> None:
        super().start()
        self.on(route.EgressRouteResponse, self._on_egress)

    def busy(self) -> bool:
        return self.waiting_for_egress()

    def waiting_for_egress(self) -> bool:
        """True while the current request's egress nodes have not come back."""
        return (
            self._egress_wait is not None
            and self.request is not None
            and self.request.RequestID == self._egress_wait
        )

    def timeout_ms(self) -> int:
        raw = self.task_options.get("EgressTimeout_ms", "")
        try:
            return max(1, int(float(raw))) if raw else EGRESS_TIMEOUT_MS
        except (ValueError, OverflowError):
            self.warn(f"TaskOptions EgressTimeout_ms '{raw}' is not a number; 3 s it is")
            return EGRESS_TIMEOUT_MS

    def build_options(self, configs: list[cmasi.EntityConfiguration]) -> None:
        """Ask the road planner for the egress nodes; options are built from its answer."""
        self.vehicle_ids = sorted(c.ID for c in configs)
        self._stop_waiting()
        rid = self.request.RequestID
        self._egress_wait = rid
        self._egress_timer = self.call_later(self.timeout_ms(), lambda: self._egress_timeout(rid))
        self.publish(
            route.EgressRouteRequest(
                RequestID=self.task_id,
                StartLocation=self.task.CordonLocation,
                Radius=float(self.task.StandoffDistance),
            )
        )

    def maybe_publish_options(self) -> None:
        if not self.waiting_for_egress():
            super().maybe_publish_options()

    def _stop_waiting(self) -> None:
        self._egress_wait = None
        if self._egress_timer is not None:
            self._egress_timer.cancel()
            self._egress_timer = None

    def _egress_timeout(self, rid: int) -> None:
        if not self.waiting_for_egress() or self._egress_wait != rid:
            return
        self._stop_waiting()
        self.error(
            f"no EgressRouteResponse {self.task_id} within {self.timeout_ms()} ms "
            "(is an OsmPlannerService running?); no options"
        )
        self.maybe_publish_options()

    def _on_egress(self, msg: route.EgressRouteResponse) -> None:
        if msg.ResponseID != self.task_id or not self.waiting_for_egress():
            return
        self._stop_waiting()
        self.egress_nodes = list(msg.NodeLocations)
        if not self.egress_nodes:
            self.error(
                f"no road leaves the {self.task.StandoffDistance:g} m cordon circle; no options"
            )
        alternatives = ordered_selections(self.vehicle_ids, len(self.egress_nodes))
        k, n = len(self.vehicle_ids), len(self.egress_nodes)
        possible = math.perm(max(k, n), min(k, n)) if k and n else 0
        if possible > len(alternatives):
            self.warn(f"{possible} cordon alternatives; the first {len(alternatives)} offered")
        for alt, pairs in enumerate(alternatives):
            for vid, node in pairs:
                where = self.egress_nodes[node]
                plan = self.add_option(where, 0.0, where, 0.0, [vid])
                plan.extra.update(alternative=alt, node=node + 1)
        self.maybe_publish_options()

    def composition(self, plans: list[OptionPlan]) -> str:
        """``+( .(…) .(…) … )``: one alternative's vehicles all go, each to its own node."""
        if not plans:
            return ""
        by_alt: dict[int, list[int]] = {}
        for p in plans:
            by_alt.setdefault(p.extra["alternative"], []).append(p.option.OptionID)
        parts = (".(" + " ".join(f"p{o}" for o in by_alt[k]) + ")" for k in sorted(by_alt))
        return "+(" + " ".join(parts) + ")"
