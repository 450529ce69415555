"""The aircraft's one energy store: the fuel in JSBSim's tanks, which is what actually runs the
engine. What SYS_STATUS / BATTERY_STATUS report and what the low-energy failsafe (sim.failsafes)
watches are read from it, so the telemetry can never claim energy the engine does not have.

How it is reported: as ArduPilot reports a fuel tank through its FuelFlow battery monitor
(BATT_MONITOR = 11, libraries/AP_BattMonitor/AP_BattMonitor_FuelFlow.cpp): a fixed 1.0 V, the
current in "amps" is litres per hour, the consumed "mAh" are millilitres; battery_remaining is the
percentage of usable fuel left. BATTERY_STATUS keeps ArduPilot's MAV_BATTERY_FUNCTION_UNKNOWN and
MAV_BATTERY_TYPE_UNKNOWN (GCS_Common.cpp send_battery_status); PX4 has no fuel monitor, so the
PX4 dialect reports the same fuel-style figures.

The scenario's EnergyRate (VehicleSpec.energy_rate_pct_per_s) stays what the planner assumes; the
sim does not use it. What the gcs sees is the fuel's measured burn, so its ActualEnergyRate is the
JSBSim engine's (the J3Cub burns about 9 lb/h at cruise: 0.0035 %/s of its 75 lb tank)."""

from __future__ import annotations

import jsbsim

LITRES_PER_GALLON = 3.785411784
FULL_PROBE_LBS = 1.0e9  # JSBSim clamps a tank's contents to its capacity: this reads the capacity


class EnergyModel:
    """The usable fuel of every tank of one JSBSim model, as percent of full and as volumes."""

    def __init__(self, fdm: jsbsim.FGFDMExec, energy_pct: float = 100.0) -> None:
        """Set every tank to energy_pct of its usable capacity (0 < energy_pct <= 100)."""
        if not 0.0 < energy_pct <= 100.0:
            raise ValueError(f"energy_pct {energy_pct:g} outside (0, 100]")
        self.fdm = fdm
        self.tanks = _tank_count(fdm)
        self.engines = _engine_count(fdm)
        if self.tanks == 0:
            raise ValueError("the JSBSim model has no fuel tank: no energy to report")
        self._capacity: list[float] = []
        self._unusable: list[float] = []
        for i in range(self.tanks):
            key = f"propulsion/tank[{i}]/"
            density = float(fdm[key + "density-lbs_per_gal"])
            unusable = float(fdm[key + "unusable-volume-gal"]) * density
            fdm[key + "contents-lbs"] = FULL_PROBE_LBS
            capacity = float(fdm[key + "contents-lbs"])
            self._capacity.append(capacity)
            self._unusable.append(min(unusable, capacity))
            usable = capacity - self._unusable[-1]
            fdm[key + "contents-lbs"] = self._unusable[-1] + usable * energy_pct / 100.0
        self.density_lbs_per_gal = float(fdm["propulsion/tank[0]/density-lbs_per_gal"])
        self.initial_lbs = self.fuel_lbs

    # ---- quantities ---------------------------------------------------------------------------
    @property
    def capacity_lbs(self) -> float:
        """Usable fuel of the full tanks, lb."""
        return sum(c - u for c, u in zip(self._capacity, self._unusable, strict=True))

    @property
    def fuel_lbs(self) -> float:
        """Usable fuel left now, lb."""
        total = 0.0
        for i in range(self.tanks):
            contents = float(self.fdm[f"propulsion/tank[{i}]/contents-lbs"])
            total += max(0.0, contents - self._unusable[i])
        return total

    def remaining_pct(self) -> float:
        """Usable fuel left, percent of full (what battery_remaining reports)."""
        cap = self.capacity_lbs
        return max(0.0, min(100.0, 100.0 * self.fuel_lbs / cap)) if cap > 0 else 0.0

    def flow_lbs_per_s(self) -> float:
        """Fuel flow of all engines now, lb/s."""
        return sum(
            float(self.fdm[f"propulsion/engine[{i}]/fuel-flow-rate-pps"])
            for i in range(self.engines)
        )

    def burn_pct_per_s(self) -> float:
        """Percent of full tanks burnt per second at the present fuel flow."""
        cap = self.capacity_lbs
        return 100.0 * self.flow_lbs_per_s() / cap if cap > 0 else 0.0

    def engine_running(self) -> bool:
        """True while any engine runs (JSBSim stops a starved engine by itself)."""
        return any(
            float(self.fdm[f"propulsion/engine[{i}]/set-running"]) > 0.5
            for i in range(self.engines)
        )

    @property
    def fuel_out(self) -> bool:
        """No usable fuel left, or no engine running any more."""
        return self.fuel_lbs <= 0.0 or not self.engine_running()

    def _millilitres(self, lbs: float) -> float:
        return lbs / self.density_lbs_per_gal * LITRES_PER_GALLON * 1000.0

    def capacity_ml(self) -> float:
        """Usable volume of the full tanks, mL (ArduPilot's BATT_CAPACITY for a fuel monitor)."""
        return self._millilitres(self.capacity_lbs)

    def consumed_ml(self) -> float:
        """Fuel burnt since the start, mL (ArduPilot's fuel monitor reports it as mAh)."""
        return self._millilitres(max(0.0, self.initial_lbs - self.fuel_lbs))

    def remaining_ml(self) -> float:
        """Usable fuel left, mL (compared with ArduPilot's BATT_LOW_MAH / BATT_CRT_MAH)."""
        return self._millilitres(self.fuel_lbs)

    # ---- what the battery fields carry ----------------------------------------------------------
    def voltage(self) -> float:
        """The fuel monitor's fixed 1.0 V (AP_BattMonitor_FuelFlow)."""
        return 1.0

    def current(self) -> float:
        """The fuel monitor's "amps": litres per hour."""
        return self._millilitres(self.flow_lbs_per_s()) * 3600.0 / 1000.0


def _tank_count(fdm: jsbsim.FGFDMExec) -> int:
    n = 0
    while _has(fdm, f"propulsion/tank[{n}]/contents-lbs"):
        n += 1
    return n


def _engine_count(fdm: jsbsim.FGFDMExec) -> int:
    n = 0
    while _has(fdm, f"propulsion/engine[{n}]/set-running"):
        n += 1
    return n


def _has(fdm: jsbsim.FGFDMExec, prop: str) -> bool:
    try:
        fdm[prop]
    except KeyError:
        return False
    return True
