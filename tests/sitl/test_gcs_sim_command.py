"""`gcs sim`: the scenario's air vehicles become simulated aircraft, each its own sysid and port."""

import socket
import subprocess
import sys

from pymavlink import mavutil

from tests.conftest import ROOT, SCENARIOS

ASSIGN = SCENARIOS / "openuxas/05_AssignTasks/AssignTasks_cfg.xml"


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_gcs_sim_flies_the_scenario_vehicles_and_they_heartbeat_to_the_gcs_port():
    port = _free_port()
    gcs = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=255)
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "gcs.cli",
            "sim",
            str(ASSIGN),
            "--port",
            str(port),
            "--speedup",
            "20",
            "--duration",
            "60",
        ],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        seen = set()
        for _ in range(400):
            msg = gcs.recv_match(type="HEARTBEAT", blocking=True, timeout=0.5)
            if msg is not None:
                seen.add(msg.get_srcSystem())
            if seen == {1, 2}:
                break
        assert seen == {1, 2}
        out, err = proc.communicate(timeout=60)
        assert proc.returncode == 0, err
        ready = [ln for ln in out.splitlines() if ln.startswith("SIM READY")]
        assert [ln.split()[2] for ln in ready] == ["id=1", "id=2"]
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(10)
        gcs.close()


def test_gcs_sim_bad_input_is_one_line_exit_2(tmp_path):
    for args in (["sim"], ["sim", str(tmp_path / "none.xml")], ["sim", "--vehicle", "x.toml"]):
        done = subprocess.run(
            [sys.executable, "-m", "gcs.cli", *args],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert done.returncode == 2
        assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
