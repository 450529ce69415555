"""Run simulated aircraft: several in one process, paced at a speed-up factor X (sim time runs at
X times wall time; 0 = unpaced, as fast as the CPU allows), in the calling thread, a background
thread, or a child process (`python -m sim ...`)."""

from __future__ import annotations

import argparse
import math
import os
import select
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import vehicles
from sim.dialects import dialect_for
from sim.vehicle import SimVehicle
from vehicles import VehicleError, VehicleSpec
from vehicles.signing import SigningKeyError, read_key_option
from vehicles.spec import AUTOPILOTS

READY_PREFIX = "SIM READY"


class SimRunner:
    """Owns the vehicles and the loop that steps them in lock-step and services their links."""

    def __init__(
        self,
        aircraft: Sequence[VehicleSpec],
        gcs_host: str = "127.0.0.1",
        gcs_port: int = 14550,
        speedup: float = 1.0,
        signing_key: bytes | None = None,
        ardupilot_home_at_zero: bool | None = None,
    ) -> None:
        """``signing_key``: sign every message and accept only messages signed with it.
        Each aircraft keeps its spec's autopilot conventions (spec.autopilot, sim.dialects);
        ``ardupilot_home_at_zero``: None = sim.dialects.ARDUPILOT_HOME_AT_ZERO."""
        if not aircraft:
            raise ValueError("no aircraft to simulate")
        if not (speedup >= 0 and math.isfinite(speedup)):
            raise ValueError(f"speed-up must be a number >= 0 (0 = unpaced), not {speedup}")
        sysids: dict[int, int] = {}
        for spec in aircraft:
            sid = spec.mavlink_sysid
            if sid in sysids:
                raise ValueError(
                    f"vehicles {sysids[sid]} and {spec.id} would share MAVLink sysid {sid}"
                )
            sysids[sid] = spec.id
        self.speedup = speedup
        self.vehicles: list[SimVehicle] = []
        try:
            for spec in aircraft:
                dialect = dialect_for(spec.autopilot, ardupilot_home_at_zero)
                self.vehicles.append(
                    SimVehicle(
                        spec, gcs_port, gcs_host, speedup, signing_key=signing_key, dialect=dialect
                    )
                )
        except BaseException:
            self.close()
            raise
        self.dt = self.vehicles[0].dt
        self.sim_time = 0.0
        self.wall_time = 0.0  # wall seconds spent in run_until
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._lock = threading.Lock()

    @property
    def ports(self) -> dict[int, int]:
        """MAVLink sysid -> the vehicle's local UDP port."""
        return {v.sysid: v.port for v in self.vehicles}

    def vehicle(self, sysid: int) -> SimVehicle:
        """The vehicle with this MAVLink sysid."""
        for v in self.vehicles:
            if v.sysid == sysid:
                return v
        raise KeyError(sysid)

    def run_until(self, stop: threading.Event | None = None, duration: float | None = None) -> None:
        """Run in this thread until stop is set or duration sim seconds have passed."""
        stop = stop or self._stop
        with self._lock:
            self._loop(stop, duration)

    def _loop(self, stop: threading.Event, duration: float | None) -> None:
        vs = self.vehicles
        end = math.inf if duration is None else self.sim_time + duration
        fds = {v.link.fileno(): v for v in vs}
        wall0 = time.monotonic()
        sim0 = self.sim_time
        start = wall0
        while not stop.is_set() and self.sim_time < end - 1e-9:
            for v in vs:
                v.step()
            self.sim_time += self.dt
            now = time.monotonic()
            for v in vs:
                v.service(now)
            if self.speedup > 0:
                target = wall0 + (self.sim_time - sim0) / self.speedup
                while True:
                    delay = target - time.monotonic()
                    if delay <= 0:
                        break
                    ready, _, _ = select.select(list(fds), [], [], delay)
                    for fd in ready:
                        fds[fd].service()
                if delay < -0.5:
                    wall0, sim0 = time.monotonic(), self.sim_time  # fell behind: no catch-up burst
        self.wall_time += time.monotonic() - start

    def start(self) -> None:
        """Run in a background thread until stop()."""
        if self._thread is not None:
            raise RuntimeError("runner already started")
        self._stop.clear()
        self._thread = threading.Thread(target=self.run_until, name="sim-runner", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        """Stop the background thread (if any) and close every socket."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=10.0)
            self._thread = None
        self.close()

    def close(self) -> None:
        """Close every vehicle's socket."""
        for v in self.vehicles:
            v.close()

    def __enter__(self) -> SimRunner:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2, no usage dump
        sys.stderr.write(f"sim: error: {message}\n")
        raise SystemExit(2)


def build_parser(prog: str = "sim") -> argparse.ArgumentParser:
    """The command-line options of `python -m sim` (and `gcs sim --vehicle ...`)."""
    p = _Parser(prog=prog, description="Simulated MAVLink fixed-wing aircraft (JSBSim).")
    p.add_argument(
        "--vehicle",
        nargs="+",
        action="extend",
        metavar="FILE",
        required=True,
        help="vehicle definition TOML file(s), one aircraft each",
    )
    p.add_argument(
        "--port",
        type=int,
        default=14550,
        help="ground station UDP port on 127.0.0.1 (default 14550)",
    )
    p.add_argument(
        "--speedup",
        type=float,
        default=1.0,
        help="sim seconds per wall second; 0 = unpaced (default 1)",
    )
    p.add_argument(
        "--duration",
        type=float,
        default=None,
        help="stop after this many sim seconds (default: until Ctrl-C)",
    )
    p.add_argument(
        "--autopilot",
        choices=AUTOPILOTS,
        default=None,
        help="behave as this autopilot (MAVLink conventions); default: each vehicle file's own",
    )
    p.add_argument(
        "--signing-key",
        metavar="FILE",
        default=None,
        help="MAVLink 2 signing: sign everything and accept only messages signed with this key "
        "(file: 64 hex digits, or a passphrase as in MAVProxy's `signing setup`)",
    )
    return p


def main(argv: list[str] | None = None) -> int:
    """`python -m sim --vehicle FILE... [--port P] [--speedup X] [--duration S]
    [--autopilot ardupilot|px4] [--signing-key FILE]`."""
    args = build_parser().parse_args(argv)
    try:
        specs = [vehicles.load(f) for f in args.vehicle]
        if args.autopilot is not None:
            specs = [replace(s, autopilot=args.autopilot) for s in specs]
        key = read_key_option(args.signing_key)
    except (VehicleError, SigningKeyError) as exc:
        return _fail(str(exc))
    return serve(specs, args.port, args.speedup, args.duration, signing_key=key)


def serve(
    specs: Sequence[VehicleSpec],
    port: int = 14550,
    speedup: float = 1.0,
    duration: float | None = None,
    prog: str = "sim",
    signing_key: bytes | None = None,
) -> int:
    """Fly ``specs`` in this process until Ctrl-C, SIGTERM or ``duration`` sim-s; exit status."""
    if not 1 <= port <= 65535:
        return _fail(f"--port {port} is not a UDP port", prog)
    if not (speedup >= 0 and math.isfinite(speedup)):
        return _fail(f"--speedup {speedup} must be >= 0 (0 = unpaced)", prog)
    if duration is not None and not duration > 0:
        return _fail(f"--duration {duration} must be > 0", prog)
    try:
        runner = SimRunner(specs, gcs_port=port, speedup=speedup, signing_key=signing_key)
    except (VehicleError, ValueError, OSError) as exc:
        return _fail(str(exc), prog)
    stop = threading.Event()
    previous = signal.signal(signal.SIGTERM, lambda *_: stop.set())
    try:
        for v in runner.vehicles:
            signed = " signing=on" if signing_key is not None else ""
            print(
                f"{READY_PREFIX} id={v.spec.id} sysid={v.sysid} port={v.port} "
                f"gcs=127.0.0.1:{port}{signed}",
                flush=True,
            )
        runner.run_until(stop, duration)
    except KeyboardInterrupt:
        pass
    finally:
        signal.signal(signal.SIGTERM, previous)
        runner.close()
    return 0


def _fail(message: str, prog: str = "sim") -> int:
    sys.stderr.write(f"{prog}: error: {message}\n")
    return 2


class SimProcess:
    """Aircraft running in a child `python -m sim` process, so a test can kill and restart them."""

    def __init__(
        self,
        aircraft: Sequence[VehicleSpec],
        gcs_port: int = 14550,
        speedup: float = 1.0,
        duration: float | None = None,
        ready_timeout: float = 30.0,
        signing_key: bytes | None = None,
    ) -> None:
        self._dir = tempfile.TemporaryDirectory(prefix="sim-")
        files = []
        for i, spec in enumerate(aircraft):
            path = Path(self._dir.name) / f"vehicle{i}.toml"
            path.write_text(vehicles.to_toml(spec))
            files.append(str(path))
        cmd = [
            sys.executable,
            "-m",
            "sim",
            "--vehicle",
            *files,
            "--port",
            str(gcs_port),
            "--speedup",
            repr(float(speedup)),
        ]
        if duration is not None:
            cmd += ["--duration", repr(float(duration))]
        if signing_key is not None:
            key_path = Path(self._dir.name) / "signing.key"
            key_path.write_text(signing_key.hex())
            key_path.chmod(0o600)
            cmd += ["--signing-key", str(key_path)]
        root = str(Path(__file__).resolve().parent.parent)
        # unbuffered bytes: select() must see every READY line, none may hide in a buffer
        # stderr goes to a file: a pipe nobody drains would stall a long-running child
        self._err_path = Path(self._dir.name) / "stderr.txt"
        with open(self._err_path, "wb") as err_file:
            self.popen = subprocess.Popen(
                cmd, cwd=root, stdout=subprocess.PIPE, stderr=err_file, bufsize=0
            )
        self.pid = self.popen.pid
        self.ports: dict[int, int] = {}
        deadline = time.monotonic() + ready_timeout
        pending = b""
        while len(self.ports) < len(aircraft):
            if time.monotonic() > deadline or self.popen.poll() is not None:
                err = self._stderr()
                self.stop()
                raise RuntimeError(f"sim process did not start: {err or 'timeout'}")
            ready, _, _ = select.select([self.popen.stdout], [], [], 0.2)
            if ready:
                pending += os.read(self.popen.stdout.fileno(), 65536)
                *lines, pending = pending.split(b"\n")
                for raw in lines:
                    line = raw.decode(errors="replace")
                    if line.startswith(READY_PREFIX):
                        fields = dict(kv.split("=", 1) for kv in line.split()[2:])
                        self.ports[int(fields["sysid"])] = int(fields["port"])

    def _stderr(self) -> str:
        if self.popen.poll() is None:
            return ""
        try:
            return self._err_path.read_text(errors="replace").strip()
        except OSError:
            return ""

    def stop(self, timeout: float = 5.0) -> int | None:
        """Terminate the child (SIGTERM, then SIGKILL after timeout); returns its exit code."""
        if self.popen.poll() is None:
            self.popen.terminate()
            try:
                self.popen.wait(timeout)
            except subprocess.TimeoutExpired:
                self.popen.kill()
                self.popen.wait(timeout)
        for stream in (self.popen.stdout, self.popen.stderr):
            if stream is not None:
                stream.close()
        self._dir.cleanup()
        return self.popen.returncode

    def kill(self) -> None:
        """SIGKILL the child at once (a vehicle that vanishes without a word)."""
        if self.popen.poll() is None:
            self.popen.kill()
            self.popen.wait(5.0)

    def __enter__(self) -> SimProcess:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()
