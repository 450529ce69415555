"""Benchmark: mission + fence upload time through the seeded UDP impairment proxy at 0, 10, 20,
30 and 50 % loss each way (one simulated aircraft, 9 mission items + 5 fence items); prints the
median and worst wall time of a few uploads per rate and how many failed (no assertions).
Run: tools/run python tools/bench/loss.py [--repeats N]"""

from __future__ import annotations

import argparse
import asyncio
import statistics
import sys
import time
from pathlib import Path

_ROOT = Path(__file__).resolve().parent.parent.parent
sys.path[:0] = [str(_ROOT), str(_ROOT / "tests" / "sitl")]

from gcs_link_support import aircraft, flying, free_port, mission_command  # noqa: E402
from mavsdk import log_subscribe  # noqa: E402
from test_gcs_link_mission import BOX, TASKS, zones  # noqa: E402

from gcs.link import Fleet, LinkError  # noqa: E402
from gcs.network.udp_impairment import Impairment, ImpairmentProxy  # noqa: E402

RATES = (0.0, 0.1, 0.2, 0.3, 0.5)


async def _rate(
    loss: float, repeats: int, seed: int, message_timeout_s: float | None = None
) -> tuple[list[float], int, int]:
    """Upload times (s) of the uploads that completed, failures, and transient retries."""
    p, p2 = free_port(), free_port()
    imp = Impairment(drop=loss)
    times: list[float] = []
    failed = 0
    with ImpairmentProxy(p, p2, down=imp, up=imp, seed=seed, max_seconds=600):
        fleet = Fleet(
            [f"udpin://127.0.0.1:{p2}"], entity_ids=[3], message_timeout_s=message_timeout_s
        )
        async with fleet:
            with flying([aircraft(3)], p, 20.0):
                await fleet.wait_for([3], timeout_s=30)
                for k in range(repeats):
                    cmd = mission_command(3, BOX * 2, TASKS * 2, command_id=100 + k)
                    t0 = time.monotonic()
                    try:
                        await fleet.fly(cmd, zones(), timeout_s=10)
                        times.append(time.monotonic() - t0)
                    except LinkError:
                        failed += 1
                return times, failed, fleet.vehicle(3).retries


def main() -> int:
    """Print one row per loss rate and mavsdk message timeout, and the ratio of the short
    timeout's median upload time to mavsdk's default one's."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument(
        "--message-timeouts",
        default="default,0.2",
        help="mavsdk per-message timeouts to compare, s ('default' = mavsdk's 0.5 s)",
    )
    args = ap.parse_args()
    timeouts = [None if t == "default" else float(t) for t in args.message_timeouts.split(",")]
    log_subscribe(lambda level, msg, f, line: True)
    head = ("msg timeout", "loss each way", "median s", "worst s", "ok", "failed", "retries")
    widths = (11, 13, 9, 8, 3, 6, 7)
    print(" ".join(f"{h:>{w}}" for h, w in zip(head, widths, strict=True)))
    medians: dict[tuple[float | None, float], float] = {}
    for t in timeouts:
        for i, loss in enumerate(RATES):
            times, failed, retries = asyncio.run(_rate(loss, args.repeats, i + 1, t))
            med = f"{statistics.median(times):9.2f}" if times else f"{'-':>9}"
            worst = f"{max(times):8.2f}" if times else f"{'-':>8}"
            name = "default" if t is None else f"{t:g} s"
            print(
                f"{name:>11} {loss * 100:12.0f}% {med} {worst} {len(times):>3} {failed:>6} "
                f"{retries:>7}",
                flush=True,
            )
            if times:
                medians[(t, loss)] = statistics.median(times)
    if len(timeouts) > 1:
        ref, short = timeouts[0], timeouts[-1]
        ratios = [
            f"{loss * 100:.0f}%: {medians[(short, loss)] / medians[(ref, loss)]:.2f}"
            for loss in RATES
            if (short, loss) in medians and (ref, loss) in medians and loss > 0
        ]
        print(f"median upload time, {short} s / {ref or 'default'} timeout: " + ", ".join(ratios))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
