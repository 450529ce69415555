"""The gcs command's shared argparse options: the ones several subcommands take (fly, connect,
sim, plan), built once here so every command spells and documents them alike (gcs.cli builds
the parser)."""

from __future__ import annotations

import argparse


def signing_option(p: argparse.ArgumentParser, what: str) -> None:
    """--signing-key; what says what the key does on this command."""
    p.add_argument(
        "--signing-key",
        metavar="FILE",
        help=f"MAVLink 2 signing: {what} (FILE: 64 hex digits, or a passphrase hashed with "
        "SHA-256 as MAVProxy's `signing setup` and QGroundControl do)",
    )


def diagram_option(p: argparse.ArgumentParser) -> None:
    """--diagram-dir on the commands that plan (plan, fly, connect)."""
    p.add_argument(
        "--diagram-dir",
        metavar="DIR",
        help="draw each AutomationResponse (zones, tasks, routes) as DIR/NNNN_AutomationDiagram_"
        "ID<request>.svg and .png (default when the cfg lists AutomationDiagramDataService: "
        "./AutomationDiagramDataService/)",
    )


def wind_value(text: str) -> tuple[float, float]:
    """argparse type of --wind: FROM_DEG/SPEED_MPS, a bad value one usage line."""
    from vehicles.spec import parse_wind

    try:
        return parse_wind(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def wind_option(p: argparse.ArgumentParser) -> None:
    """--wind on the commands that run our own simulated aircraft (not connect: a real
    vehicle's weather is not ours to set)."""
    p.add_argument(
        "--wind",
        metavar="FROM_DEG/SPEED_MPS",
        type=wind_value,
        default=None,
        help="steady wind on every simulated aircraft, from FROM_DEG degrees true at SPEED_MPS "
        "(e.g. 270/10: from the west, blowing east); default: each vehicle's own (TOML "
        "wind_from_deg, wind_speed_mps; calm)",
    )


def autopilot_option(p: argparse.ArgumentParser) -> None:
    """--autopilot on the commands that run our own simulated aircraft: whose MAVLink
    conventions they keep (sim.dialects)."""
    from vehicles.spec import AUTOPILOTS

    p.add_argument(
        "--autopilot",
        choices=AUTOPILOTS,
        default=None,
        help="every simulated aircraft behaves as this autopilot over MAVLink (mode numbers, "
        "home at mission item 0 or not, parameter names); default: each vehicle's own (TOML "
        "autopilot; ardupilot)",
    )


def flight_options(p: argparse.ArgumentParser) -> None:
    """The options of every command that flies a plan (fly, connect): outputs, limits, the
    end of the flight, upload checks and signing."""
    diagram_option(p)
    p.add_argument("--json", action="store_true", help="print the flight JSON on stdout")
    p.add_argument("--log", metavar="FILE", help="write the bus log (one JSON line per message)")
    p.add_argument("--rrd", metavar="FILE", help="save a Rerun recording of the flight")
    p.add_argument(
        "--serve",
        action="store_true",
        help="serve the recording to a Rerun viewer (gRPC on 127.0.0.1:9876)",
    )
    p.add_argument(
        "--timeout",
        type=float,
        default=900.0,
        help="give up after this many wall seconds (default 900; with --lmcp-server: serve "
        "this long from the flight's start, the normal end)",
    )
    p.add_argument(
        "--lmcp-server",
        metavar="[HOST:]PORT",
        help="be AMASE's TCP server for LMCP peers (OpenUxAS's TcpBridge…): serve the vehicles' "
        "configurations, the zones and tasks, SessionStatus and AirVehicleStates at 2 Hz; fly "
        "the MissionCommands, VehicleActionCommands and AutomationResponses they send "
        "(HOST default 127.0.0.1); the flight then runs until --timeout or Ctrl-C",
    )
    p.add_argument(
        "--standing",
        type=float,
        default=120.0,
        metavar="S",
        help="a task that never completes (Watch, Escort, …) counts as done once Active for "
        "S scenario seconds (default 120)",
    )
    p.add_argument(
        "--end",
        choices=("loiter", "rtl", "land"),
        default="loiter",
        help="what each vehicle does once its plan is flown: loiter (the plan's own end, "
        "default), rtl (return to launch), land (land at the launch point; the flight ends "
        "once every vehicle is on the ground and disarmed)",
    )
    p.add_argument(
        "--verify-upload",
        action="store_true",
        help="download every mission back after its upload and warn of any item that differs "
        "from what was sent (ArduPilot's home at item 0 excepted)",
    )
    signing_option(p, "sign every message sent and ignore vehicles' messages not signed with it")


def _share(text: str) -> float:
    value = float(text)
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"{text} is not a share between 0 and 1")
    return value


def _non_negative(text: str) -> float:
    value = float(text)
    if value < 0 or value != value:
        raise argparse.ArgumentTypeError(f"{text} must be >= 0")
    return value


def variation_options(p: argparse.ArgumentParser) -> None:
    """The seeded variations of a flight with our own simulated aircraft (gcs.fly_variations),
    as regression campaigns fly them (gcs campaign)."""
    p.add_argument(
        "--udp-loss",
        type=_share,
        default=0.0,
        metavar="P",
        help="drop this share of the UDP datagrams each way between the aircraft and the gcs "
        "(0..1, seeded by --seed; default 0)",
    )
    p.add_argument(
        "--udp-delay-ms",
        type=_non_negative,
        default=0.0,
        metavar="D",
        help="delay every datagram each way by D scenario milliseconds (D / speed-up on the "
        "wall clock; default 0)",
    )
    p.add_argument(
        "--start-jitter-m",
        type=_non_negative,
        default=0.0,
        metavar="M",
        help="start each aircraft up to M metres from its scenario position, in a direction and "
        "distance drawn from --seed (default 0)",
    )
    p.add_argument(
        "--seed",
        type=int,
        default=0,
        metavar="S",
        help="seed of --udp-loss and --start-jitter-m: the same seed flies the same variation "
        "(default 0)",
    )
