"""Pieces the scenario generators share: a camera-carrying aircraft, and an OpenUxAS scenario
(cfg + MessagesToSend) with its send times and file names."""

from __future__ import annotations

from dataclasses import dataclass, field

from services.messages import LmcpObject, cmasi, impact, uxtask, write_xml

PIPELINE = (
    '<Service Type="TaskManagerService"/>',
    '<Service Type="AutomationRequestValidatorService" MaxResponseTime_ms="60000"/>',
    '<Service Type="SensorManagerService"/>',
    '<Service Type="RouteAggregatorService"/>',
    '<Service Type="RoutePlannerVisibilityService" MinimumWaypointSeparation_m="50.0"/>',
    '<Service Type="AssignmentTreeBranchBoundService" CostFunction="MINMAX"/>',
    '<Service Type="PlanBuilderService" AssignmentStartPointLead_m="50.0"/>',
)


def air_vehicle(
    vid: int,
    location: cmasi.Location3D,
    heading: float,
    *,
    speed: float,
    max_speed: float,
    label: str = "",
) -> tuple[cmasi.AirVehicleConfiguration, cmasi.AirVehicleState]:
    """An AirVehicleConfiguration (gimballed EO camera, 20° bank) flying at the location's
    altitude, and its AirVehicleState there."""
    camera = cmasi.CameraConfiguration(
        PayloadID=vid * 10 + 1,
        SupportedWavelengthBand=cmasi.WavelengthBand.EO,
        FieldOfViewMode=cmasi.FOVOperationMode.Discrete,
        MinHorizontalFieldOfView=10.0,
        MaxHorizontalFieldOfView=45.0,
        DiscreteHorizontalFieldOfViewList=[45.0, 22.0, 10.0],
        VideoStreamHorizontalResolution=1024,
        VideoStreamVerticalResolution=768,
    )
    gimbal = cmasi.GimbalConfiguration(
        PayloadID=vid * 10,
        MinAzimuth=-180.0,
        MaxAzimuth=180.0,
        IsAzimuthClamped=True,
        MinElevation=-100.0,
        MaxElevation=10.0,
        IsElevationClamped=True,
        MaxAzimuthSlewRate=120.0,
        MaxElevationSlewRate=120.0,
        ContainedPayloadList=[camera.PayloadID],
    )
    config = cmasi.AirVehicleConfiguration(
        ID=vid,
        Label=label or f"UAV{vid}",
        NominalSpeed=speed,
        NominalAltitude=location.Altitude,
        NominalAltitudeType=cmasi.AltitudeType.MSL,
        MinimumSpeed=19.0,
        MaximumSpeed=max_speed,
        NominalFlightProfile=cmasi.FlightProfile(
            Name="cruise", Airspeed=speed, MaxBankAngle=20.0, EnergyRate=0.02
        ),
        PayloadConfigurationList=[camera, gimbal],
    )
    state = cmasi.AirVehicleState(
        ID=vid,
        Heading=heading,
        Course=heading,
        Airspeed=speed,
        Groundspeed=speed,
        Location=location,
        EnergyAvailable=100.0,
        PayloadStateList=[cmasi.GimbalState(PayloadID=gimbal.PayloadID, Elevation=-60.0)],
    )
    return config, state


@dataclass
class Scenario:
    """One cfg + MessagesToSend: messages in send order; requests go after a pause."""

    name: str
    about: str
    messages: list[LmcpObject]
    extra_services: list[str] = field(default_factory=list)
    extra_files: dict[str, str] = field(default_factory=dict)
    request_gap_ms: int = 1000
    entity_id: int = 100  # the cfg root's EntityID: which UxAS node runs the scenario

    def files(self) -> list[tuple[str, LmcpObject, int]]:
        """(file name, message, SendTime_ms): the world from 100 ms on, 10 ms apart; requests
        from 5 s on, ``request_gap_ms`` apart, once every task is initialised."""
        out, t_world, t_request, seen = [], 90, 5000 - self.request_gap_ms, {}
        for msg in self.messages:
            if isinstance(msg, REQUESTS):
                t_request += self.request_gap_ms
                t = t_request
            else:
                t_world += 10
                t = t_world
            base = f"{msg.LMCP_NAME}_{_ident(msg)}"
            seen[base] = seen.get(base, 0) + 1
            name = base + (f"_{seen[base]}" if seen[base] > 1 else "") + ".xml"
            out.append((name, msg, t))
        return out


REQUESTS = (
    cmasi.AutomationRequest,
    uxtask.CoordinatedAutomationRequest,
    impact.BatchSummaryRequest,
    uxtask.AssignmentCoordination,
)


def _ident(msg: LmcpObject) -> str:
    for key in ("TaskID", "ID", "ZoneID", "PointID", "LineID", "AreaID", "RequestID"):
        value = getattr(msg, key, None)
        if isinstance(value, int) and value:
            return str(value)
    return "0"


def cfg_text(s: Scenario) -> str:
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f"<!-- {s.about} Written by tools/gen_task_scenarios.py. -->",
        f'<UxAS EntityID="{s.entity_id}" FormatVersion="1.0" EntityType="Aircraft">',
    ]
    lines += [f"    {x}" for x in (*PIPELINE, *s.extra_services)]
    lines.append('    <Service Type="SendMessagesService" PathToMessageFiles="MessagesToSend/">')
    for name, _msg, t in s.files():
        lines.append(f'        <Message MessageFileName="{name}" SendTime_ms="{t}"/>')
    lines += ["    </Service>", "</UxAS>", ""]
    return "\n".join(lines)


def render(scenarios: list[Scenario]) -> dict[str, str]:
    """Every file of the scenarios, by path below the output folder."""
    out: dict[str, str] = {}
    for s in scenarios:
        for name, msg, _t in s.files():
            out[f"{s.name}/MessagesToSend/{name}"] = write_xml(msg)
        for name, text in s.extra_files.items():
            out[f"{s.name}/{name}"] = text
        out[f"{s.name}/cfg_{s.name}.xml"] = cfg_text(s)
    return out
