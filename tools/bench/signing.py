"""MAVLink 2 signing benchmark: what signing costs per packet and in a whole flight.

    tools/run python tools/bench/signing.py [--packets N] [--speedup X] [--no-flight]

Per packet (one run, same messages): pymavlink parsing unsigned packets (the reference) vs
parsing + verifying signed ones with vehicles.signing, and packing unsigned vs packing + signing;
then the gcs's signing bridge (gcs.signing_bridge) verifying vehicle telemetry and re-signing
mavsdk's packets, in packets per second. Then command round trips to the two 05_AssignTasks
aircraft at the speed-up, straight after discovery while they still stream at their own rates
(2,400 messages per wall second each at 150x), unsigned and signed: commands answered of those
sent, one attempt each. Then 05_AssignTasks flown by the two aircraft unsigned and signed at the
same speed-up: wall seconds, sim/wall, telemetry latency and messages read per second per
vehicle, with the ratios.
Nothing here is asserted by tests.
"""

from __future__ import annotations

import argparse
import asyncio
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
os.environ["MAVLINK20"] = "1"

from mavsdk import log_subscribe  # noqa: E402
from pymavlink.dialects.v20 import ardupilotmega as mavlink  # noqa: E402

from gcs.fly_command import free_udp_port  # noqa: E402
from gcs.link import Fleet, LinkError  # noqa: E402
from gcs.scenario_vehicles import sim_specs  # noqa: E402
from gcs.signing_bridge import SigningBridge  # noqa: E402
from services.scenario import load_scenario  # noqa: E402
from sim.runner import SimProcess  # noqa: E402
from tools.bench.fly import ASSIGN, one  # noqa: E402
from vehicles.signing import MessageSigner, key_from_text  # noqa: E402

KEY = key_from_text("benchmark passphrase")


def telemetry(mav: mavlink.MAVLink, n: int) -> list[mavlink.MAVLink_message]:
    """A vehicle's usual mix: position, attitude, HUD, heartbeat."""
    out = []
    for i in range(n):
        kind = i % 4
        if kind == 0:
            out.append(
                mav.global_position_int_encode(i, 453000000, -1210000000, 700000, 50000, 0, 0, 0, 0)
            )
        elif kind == 1:
            out.append(mav.attitude_encode(i, 0.1, 0.02, 1.5, 0.0, 0.0, 0.0))
        elif kind == 2:
            out.append(mav.vfr_hud_encode(22.0, 22.0, 90, 50, 700.0, 0.0))
        else:
            out.append(mav.heartbeat_encode(1, 3, 217, 10, 4, 3))
    return out


def packed(msgs, mav: mavlink.MAVLink, signer: MessageSigner | None) -> tuple[list[bytes], float]:
    t0 = time.perf_counter()
    out = []
    for m in msgs:
        if signer is not None:
            signer.advance(mav)
        out.append(m.pack(mav))
        mav.seq = (mav.seq + 1) % 256
    return out, time.perf_counter() - t0


def parsed(packets: list[bytes], mav: mavlink.MAVLink) -> tuple[int, float]:
    t0 = time.perf_counter()
    good = 0
    for p in packets:
        good += sum(m.get_type() != "BAD_DATA" for m in mav.parse_buffer(p) or [])
    return good, time.perf_counter() - t0


def per_packet(n: int) -> None:
    plain_tx = mavlink.MAVLink(None, 1, 1)
    signed_tx = mavlink.MAVLink(None, 1, 1)
    tx_signer = MessageSigner(KEY)
    tx_signer.install(signed_tx)
    msgs = telemetry(plain_tx, n)
    plain, t_pack = packed(msgs, plain_tx, None)
    signed, t_sign = packed(msgs, signed_tx, tx_signer)
    rx_plain = mavlink.MAVLink(None, 245, 190)
    rx_signed = mavlink.MAVLink(None, 245, 190)
    MessageSigner(KEY).install(rx_signed)
    ok_plain, t_parse = parsed(plain, rx_plain)
    ok_signed, t_verify = parsed(signed, rx_signed)
    assert ok_plain == ok_signed == n, (ok_plain, ok_signed)
    print(f"{n} telemetry packets, microseconds per packet (ratio = signed / unsigned)")
    print(f"  pack:  unsigned {t_pack / n * 1e6:6.1f}   signed {t_sign / n * 1e6:6.1f}   "
          f"ratio {t_sign / t_pack:.2f}")  # fmt: skip
    print(f"  parse: unsigned {t_parse / n * 1e6:6.1f}   verified {t_verify / n * 1e6:6.1f}   "
          f"ratio {t_verify / t_parse:.2f}")  # fmt: skip
    bridge = SigningBridge("udpin://127.0.0.1:1", KEY)
    t0 = time.perf_counter()
    passed = sum(len(bridge._verified(p)) for p in signed)
    t_in = time.perf_counter() - t0
    t0 = time.perf_counter()
    resigned = [bridge._signed(m) for p in plain for m in bridge.plain.parse_buffer(p) or []]
    t_out = time.perf_counter() - t0
    assert passed == n and len(resigned) == n and bridge.stats.rejected == {}
    print(f"  bridge: vehicle → mavsdk {n / t_in:,.0f} packets/s verified; "
          f"mavsdk → vehicle {n / t_out:,.0f} packets/s re-signed")  # fmt: skip


def flights(speedup: float, timeout_s: float) -> None:
    print(f"05_AssignTasks, 2 aircraft, {speedup:g}x: unsigned vs signed")
    rows = {}
    for name, key in (("unsigned", None), ("signed", KEY)):
        ok, wall, sim_s, lat, rate = one(speedup, timeout_s, key)
        mean = statistics.fmean(lat) if lat else float("nan")
        rows[name] = (wall, mean)
        done = "all tasks" if ok else "NOT ALL TASKS"
        print(
            f"  {name:>8}: {done} in {wall:.1f} s wall, sim/wall {sim_s / wall:.1f}, "
            f"latency mean {mean:.0f} scenario ms, {rate:.0f} messages/s per vehicle",
            flush=True,
        )
    (w0, l0), (w1, l1) = rows["unsigned"], rows["signed"]
    print(f"  ratio signed / unsigned: wall {w1 / w0:.3f}, latency {l1 / l0:.2f}")


async def _round_trips(speedup: float, key: bytes | None, per_vehicle: int) -> tuple[int, int]:
    """One session: (commands answered, sent), one attempt each, straight after discovery."""
    port = free_udp_port()
    answered = sent = 0
    with SimProcess(
        sim_specs(load_scenario(ASSIGN)), gcs_port=port, speedup=speedup, signing_key=key
    ):
        fleet = Fleet([f"udpin://127.0.0.1:{port}"], entity_ids=[1, 2], signing_key=key)
        await fleet.start()
        try:
            await fleet.wait_for([1, 2], 20)
            for _ in range(per_vehicle):
                for link in fleet.vehicles.values():
                    sent += 1
                    try:  # GLOBAL_POSITION_INT at its default: changes nothing
                        await link.command_long(511, 33, 250_000, timeout_s=3.0, attempts=1)
                        answered += 1
                    except LinkError:
                        pass
        finally:
            await fleet.close()
    return answered, sent


def commands(speedup: float, sessions: int, per_vehicle: int = 5) -> None:
    log_subscribe(lambda *_: True)
    print(f"command round trips, 2 aircraft at {speedup:g}x, {sessions} sessions")
    for name, key in (("unsigned", None), ("signed", KEY)):
        answered = sent = 0
        for _ in range(sessions):
            a, n = asyncio.run(_round_trips(speedup, key, per_vehicle))
            answered, sent = answered + a, sent + n
        print(f"  {name:>8}: {answered} of {sent} commands answered", flush=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--packets", type=int, default=20000)
    ap.add_argument("--speedup", type=float, default=150.0)
    ap.add_argument("--timeout", type=float, default=400.0, help="wall seconds per flight")
    ap.add_argument("--sessions", type=int, default=6, help="sessions of command round trips")
    ap.add_argument("--no-flight", action="store_true", help="per-packet figures only")
    args = ap.parse_args(argv)
    per_packet(args.packets)
    if not args.no_flight:
        commands(args.speedup, args.sessions)
        flights(args.speedup, args.timeout)
    return 0


if __name__ == "__main__":
    sys.exit(main())
