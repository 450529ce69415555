"""mavsdk calls with a bound: each awaited for at most its timeout, cancelled and waited for
when the gcs stops waiting, tried again on a transient failure (a lossy link), its refusal turned
into a one-line LinkError. gcs.vehicle_link.VehicleLink makes its calls through this."""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Callable

log = logging.getLogger("gcs.vehicle_link")  # its lines are the vehicle link's, as before

# A lossy link times a transfer or a command out now and then; these are tried again (a refusal
# is not). A good link never gets past the first attempt, so this costs it nothing. A transfer
# that ended in mavsdk's PROTOCOL_ERROR (a late or repeated MISSION_REQUEST/ACK of a slow link
# crossed its retransmission) is started over too, as QGroundControl's "Retry transfer" does.
ATTEMPTS = 8
BUSY_BACKOFF_S = 0.5
# mavsdk's Python calls block a worker thread until mavsdk answers. A call the gcs stops waiting
# for is cancelled and waited for this long, so no second transfer fights it (BUSY) and no plugin
# is destroyed under it (its thread would then wait forever and hang the process at exit).
WIND_DOWN_S = 8.0
TRANSIENT = (
    "TIMEOUT",
    "TRANSFER_CANCELLED",
    "BUSY",
    "no answer within",
    "CONNECTION_ERROR",
    "PROTOCOL_ERROR",
)


class LinkError(RuntimeError):
    """A vehicle did not answer, or refused what the gcs asked of it."""


class LinkInterrupted(LinkError):
    """The vehicle fell silent while a mission went up or was started (it restarted?): what it
    holds now is unknown, so the mission goes up again once it is heard (gcs.station)."""


class MavsdkCalls:
    """The bounded-call machinery of a vehicle's link. The subclass sets ``name`` (for the
    messages), ``retries`` (a count, 0) and ``_in_flight`` (a dict, empty)."""

    name: str
    retries: int
    _in_flight: dict[asyncio.Future, Callable | None]

    async def _call(self, what: str, coro, timeout_s: float, cancel: Callable | None = None):
        """Await a mavsdk call for at most ``timeout_s``; errors become LinkErrors. A call that
        times out is cancelled (``cancel()``, e.g. cancel_mission_upload) and waited for."""
        call = asyncio.ensure_future(coro)
        self._in_flight[call] = cancel
        call.add_done_callback(self._finished)
        try:
            return await asyncio.wait_for(asyncio.shield(call), timeout_s)
        except TimeoutError:
            await self._wind_down(call, cancel)
            raise LinkError(f"{self.name}: {what}: no answer within {timeout_s:g} s") from None
        except LinkError:
            raise
        except Exception as e:  # mavsdk's MissionRawError / ActionError carry the result
            result = getattr(e, "result", None)
            why = getattr(result, "name", None) or str(e)
            raise LinkError(f"{self.name}: {what} refused: {why}") from e

    def _finished(self, call: asyncio.Future) -> None:
        self._in_flight.pop(call, None)
        if not call.cancelled():
            call.exception()  # retrieved here; the caller, if still waiting, sees it too

    async def _wind_down(self, call: asyncio.Future, cancel: Callable | None) -> None:
        if call.done():
            return
        if cancel is not None:
            try:
                await asyncio.wait_for(cancel(), WIND_DOWN_S)
            except Exception as e:  # best effort: the call may end by itself
                log.info("%s: cancelling a mavsdk call: %s", self.name, e)
        await asyncio.wait({call}, timeout=WIND_DOWN_S)

    async def _retry(
        self,
        what: str,
        make,
        timeout_s: float,
        attempts: int = ATTEMPTS,
        cancel: Callable | None = None,
        done: Callable[[], bool] | None = None,
    ):
        """``_call`` again on a transient failure (a timeout or a cancelled transfer), up to
        ``attempts`` times; a refusal is raised at once. ``done()`` true before a retry: the
        earlier attempt did its work (only its answer went missing), so none is sent."""
        for attempt in range(1, attempts + 1):
            if attempt > 1 and done is not None and done():
                return None
            try:
                return await self._call(what, make(), timeout_s, cancel)
            except LinkError as e:
                if attempt == attempts or not any(t in str(e) for t in TRANSIENT):
                    raise
                self.retries += 1
                log.info("%s: %s, attempt %d of %d", self.name, e, attempt + 1, attempts)
                if "BUSY" in str(e):  # mavsdk still winds the timed-out transfer down: let it
                    await asyncio.sleep(BUSY_BACKOFF_S * attempt)
        raise AssertionError("unreachable")
