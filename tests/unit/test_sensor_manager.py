"""SensorManagerService: footprint numbers checked by hand."""

import math

import pytest

from services.messages import cmasi, uxtask
from services.sensors import footprint as fp
from services.sensors.sensor_manager import SensorManagerService
from tests.unit.tasks_support import Recorder, air_vehicle, make_bus

# 45° HFOV, 1024 x 768 (aspect 4:3, VFOV 33.75°), 500 m AGL


def test_footprint_at_minus_60_degrees_by_hand():
    f = fp.footprint(500.0, math.radians(-60.0), math.radians(45.0), 1024, 768)
    slant = 500.0 / math.sin(math.radians(60.0))  # 577.35 m
    assert f.slant_range_to_center == pytest.approx(577.350, abs=1e-3)
    assert f.horizontal_to_center == pytest.approx(288.675, abs=1e-3)  # 500 / tan 60°
    assert f.width_center == pytest.approx(2 * slant * math.tan(math.radians(22.5)))  # 478.3 m
    assert f.width_center == pytest.approx(478.30, abs=0.01)
    assert f.aspect_ratio == pytest.approx(4.0 / 3.0)
    # far edge at 60 - 16.875 = 43.125° down, near edge at 76.875° down
    assert f.horizontal_to_leading_edge == pytest.approx(533.84, abs=0.01)
    assert f.horizontal_to_trailing_edge == pytest.approx(116.58, abs=0.01)


def test_footprint_straight_down_by_hand():
    f = fp.footprint(500.0, math.radians(-90.0), math.radians(45.0), 1024, 768)
    assert f.slant_range_to_center == pytest.approx(500.0)
    assert f.horizontal_to_center == pytest.approx(0.0, abs=1e-9)
    assert f.width_center == pytest.approx(414.21, abs=0.01)  # 1000 tan 22.5°
    assert f.horizontal_to_leading_edge == pytest.approx(151.67, abs=0.01)  # 500 / tan 73.125°
    assert f.horizontal_to_trailing_edge == pytest.approx(-151.67, abs=0.01)  # behind the vehicle


def test_gsd_uses_the_smaller_resolution():
    assert fp.gsd(500.0, math.radians(-90.0), math.radians(45.0), 1024, 768) == pytest.approx(
        500.0 * math.sin(math.radians(45.0) / 768)
    )


def request(footprints):
    bus, ctx, _, _ = make_bus()
    rec = Recorder(ctx, uxtask.SensorFootprintResponse, cmasi.ServiceStatus)
    bus.add(rec)
    bus.add(SensorManagerService(ctx))
    bus.publish(air_vehicle(1, alt=500.0))
    bus.publish(air_vehicle(2, payloads=[]))
    bus.publish(uxtask.SensorFootprintRequests(RequestID=5, Footprints=footprints))
    bus.run_until_idle()
    assert bus.faults == []
    (resp,) = rec.of(uxtask.SensorFootprintResponse)
    assert resp.ResponseID == 5
    return resp.Footprints, rec


def test_service_picks_the_zoom_closest_to_the_wanted_gsd():
    el = math.radians(-60.0)
    prints, _ = request(
        [uxtask.FootprintRequest(FootprintRequestID=10, VehicleID=1, ElevationAngles=[el])]
    )
    (f,) = prints
    # "any GSD" (1000 m/px) picks the widest field of view
    assert (f.FootprintResponseID, f.VehicleID, f.CameraID, f.GimbalID) == (10, 1, 1001, 101)
    assert f.HorizontalFOV == 45.0 and f.GimbalElevation == pytest.approx(-60.0)
    assert f.AglAltitude == 500.0 and f.WidthCenter == pytest.approx(478.30, abs=0.01)
    assert f.CameraWavelength == cmasi.WavelengthBand.EO
    fine, _ = request(
        [
            uxtask.FootprintRequest(
                FootprintRequestID=11,
                VehicleID=1,
                ElevationAngles=[el],
                GroundSampleDistances=[0.0],
            ),
            uxtask.FootprintRequest(
                FootprintRequestID=12,
                VehicleID=1,
                ElevationAngles=[el],
                GroundSampleDistances=[0.1],
            ),
        ]
    )
    assert [f.HorizontalFOV for f in fine] == [45.0, 7.6]  # 0.1 m/px: 577 m · sin(7.6°/768)


def test_combinations_and_missing_payloads():
    prints, rec = request(
        [
            uxtask.FootprintRequest(
                FootprintRequestID=1,
                VehicleID=1,
                AglAltitudes=[300.0, 600.0],
                ElevationAngles=[math.radians(-90.0), math.radians(-45.0)],
            ),
            uxtask.FootprintRequest(FootprintRequestID=2, VehicleID=2),  # no camera
            uxtask.FootprintRequest(FootprintRequestID=3, VehicleID=9),  # unknown vehicle
            uxtask.FootprintRequest(
                FootprintRequestID=4, VehicleID=1, EligibleWavelengths=[cmasi.WavelengthBand.LWIR]
            ),
        ]
    )
    assert [(f.FootprintResponseID, f.AglAltitude) for f in prints] == [
        (1, 300.0),
        (1, 300.0),
        (1, 600.0),
        (1, 600.0),
        (2, 500.0),
        (4, 500.0),
    ]
    assert [f.GimbalElevation for f in prints[:2]] == pytest.approx([-90.0, -45.0])
    assert prints[0].WidthCenter == pytest.approx(600 * math.tan(math.radians(22.5)))
    assert prints[4].AchievedGSD == 0.0 and prints[4].WidthCenter == 0.0  # nothing to see with
    assert prints[5].AchievedGSD == 0.0  # no LWIR camera
    assert any("vehicle 9" in s.Info[0].Value for s in rec.of(cmasi.ServiceStatus))


def test_elevation_outside_the_gimbal_is_clamped_and_the_horizon_sees_nothing():
    prints, _ = request(
        [
            uxtask.FootprintRequest(
                FootprintRequestID=1, VehicleID=1, ElevationAngles=[math.radians(-150.0), 0.0]
            )
        ]
    )
    assert prints[0].GimbalElevation == pytest.approx(-130.0)  # gimbal limit
    assert prints[1].AchievedGSD == 0.0  # looking at the horizon
