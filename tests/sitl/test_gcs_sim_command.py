"""`gcs sim`: the scenario's air vehicles become simulated aircraft, each its own sysid and port."""

import hashlib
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


def test_gcs_sim_with_a_signing_key_signs_with_it(tmp_path):
    """Checked by pymavlink's own signing (mavutil.setup_signing), not by our signer: with the
    key every HEARTBEAT verifies; with another key none does."""
    key_file = tmp_path / "signing.key"
    key_file.write_text("correct horse battery staple\n")
    key = hashlib.sha256(b"correct horse battery staple").digest()
    port = _free_port()
    right = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=255)
    right.setup_signing(key, sign_outgoing=True)
    cmd = [sys.executable, "-m", "gcs.cli", "sim", str(ASSIGN), "--port", str(port)]
    cmd += ["--speedup", "20", "--duration", "20", "--signing-key", str(key_file)]
    proc = subprocess.Popen(
        cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        signed = [right.recv_match(type="HEARTBEAT", blocking=True, timeout=5) for _ in range(4)]
        assert all(m is not None and m.get_signed() for m in signed)
        right.setup_signing(hashlib.sha256(b"another key").digest(), sign_outgoing=True)
        assert right.recv_match(type="HEARTBEAT", blocking=True, timeout=2) is None
        assert right.mav.signing.badsig_count > 0
        out, err = proc.communicate(timeout=60)
        assert proc.returncode == 0, err
        ready = [ln for ln in out.splitlines() if ln.startswith("SIM READY")]
        assert len(ready) == 2 and all(ln.endswith("signing=on") for ln in ready)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(10)
        right.close()


def test_bad_signing_key_files_are_one_line_exit_2(tmp_path):
    empty = tmp_path / "empty.key"
    empty.write_text("")
    for key in (tmp_path / "none.key", empty):
        for args in (
            ["sim", str(ASSIGN)],
            ["fly", str(ASSIGN)],
            ["connect", "udpin://127.0.0.1:14550", str(ASSIGN)],
        ):
            done = subprocess.run(
                [sys.executable, "-m", "gcs.cli", *args, "--signing-key", str(key)],
                cwd=ROOT,
                capture_output=True,
                text=True,
                timeout=60,
            )
            assert done.returncode == 2, (args, done.stderr)
            assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
            assert str(key) in done.stderr
    good = tmp_path / "good.key"
    good.write_text("correct horse battery staple")
    done = subprocess.run(
        [sys.executable, "-m", "gcs.cli", "connect", "tcpout://127.0.0.1:5760", str(ASSIGN)]
        + ["--signing-key", str(good)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert "signing works on udpin:// and udpout:// links only" in done.stderr
