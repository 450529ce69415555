"""Scenario time held to the vehicles' own clocks. The station's clock runs on the wall clock
times the speed-up, and a sample newer than it moves it forward; but sims that cannot keep the
speed-up (ten JSBSim aircraft on a loaded machine managed 8-17x of a requested 20x) fall behind
it, and then every scenario-time judgement (a standing task's dwell, a leg taking too long, the
telemetry latency) runs ahead of what the aircraft have flown. So the station may lead the
newest vehicle sample by at most LEAD_WALL_S of wall time; with no sample for STALE_WALL_S
(every link lost) the wall clock leads alone, so the services' timers still run."""

from __future__ import annotations

import time

LEAD_WALL_S = 0.5  # telemetry arrives every few wall milliseconds at any speed-up (stream_pacing)
STALE_WALL_S = 3.0


class VehiclePace:
    """The newest vehicle time heard, and how far the station's scenario time may run past it."""

    def __init__(self, speedup: float) -> None:
        self.lead_ms = int(LEAD_WALL_S * 1000.0 * speedup)
        self.newest_ms: int | None = None
        self._heard_at = 0.0

    def see(self, vehicle_ms: int) -> None:
        """A vehicle sample's time (AirVehicleState.Time, the vehicle's clock)."""
        if self.newest_ms is None or vehicle_ms > self.newest_ms:
            self.newest_ms = vehicle_ms
        self._heard_at = time.monotonic()

    def limit(self, wall_ms: int) -> int:
        """The scenario time the station may advance to now, ``wall_ms`` being the wall clock's."""
        if self.newest_ms is None or time.monotonic() - self._heard_at > STALE_WALL_S:
            return wall_ms
        return min(wall_ms, self.newest_ms + self.lead_ms)
