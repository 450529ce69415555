"""One campaign run: one `gcs fly` child process (its own ports: fly picks free ones) in its own
process group and folder, bounded in wall time, judged into a ▶ runs.jsonl record.

The child runs in DIR/runs/<id>/, so what a cfg writes into its working folder (the
AutomationDiagrams) stays with the run. A child still running at its kill bound is hung: its
whole process group (the gcs and its sim process) is killed, and the run fails with that reason;
nothing a child does can stop the campaign."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from gcs.campaign.expect import empty_metrics, judge, measure, scenario_of
from gcs.campaign.variations import Run

TERM_GRACE_S = 5.0  # after SIGTERM, this long before SIGKILL
_LIVE: set[subprocess.Popen] = set()  # this process's children still flying (kill_all)
_LIVE_LOCK = threading.Lock()
ROOT = Path(__file__).resolve().parent.parent.parent  # the project, importable by the child
FILES = {
    "flight_json": "flight.json",
    "rrd": "flight.rrd",
    "bus_log": "bus.jsonl.zst",
    "stderr": "stderr.txt",
}


def fly_command(run: Run, folder: Path) -> list[str]:
    """The `gcs fly` command line of a run: outputs into ``folder``, its variation as options."""
    v = run.variation
    cmd = [
        sys.executable,
        "-m",
        "gcs.cli",
        "fly",
        run.scenario,
        "--json",
        "--speedup",
        repr(float(v["speedup"])),
        "--timeout",
        repr(float(run.fly_timeout_s)),
        "--rrd",
        str(folder / FILES["rrd"]),
        "--log",
        str(folder / FILES["bus_log"]),
        "--seed",
        str(v["seed"]),
    ]
    for key, option in (
        ("udp_loss", "--udp-loss"),
        ("udp_delay_ms", "--udp-delay-ms"),
        ("start_jitter_m", "--start-jitter-m"),
    ):
        if v.get(key):
            cmd += [option, repr(float(v[key]))]
    if "wind_from_deg" in v or "wind_speed_mps" in v:
        cmd += ["--wind", f"{v.get('wind_from_deg', 0.0):g}/{v.get('wind_speed_mps', 0.0):g}"]
    return cmd


def run_one(run: Run, out_dir: str) -> dict:
    """Fly one run and return its record. Any outcome of the child is a record, never an
    exception: a worker that raises would lose the run's reason."""
    out = Path(out_dir)
    folder = out / "runs" / run.id
    folder.mkdir(parents=True, exist_ok=True)
    for name in FILES.values():
        (folder / name).unlink(missing_ok=True)  # an earlier campaign's files are not this run's
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    env.setdefault("MAVLINK20", "1")
    start = time.monotonic()
    with (
        open(folder / FILES["flight_json"], "wb") as stdout,
        open(folder / FILES["stderr"], "wb") as stderr,
    ):
        child = subprocess.Popen(
            fly_command(run, folder),
            cwd=folder,
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=stdout,
            stderr=stderr,
            start_new_session=True,  # its own process group: killed whole, sims included
        )
        with _LIVE_LOCK:
            _LIVE.add(child)
        try:
            status = child.wait(timeout=run.kill_after_s)
            hung = False
            _kill_stragglers(child)
        except subprocess.TimeoutExpired:
            hung = True
            status = _kill_group(child)
        finally:
            with _LIVE_LOCK:
                _LIVE.discard(child)
    wall_s = round(time.monotonic() - start, 2)
    return judged_record(run, out, folder, status, hung, wall_s)


def kill_all() -> None:
    """Kill every child still flying (the campaign was interrupted): in their own process
    groups, they do not get the terminal's Ctrl-C."""
    with _LIVE_LOCK:
        children = list(_LIVE)
    for child in children:
        try:
            os.killpg(child.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def _kill_stragglers(child: subprocess.Popen) -> None:
    """Whatever the finished child left running in its process group (a sim it did not stop)."""
    try:
        os.killpg(child.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass  # the usual case: the group ended with its leader


def _kill_group(child: subprocess.Popen) -> int:
    """SIGTERM to the child's process group, SIGKILL if it is still there after a grace."""
    for sig, wait_s in ((signal.SIGTERM, TERM_GRACE_S), (signal.SIGKILL, None)):
        try:
            os.killpg(child.pid, sig)
        except ProcessLookupError:
            break
        try:
            return child.wait(timeout=wait_s)
        except subprocess.TimeoutExpired:
            continue
    return child.wait()


def judged_record(
    run: Run, out: Path, folder: Path, status: int, hung: bool, wall_s: float
) -> dict:
    """The ▶ runs.jsonl record of a finished (or killed) child."""
    metrics, failures = empty_metrics(), []
    flight = None if hung else _flight_json(folder / FILES["flight_json"])
    said = _last_line(folder / FILES["stderr"])
    if hung:
        text = f"hung: killed at its wall bound of {run.kill_after_s:g} s"
        failures.append(_run_failure(run.kill_after_s, wall_s, text))
    elif flight is None:
        text = f"crashed: no flight JSON (exit status {status}{_signal_name(status)}); {said}"
        failures.append(_run_failure(0, status, text))
    else:
        scenario = scenario_of(run.scenario)
        metrics = measure(flight, scenario)
        failures += judge(metrics, run.expect, has_keep_out=bool(_keep_out(scenario)))
        if status != 0:
            failures.append(_run_failure(0, status, f"gcs fly exit status {status}: {said}"))
    metrics["wall_s"] = wall_s
    metrics["exit_status"] = None if hung else status
    return _record(run, failures, metrics, _artifacts(out, folder, flight is not None))


def unflown_record(run: Run, out: Path, text: str) -> dict:
    """The record of a run whose worker failed before its child could be judged."""
    folder = out / "runs" / run.id
    return _record(
        run, [_run_failure(None, None, text)], empty_metrics(), _artifacts(out, folder, False)
    )


def _artifacts(out: Path, folder: Path, flown: bool) -> dict:
    """The run's files that exist, relative to DIR (no flight JSON unless one was read)."""
    found = {
        key: str((folder / name).relative_to(out)) if (folder / name).exists() else None
        for key, name in FILES.items()
    }
    if not flown:
        found["flight_json"] = None
    return found


def _record(run: Run, failures: list[dict], metrics: dict, artifacts: dict) -> dict:
    return {
        "id": run.id,
        "scenario": run.scenario,
        "scenario_name": run.scenario_name,
        "draw": run.draw,
        "seed": run.seed,
        "variation": dict(run.variation),
        "passed": not failures,
        "reason": "; ".join(f["text"] for f in failures),
        "failures": failures,
        "metrics": metrics,
        "artifacts": artifacts,
    }


def _run_failure(limit, value, text: str) -> dict:
    return {"expect": "run", "limit": limit, "value": value, "text": text}


def _keep_out(scenario) -> list:
    from services.messages import cmasi

    return list(scenario.objects(cmasi.KeepOutZone))


def _flight_json(path: Path) -> dict | None:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and "Vehicles" in data else None


def _signal_name(status: int) -> str:
    if status >= 0:
        return ""
    try:
        return f", {signal.Signals(-status).name}"
    except ValueError:
        return ""


def _last_line(path: Path) -> str:
    """The child's last stderr line that says something: usually why it stopped."""
    try:
        lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError:
        return "no stderr"
    said = [ln.strip() for ln in lines if ln.strip() and not ln.startswith("gcs: diagram")]
    return said[-1][:300] if said else "nothing on stderr"
