"""What a vehicle carries, as the tasks need to know it: cameras, gimbals."""

from __future__ import annotations

from services.messages import cmasi


def gimbal_ids(config: cmasi.EntityConfiguration) -> list[int]:
    """Payload ids of the vehicle's gimbals, in configuration order."""
    return [
        p.PayloadID
        for p in config.PayloadConfigurationList
        if isinstance(p, cmasi.GimbalConfiguration)
    ]


def has_camera(config: cmasi.EntityConfiguration, bands: list, on_gimbal: bool = False) -> bool:
    """A camera of a wanted wavelength band (empty or AllAny = any), optionally on a gimbal."""
    want = set(bands)
    any_band = not want or cmasi.WavelengthBand.AllAny in want
    gimballed: set[int] = set()
    for p in config.PayloadConfigurationList:
        if isinstance(p, cmasi.GimbalConfiguration):
            gimballed.update(p.ContainedPayloadList)
    for p in config.PayloadConfigurationList:
        if not isinstance(p, cmasi.CameraConfiguration):
            continue
        band_ok = any_band or p.SupportedWavelengthBand in want
        band_ok = band_ok or p.SupportedWavelengthBand == cmasi.WavelengthBand.AllAny
        if band_ok and (not on_gimbal or p.PayloadID in gimballed):
            return True
    return False
