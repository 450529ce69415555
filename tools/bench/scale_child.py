"""The scale benchmark's child (tools/bench/scale.py): one pipeline run in its own process.

Run as a script, ``python -P scale_child.py CFG OUT`` with the measured source tree first on
``PYTHONPATH``: it plans CFG on a Bus as `gcs plan` does and pickles to OUT what the parent
prints (walls from bus observer timestamps, the assignment's Seconds and Cost, the matrix as
columns, the routes asked, peak RSS of itself and of the assignment's forked helper, or why
the run failed). It imports nothing from tools/, so it runs against a tree that predates them.
"""

from __future__ import annotations

import pickle
import re
import resource
import sys
import time

ATBB = "AssignmentTreeBranchBoundService"


def child(cfg: str, out: str) -> int:
    """Plan ``cfg`` on a Bus as `gcs plan` does and pickle what the parent prints to ``out``."""
    from services.bus import BROADCAST, Bus
    from services.messages import cmasi, route, uxtask
    from services.runner import build
    from services.scenario import load_scenario

    seen: dict = {"plans": {}, "routes_asked": 0}

    def observe(env) -> None:
        msg, now = env.msg, time.perf_counter()
        kind = type(msg)
        if kind is cmasi.AutomationRequest:
            seen.setdefault("request_at", now)
        elif kind is uxtask.UniqueAutomationRequest:
            seen.setdefault("unique_at", now)
            seen.setdefault("unique", msg)
        elif kind is uxtask.TaskPlanOptions:
            seen["plans"][msg.TaskID] = msg
        elif kind is route.RoutePlanRequest:
            seen["routes_asked"] += len(msg.RouteRequests)
        elif kind is uxtask.AssignmentCostMatrix:
            seen.setdefault("matrix_at", now)
            seen.setdefault("matrix", msg)
        elif kind is cmasi.AutomationResponse and env.to == BROADCAST:
            seen.setdefault("response_at", now)

    row: dict = {}
    bus = None
    try:
        scenario = load_scenario(cfg)
        bus = Bus()
        bus.observers.append(observe)
        run = build(scenario, bus)
        run.run()
        row["done_epoch"] = time.time()
        atbb = run.service(ATBB)
        results = getattr(atbb, "results", [])
        if results:
            row["cost"], row["search_s"] = results[-1]["Cost"], results[-1]["Seconds"]
    except MemoryError as exc:  # it escaped the bus's fault guard (which itself ran out)
        seen.clear()
        row["reason"] = f"MemoryError at {_innermost(exc)}"
    faults = getattr(bus, "faults", [])
    if faults:
        f, escaped = faults[0], row.get("reason")
        at = _trace_at(getattr(f, "trace", ""))
        row["reason"] = f"service {f.service} failed on {f.what}: {f.error.strip()}{at}"[:200]
        row["reason"] += f"; then {escaped}" if escaped else ""
    _times(row, seen)
    matrix = seen.get("matrix")
    if matrix is not None:
        row["legs"] = len(matrix.CostMatrix)
        row["matrix_cols"] = _columns(matrix.CostMatrix)
        row["matrix_head"] = (matrix.CorrespondingAutomationRequestID, matrix.OperatingRegion)
        row["unique"], row["plans"] = seen.get("unique"), seen.get("plans")
    row["routes_asked"] = seen.get("routes_asked")
    row["maxrss_kb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    row["helper_rss_kb"] = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    with open(out, "wb") as fh:
        pickle.dump(row, fh, protocol=pickle.HIGHEST_PROTOCOL)
    return 0


def leg_fields() -> tuple[str, ...]:
    """The TaskOptionCost fields, from the message model of the tree on the path."""
    from services.messages import uxtask

    return tuple(f.name for f in uxtask.TaskOptionCost.LMCP_FIELDS)


def _columns(entries) -> dict:
    """The TaskOptionCost entries as one int64 array per field: numpy columns pickle compactly,
    whether the tree keeps the matrix as a list of structs or as columns already."""
    import numpy as np

    have = getattr(entries, "columns", None)
    if have is not None:
        return {name: np.asarray(have[name], dtype=np.int64) for name in leg_fields()}
    return {
        name: np.fromiter((getattr(c, name) for c in entries), np.int64, len(entries))
        for name in leg_fields()
    }


def _innermost(exc: BaseException) -> str:
    """Where an exception (or the one it was raised while handling) was last in service code
    other than the bus: path:line function. Walks frames without formatting them, as memory
    may have run out."""
    where, seen = "?", 0
    while exc is not None and seen < 50 and where == "?":  # a chain of MemoryErrors, few frames
        tb, seen = exc.__traceback__, seen + 1
        while tb is not None:
            code = tb.tb_frame.f_code
            path = code.co_filename
            if "/services/" in path and not path.endswith("/bus.py"):
                where = f"{path[path.rindex('/services/') + 1 :]}:{tb.tb_lineno} {code.co_name}"
            tb = tb.tb_next
        exc = exc.__context__
    return where


def _trace_at(trace: str) -> str:
    """`` at services/x.py:12 fn``: the innermost service frame of a formatted traceback."""
    frames = re.findall(r'File ".*?/(services/[^"]+)", line (\d+), in (\w+)', trace)
    frames = [f for f in frames if not f[0].endswith("/bus.py")]
    return f" at {frames[-1][0]}:{frames[-1][1]} {frames[-1][2]}" if frames else ""


def _times(row: dict, seen: dict) -> None:
    def span(a: str, b: str) -> float | None:
        return seen[b] - seen[a] if a in seen and b in seen else None

    row["total_s"] = span("request_at", "response_at")
    row["matrix_s"] = span("unique_at", "matrix_at")


if __name__ == "__main__":
    sys.exit(child(sys.argv[1], sys.argv[2]))
