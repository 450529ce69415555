"""`gcs fly`'s seeded variations (gcs.fly_variations): start jitter within its radius and the same
for the same seed, and the impairment proxy put between the aircraft and the gcs only when the
link is to be impaired."""

from __future__ import annotations

import math
import socket

import pytest

import vehicles
from gcs.cli import make_parser
from gcs.fly_variations import FlightVariation, impaired_link, jittered_starts
from services.geometry.frame import LocalFrame


def _moved_m(before: vehicles.VehicleSpec, after: vehicles.VehicleSpec) -> float:
    frame = LocalFrame(before.initial.lat_deg, before.initial.lon_deg)
    return math.hypot(*frame.to_ne(after.initial.lat_deg, after.initial.lon_deg))


def test_jittered_starts_stay_within_the_radius_and_repeat_with_the_seed():
    specs = [vehicles.default_spec(k) for k in (1, 2, 3)]
    moved = jittered_starts(specs, 200.0, seed=4)
    assert moved == jittered_starts(specs, 200.0, seed=4)
    assert moved != jittered_starts(specs, 200.0, seed=5)
    distances = [_moved_m(a, b) for a, b in zip(specs, moved, strict=True)]
    assert all(0 < d <= 200.0 for d in distances), distances
    assert len(set(distances)) == 3  # each vehicle its own draw
    # a vehicle's draw depends on its own id only: a fleet of one moves it alike
    assert jittered_starts(specs[1:2], 200.0, seed=4) == moved[1:2]
    assert [s.initial.alt_m for s in moved] == [s.initial.alt_m for s in specs]
    assert jittered_starts(specs, 0.0, seed=4) == specs


def _listener() -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    s.settimeout(2.0)
    return s


def test_a_clean_link_has_no_proxy_and_a_lossy_one_drops_datagrams():
    gcs = _listener()
    port = gcs.getsockname()[1]
    with impaired_link(port, FlightVariation(), speedup=10.0, timeout_s=5.0) as sim_port:
        assert sim_port == port
    lossy = FlightVariation(udp_loss=1.0, seed=3)
    with (
        impaired_link(port, lossy, speedup=10.0, timeout_s=5.0) as sim_port,
        socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sim,
    ):
        assert sim_port != port
        for _ in range(20):
            sim.sendto(b"lost", ("127.0.0.1", sim_port))
        gcs.settimeout(0.5)
        with pytest.raises(TimeoutError):
            gcs.recvfrom(100)
    delayed = FlightVariation(udp_delay_ms=100.0, seed=3)
    with (
        impaired_link(port, delayed, speedup=10.0, timeout_s=5.0) as sim_port,
        socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sim,
    ):
        sim.sendto(b"late", ("127.0.0.1", sim_port))
        gcs.settimeout(2.0)
        assert gcs.recvfrom(100)[0] == b"late"
    gcs.close()


def test_fly_takes_the_variation_options():
    argv = "fly x_cfg.xml --udp-loss 0.1 --udp-delay-ms 50 --start-jitter-m 120 --seed 9"
    args = make_parser().parse_args(argv.split())
    got = (args.udp_loss, args.udp_delay_ms, args.start_jitter_m, args.seed)
    assert got == (0.1, 50.0, 120.0, 9)
    for bad in (["--udp-loss", "1.5"], ["--udp-delay-ms", "-1"], ["--start-jitter-m", "x"]):
        with pytest.raises(SystemExit) as exc:
            make_parser().parse_args(["fly", "x_cfg.xml", *bad])
        assert exc.value.code == 2
