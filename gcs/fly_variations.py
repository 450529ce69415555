"""What `gcs fly` can vary about a flight so that a regression campaign (gcs.campaign) flies one
scenario under many conditions: a lossy, delayed link between the simulated aircraft and the gcs
(the seeded impairment proxy of gcs.network.udp_impairment) and start positions moved at random.
Both are seeded: one seed flies the same variation again."""

from __future__ import annotations

import math
import random
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace

from services.geometry.frame import LocalFrame
from vehicles.spec import VehicleSpec

PROXY_SLACK_S = 60.0  # the proxy outlives the flight's timeout by this much (its own bound)


@dataclass(frozen=True)
class FlightVariation:
    """``udp_loss``: share of datagrams dropped each way (0..1); ``udp_delay_ms``: one-way delay
    in scenario milliseconds (divided by the speed-up on the wall clock, so the aircraft see the
    same delay at any speed-up); ``start_jitter_m``: each aircraft starts up to this far from its
    scenario position; ``seed``: the draws of both."""

    udp_loss: float = 0.0
    udp_delay_ms: float = 0.0
    start_jitter_m: float = 0.0
    seed: int = 0

    @property
    def impaired(self) -> bool:
        return self.udp_loss > 0 or self.udp_delay_ms > 0


def jittered_starts(specs: list[VehicleSpec], metres: float, seed: int) -> list[VehicleSpec]:
    """Each spec's start moved by an offset drawn uniformly in a disc of radius ``metres``; the
    draw depends only on (seed, vehicle id), so adding a vehicle moves no other."""
    if metres <= 0:
        return list(specs)
    out = []
    for spec in specs:
        rng = random.Random(f"start-jitter:{seed}:{spec.id}")
        r = metres * math.sqrt(rng.random())
        bearing = rng.uniform(0.0, 2.0 * math.pi)
        i = spec.initial
        frame = LocalFrame(i.lat_deg, i.lon_deg)
        lat, lon = frame.to_latlon(r * math.cos(bearing), r * math.sin(bearing))
        out.append(replace(spec, initial=replace(i, lat_deg=lat, lon_deg=lon)))
    return out


@contextmanager
def impaired_link(
    gcs_port: int, variation: FlightVariation, speedup: float, timeout_s: float
) -> Iterator[int]:
    """The port the aircraft must send to: ``gcs_port`` itself on a clean link, else a proxy's
    that drops and delays datagrams both ways (seeded) on their way to ``gcs_port``."""
    if not variation.impaired:
        yield gcs_port
        return
    from gcs.fly_command import free_udp_port
    from gcs.network.udp_impairment import Impairment, ImpairmentProxy

    way = Impairment(drop=variation.udp_loss, delay_s=variation.udp_delay_ms / 1000.0 / speedup)
    front = free_udp_port()
    with ImpairmentProxy(
        front,
        gcs_port,
        down=way,
        up=way,
        seed=variation.seed,
        max_packets=10**12,
        max_seconds=timeout_s + PROXY_SLACK_S,
    ):
        yield front
