"""Flight health: per vehicle, what the gcs sees of a flight going wrong (no progress, off its plan,
a mode it did not ask for, energy short, a ground impact), each reported once when it starts and
once when it clears.

The checks are pure and clock-injected (gcs.flight_health.checks, fed gcs.flight_health.sample's
Sample, scenario time in ms); gcs.flight_health.fleet joins them to the station: samples from the
telemetry, findings as events and ServiceStatus messages, crashed vehicles and their lost tasks.
"""

from gcs.flight_health.fleet import FleetHealth
from gcs.flight_health.limits import HealthLimits
from gcs.flight_health.monitor import Finding, VehicleHealth
from gcs.flight_health.sample import Leg, Plan, Sample

__all__ = ["FleetHealth", "Finding", "HealthLimits", "Leg", "Plan", "Sample", "VehicleHealth"]
