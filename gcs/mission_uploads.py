"""MissionCommands on their way to the vehicles: one upload at a time per vehicle, the latest
command for a vehicle winning over one still waiting, the operating region's zones going up as
the fence whenever they changed, and a mission uploaded again when the vehicle lost it (it
restarted mid-mission, or fell silent while the mission went up). gcs.station holds one."""

from __future__ import annotations

import asyncio

from gcs.flight_record import VehicleRecord, report_differences
from gcs.link import LinkError, LinkInterrupted
from gcs.mission_items import fence_items
from gcs.vehicle_restart import RestartTracker
from services.messages import cmasi


class MissionUploads:
    """The station's uploads. ``station`` gives the fleet, the world, the FlightEnd (take-offs
    and the end of each vehicle's flight), the flight-health monitor and the flight record."""

    def __init__(self, station) -> None:
        self._station = station
        self.region_of: dict[int, int] = {}  # the operating region of each vehicle's plan
        self.pending: dict[int, cmasi.MissionCommand] = {}
        self.uploading: dict[int, asyncio.Task] = {}
        self.flying: dict[int, cmasi.MissionCommand] = {}  # the command each vehicle flies
        self._fenced: dict[int, int] = {}  # the region whose zones each vehicle holds
        self.restarts = RestartTracker()  # a vehicle restarted mid-flight (gcs.vehicle_restart)

    def queue(self, cmd: cmasi.MissionCommand) -> None:
        """Upload ``cmd`` once the vehicle's upload in progress (if any) is done."""
        if self._station.ends.holds(cmd.VehicleID):
            return  # its end of flight has begun (gcs.flight_end)
        self.pending[cmd.VehicleID] = cmd  # the latest command for a vehicle wins
        task = self.uploading.get(cmd.VehicleID)
        if task is None or task.done():
            self.uploading[cmd.VehicleID] = asyncio.get_running_loop().create_task(
                self._upload(cmd.VehicleID)
            )

    def busy(self, vid: int) -> bool:
        """Whether a command for ``vid`` waits or goes up now."""
        task = self.uploading.get(vid)
        return vid in self.pending or (task is not None and not task.done())

    async def close(self) -> None:
        """Stop every upload (the flight is over)."""
        for task in self.uploading.values():
            task.cancel()
        await asyncio.gather(*self.uploading.values(), return_exceptions=True)

    async def _upload(self, vid: int) -> None:
        st = self._station
        while vid in self.pending:
            cmd = self.pending.pop(vid)
            region = self.region_of.get(vid, 0)
            fence = None
            if self._fenced.get(vid) != region:
                keep_in, keep_out = st.world.zones_for(region, vid)
                fence = fence_items(keep_in, keep_out, st.scenario.context.frame)
            try:
                report = await st.ends.fly(st.fleet, cmd, fence or None)
            except LinkInterrupted as exc:
                await self._upload_again(vid, cmd, exc)
                continue
            except (LinkError, ValueError) as exc:
                st.errors.append(str(exc))
                st._event(f"upload to vehicle {vid} failed: {exc}", "ERROR", vid)
                continue
            self._fenced[vid] = region
            self.flying[vid] = cmd
            st.health.set_plan(vid, cmd)  # gcs.flight_health judges its legs from here
            st.vehicles.setdefault(vid, VehicleRecord(vid)).uploads.append(report)
            self._report(vid, cmd, report)

    def _report(self, vid: int, cmd: cmasi.MissionCommand, report) -> None:
        event = self._station._event
        what = "replaced" if report.replaced else "uploaded"
        event(
            f"mission {cmd.CommandID} {what} on vehicle {vid}: {report.items} items"
            + (f" + {report.fence_items} fence items" if report.fence_items else "")
            + f" in {report.seconds * 1000:.0f} ms",
            vehicle=vid,
        )
        report_differences(report, event)  # --verify-upload (gcs.flight_record)
        if report.held:
            event(
                f"vehicle {vid} is in {report.held}, its autopilot's own decision (a "
                f"failsafe?): mission {cmd.CommandID} uploaded but not started",
                "WARNING",
                vid,
            )

    async def _upload_again(self, vid: int, cmd: cmasi.MissionCommand, exc: Exception) -> None:
        """The vehicle fell silent while ``cmd`` went up (it restarted?): once it is heard
        again, upload it again, from the waypoint it was flying to if it had begun it."""
        link = self._station._link_of(vid)
        self._fenced.pop(vid, None)  # a restarted vehicle lost its fence too
        self._station._event(f"{exc}; uploading it again once the vehicle is heard", "WARNING", vid)
        if vid not in self.pending:  # a newer command for it wins
            begun = link is not None and link.assembler.mission_confirmed
            self.pending[vid] = self.restarts.rest(vid, cmd) if begun else cmd
        while link is not None and link.lost:
            await asyncio.sleep(0.05)

    def resume_if_lost(self, state: cmasi.AirVehicleState) -> None:
        """A vehicle that reports no mission (or another one) after flying ours lost it, e.g. it
        restarted: upload its MissionCommand again from the last waypoint it was flying to,
        with the fence, and start it (gcs.vehicle_restart)."""
        vid = state.ID
        link = self._station._link_of(vid)
        rest = self.restarts.resumption(state, link, self.flying.get(vid), self.busy(vid))
        if rest is None:
            return
        self._fenced.pop(vid, None)  # the fence went with the mission
        self._station._event(
            f"vehicle {vid} reports no mission (restarted?): resuming mission "
            f"{rest.CommandID} from waypoint {rest.FirstWaypoint}",
            "WARNING",
            vid,
        )
        self.queue(rest)
