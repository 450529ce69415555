"""SensorManagerService (§2.5): sensor footprints for the tasks that plan camera coverage.

For each requested (wavelength, GSD, altitude, elevation) it picks the camera, zoom and gimbal
elevation whose ground sample distance is closest to the one wanted, and reports what it sees.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from services.messages import cmasi, uxtask
from services.sensors import footprint as fp
from services.service import Service, register

STEP_DEG = 5.0
AllAny = cmasi.WavelengthBand.AllAny


@dataclass
class _Candidate:
    gsd: float
    camera: cmasi.CameraConfiguration
    gimbal: cmasi.GimbalConfiguration
    hfov_deg: float
    elevation_deg: float


def _steps(lo: float, hi: float) -> list[float]:
    out, k = [], 0
    while lo + k * STEP_DEG <= hi + 1e-9:
        out.append(lo + k * STEP_DEG)
        k += 1
    return out


def elevations(gimbal: cmasi.GimbalConfiguration, requested_rad: float | None) -> list[float]:
    """Gimbal elevations (deg) to try: a requested look-down angle clamped to the gimbal, or,
    when none is requested (or a positive one), the gimbal's downward range in 5° steps."""
    lo, hi = -179.0, -1.0
    if gimbal.IsElevationClamped:
        lo, hi = max(gimbal.MinElevation, -179.0), min(gimbal.MaxElevation, -1.0)
    if lo > hi:
        return []
    if requested_rad is not None and requested_rad < 0.001:
        want = math.degrees(requested_rad)
        return [min(max(want, lo), hi)] if want < 0.0 else []
    return _steps(lo, hi)


def fields_of_view(camera: cmasi.CameraConfiguration) -> list[float]:
    if (
        camera.FieldOfViewMode == cmasi.FOVOperationMode.Discrete
        and camera.DiscreteHorizontalFieldOfViewList
    ):
        return list(camera.DiscreteHorizontalFieldOfViewList)
    return _steps(camera.MinHorizontalFieldOfView, camera.MaxHorizontalFieldOfView)


def best(
    config: cmasi.EntityConfiguration,
    band: cmasi.WavelengthBand,
    want_gsd: float,
    altitude: float,
    elevation_rad: float | None,
) -> _Candidate | None:
    """The camera/zoom/elevation whose centre GSD is closest to ``want_gsd`` (first on ties)."""
    if altitude < fp.MIN_ALTITUDE_M:
        return None
    payloads = {p.PayloadID: p for p in config.PayloadConfigurationList}
    found: _Candidate | None = None
    for gimbal in config.PayloadConfigurationList:
        if not isinstance(gimbal, cmasi.GimbalConfiguration):
            continue
        for cam_id in gimbal.ContainedPayloadList:
            camera = payloads.get(cam_id)
            if not isinstance(camera, cmasi.CameraConfiguration):
                continue
            if band != AllAny and camera.SupportedWavelengthBand not in (band, AllAny):
                continue
            h, v = camera.VideoStreamHorizontalResolution, camera.VideoStreamVerticalResolution
            for el in elevations(gimbal, elevation_rad):
                for hfov in fields_of_view(camera):
                    g = fp.gsd(altitude, math.radians(el), math.radians(hfov), h, v)
                    if found is None or abs(g - want_gsd) < abs(found.gsd - want_gsd):
                        found = _Candidate(g, camera, gimbal, hfov, el)
    return found


def sensor_footprint(
    request: uxtask.FootprintRequest,
    config: cmasi.EntityConfiguration,
    band: cmasi.WavelengthBand,
    want_gsd: float,
    altitude: float,
    elevation_rad: float | None,
) -> uxtask.SensorFootprint:
    """One SensorFootprint; AchievedGSD 0 and no geometry when nothing can see the ground."""
    out = uxtask.SensorFootprint(
        FootprintResponseID=request.FootprintRequestID,
        VehicleID=request.VehicleID,
        AglAltitude=altitude,
        CameraWavelength=band,
    )
    c = best(config, band, want_gsd, altitude, elevation_rad)
    if c is None:
        return out
    h, v = c.camera.VideoStreamHorizontalResolution, c.camera.VideoStreamVerticalResolution
    shape = fp.footprint(altitude, math.radians(c.elevation_deg), math.radians(c.hfov_deg), h, v)
    out.CameraID = c.camera.PayloadID
    out.GimbalID = c.gimbal.PayloadID
    out.HorizontalFOV = c.hfov_deg
    out.GimbalElevation = c.elevation_deg
    out.AspectRatio = shape.aspect_ratio
    out.AchievedGSD = c.gsd
    out.CameraWavelength = c.camera.SupportedWavelengthBand
    out.HorizontalToLeadingEdge = shape.horizontal_to_leading_edge
    out.HorizontalToTrailingEdge = shape.horizontal_to_trailing_edge
    out.HorizontalToCenter = shape.horizontal_to_center
    out.WidthCenter = shape.width_center
    out.SlantRangeToCenter = shape.slant_range_to_center
    return out


@register
class SensorManagerService(Service):
    """SensorFootprintRequests → SensorFootprintResponse (broadcast, ResponseID = RequestID)."""

    TYPE_NAME = "SensorManagerService"

    def __init__(self, context=None, name: str | None = None):
        super().__init__(context, name)
        self.configs: dict[int, cmasi.EntityConfiguration] = {}

    def start(self) -> None:
        self.on(cmasi.EntityConfiguration, lambda m: self.configs.__setitem__(m.ID, m))
        self.on(uxtask.SensorFootprintRequests, self._on_requests)

    def _on_requests(self, msg: uxtask.SensorFootprintRequests) -> None:
        found: list[uxtask.SensorFootprint] = []
        for req in msg.Footprints:
            config = self.configs.get(req.VehicleID)
            if config is None:
                self.status(
                    cmasi.ServiceStatusType.Warning,
                    "SensorManager",
                    f"footprint {req.FootprintRequestID}: vehicle {req.VehicleID} "
                    "has no configuration",
                )
                continue
            alts = [a for a in req.AglAltitudes if a >= 0.001] or [config.NominalAltitude]
            els: list[float | None] = list(req.ElevationAngles) or [None]
            for band in req.EligibleWavelengths or [AllAny]:
                for want in [g if g >= 0.01 else fp.ANY_GSD for g in req.GroundSampleDistances] or [
                    fp.ANY_GSD
                ]:
                    for alt in alts:
                        for el in els:
                            found.append(sensor_footprint(req, config, band, want, alt, el))
        self.publish(uxtask.SensorFootprintResponse(ResponseID=msg.RequestID, Footprints=found))
