"""The runner: CLI errors (exit 2, one line), a bounded run, several aircraft sharing one GCS
port, speed-up pacing, and aircraft in a child process that can be killed and restarted."""

from __future__ import annotations

import subprocess
import sys
import time
from dataclasses import replace

import pytest
from test_sim_client import Gcs, free_port

import vehicles
from sim.runner import READY_PREFIX, SimProcess, SimRunner, main
from tests.conftest import ROOT

DEFAULT_TOML = str(ROOT / "vehicles/default.toml")


@pytest.mark.parametrize(
    ("argv", "text"),
    [
        (["--vehicle", "/nonexistent.toml"], "no such file"),
        (["--vehicle", DEFAULT_TOML, "--speedup", "-3"], "--speedup"),
        (["--vehicle", DEFAULT_TOML, "--port", "70000"], "--port"),
        (["--speedup", "2"], "required"),
        (["--vehicle", DEFAULT_TOML, "--duration", "abc"], "invalid float"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, argv, text):
    with pytest.raises(SystemExit) as ex:
        raise SystemExit(main(argv))
    assert ex.value.code == 2
    err = capsys.readouterr().err
    assert text in err and err.count("\n") == 1 and "Traceback" not in err


@pytest.mark.timeout(60)
def test_cli_runs_for_a_duration_and_exits_0(tmp_path):
    spec = vehicles.default_spec(8)
    path = tmp_path / "v.toml"
    path.write_text(vehicles.to_toml(spec))
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "sim",
            "--vehicle",
            str(path),
            "--port",
            str(free_port()),
            "--speedup",
            "0",
            "--duration",
            "30",
        ],
        capture_output=True,
        text=True,
        timeout=50,
    )
    assert out.returncode == 0, out.stderr
    assert f"{READY_PREFIX} id=8 sysid=8" in out.stdout and out.stderr == ""


def test_duplicate_sysids_are_refused():
    with pytest.raises(ValueError, match="share MAVLink sysid 1"):
        SimRunner([vehicles.default_spec(1), vehicles.default_spec(251)], gcs_port=free_port())


@pytest.mark.timeout(60)
def test_two_aircraft_share_the_gcs_port_with_own_sysids_and_ports():
    gcs = Gcs()
    a = vehicles.default_spec(21)
    b = replace(
        vehicles.default_spec(22), initial=replace(a.initial, lat_deg=a.initial.lat_deg + 0.05)
    )
    runner = SimRunner([a, b], gcs_port=gcs.port, speedup=20.0)
    runner.start()
    try:
        seen: dict[int, int] = {}
        end = time.monotonic() + 10
        while len(seen) < 2 and time.monotonic() < end:
            gcs.sock.settimeout(0.5)
            try:
                data, addr = gcs.sock.recvfrom(65535)
            except TimeoutError:
                continue
            for m in gcs.mav.parse_buffer(data) or []:
                if m.get_type() == "HEARTBEAT":
                    seen[m.get_srcSystem()] = addr[1]
        assert seen == runner.ports and set(seen) == {21, 22}
        assert len(set(seen.values())) == 2
    finally:
        runner.stop()
        gcs.close()


@pytest.mark.timeout(60)
def test_speedup_paces_sim_time():
    runner = SimRunner([vehicles.default_spec(30)], gcs_port=free_port(), speedup=20.0)
    try:
        t0 = time.monotonic()
        runner.run_until(duration=20.0)
        wall = time.monotonic() - t0
    finally:
        runner.close()
    assert runner.sim_time == pytest.approx(20.0, abs=0.05)
    assert 0.8 < wall < 3.0  # 20 sim-s at 20x: about one wall second


@pytest.mark.timeout(90)
def test_child_process_can_be_killed_and_restarted():
    gcs = Gcs()
    spec = vehicles.default_spec(41)
    try:
        first = SimProcess([spec], gcs_port=gcs.port, speedup=10.0)
        gcs.connect()
        first.kill()
        assert first.popen.returncode is not None
        first.stop()
        gcs.vehicle = None
        while gcs.recv(0.3):
            gcs.vehicle = None  # drain what the dead process left behind
        with SimProcess([spec], gcs_port=gcs.port, speedup=10.0) as second:
            gcs.connect()
            assert gcs.target == 41 and gcs.vehicle[1] == second.ports[41]
        assert second.popen.returncode == 0 or second.popen.returncode == -15
    finally:
        gcs.close()
