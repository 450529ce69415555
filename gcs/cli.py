"""The ``gcs`` command (▶ CLI contract in DESIGN.md). Every error: one line, exit status 2."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from gcs.bus_log_file import open_log_writer
from gcs.cli_options import (
    autopilot_option,
    diagram_option,
    flight_options,
    signing_option,
    variation_options,
    wind_option,
)
from gcs.plan_record import PlanRecord
from gcs.process import finish, planning_collector
from services.bus import Bus
from services.messages import LmcpError
from services.runner import build
from services.scenario import Scenario, ScenarioError, load_scenario
from services.service import ConfigError

EXIT_USAGE = 2


class CliError(Exception):
    """A user-facing failure: printed as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line instead of usage + message
        self.exit(EXIT_USAGE, f"{self.prog}: {message} (see {self.prog} --help)\n")


def _open_out(path: str | None, what: str):
    if path is None:
        return None
    try:
        return open_log_writer(path)  # plain, or compressed as its name says; caller closes
    except OSError as exc:
        raise CliError(f"{what} {path}: cannot write: {exc.strerror or exc}") from None


def warn(warnings: list[str]) -> None:
    """Each scenario warning (what was read leniently: file, line, what) as one stderr line."""
    for warning in warnings:
        print(f"gcs: warning: {warning}", file=sys.stderr)


def load_and_warn(path: str | Path) -> Scenario:
    """load_scenario, its warnings on stderr: every command that loads a scenario uses this."""
    scenario = load_scenario(path)
    warn(scenario.warnings)
    return scenario


def report_diagrams(written) -> None:
    """One stderr line per AutomationDiagram picture written."""
    for path in written or ():
        print(f"gcs: diagram written: {path}", file=sys.stderr)


def cmd_plan(args: argparse.Namespace) -> int:
    from gcs.diagram_sink import diagrams_for

    scenario = load_and_warn(args.scenario)
    diagrams = diagrams_for(scenario, args.diagram_dir)
    log = _open_out(args.log, "--log")
    try:
        bus = Bus(log=log)
        record = PlanRecord(bus)
        with planning_collector():
            run = build(scenario, bus)
            if run.unimplemented:
                print(
                    "gcs plan: warning: services not implemented yet (skipped): "
                    + ", ".join(run.unimplemented),
                    file=sys.stderr,
                )
            run.run()
    finally:
        if log is not None:
            log.close()
        report_diagrams(diagrams)
    answered = record.answered(run)
    if args.plan_dir or args.rrd:
        from gcs.plan_outputs import World, write_plan_dir, write_plan_rrd

        world = World.of(scenario)
        if args.plan_dir:
            try:
                write_plan_dir(Path(args.plan_dir), scenario, world, answered)
            except OSError as exc:
                raise CliError(f"--plan-dir {args.plan_dir}: {exc.strerror or exc}") from None
        if args.rrd:
            write_plan_rrd(args.rrd, scenario, world, answered)
    if args.json:
        json.dump(record.plan_json(run), sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        print(f"scenario {scenario.path} ({scenario.kind}): {len(scenario.messages)} messages")
        for k, (_, resp) in enumerate(answered, start=1):
            vehicles = [m.VehicleID for m in resp.MissionCommandList if m is not None]
            problems = "; ".join(kv.Value.strip() for kv in resp.Info)
            print(
                f"request {k}: missions for vehicles {vehicles}"
                + (f"; {problems}" if problems else "")
            )
        print(f"ran to t = {bus.clock.now_ms()} ms; bus messages by type:")
        for name, n in sorted(record.counts.items()):
            print(f"  {n:6d}  {name}")
    return report_faults(bus, "gcs plan")


def report_faults(bus: Bus, command: str) -> int:
    """A service that raised did not finish its part of the plan: one stderr line per fault
    naming the service, what it was handling and the error, and exit status 1 (0 if none)."""
    for fault in bus.faults:
        print(
            f"{command}: error: service {fault.service} failed on {fault.what}: {fault.error}",
            file=sys.stderr,
        )
    return 1 if bus.faults else 0


def cmd_replay(args: argparse.Namespace) -> int:
    """Replay a bus log; exit 0 if the AutomationResponses match the log's, else 1."""
    from gcs.replay import ReplayError, is_input, logged_responses, replay

    try:
        with planning_collector():
            result = replay(args.log, args.scenario)
    except ReplayError as exc:
        raise CliError(str(exc)) from None
    warn(result.run.scenario.warnings)
    responses, logged = result.responses(), logged_responses(result.lines)
    same = responses == logged
    if args.json:
        out = result.record.plan_json(result.run)
        out["LoggedAutomationResponses"] = logged
        out["Reproduced"] = same
        json.dump(out, sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        inputs = sum(1 for x in result.lines if is_input(x))
        print(f"replayed {args.log}: {len(result.lines)} lines, {inputs} inputs")
        for k, resp in enumerate(responses, start=1):
            vehicles = [m["VehicleID"] for m in resp["MissionCommandList"]]
            print(f"request {k}: missions for vehicles {vehicles}")
        print(
            f"{len(responses)} AutomationResponses "
            + ("reproduce the log's" if same else f"differ from the log's {len(logged)}")
        )
    return 0 if same else 1


def cmd_run(args: argparse.Namespace) -> int:
    """``gcs run CFG``: the cfg's services and bridges as a UxAS node (gcs/run_command.py)."""
    from gcs.run_command import run_cfg

    return run_cfg(args)


def cmd_sim(args: argparse.Namespace) -> int:
    import vehicles
    from gcs.scenario_vehicles import sim_specs
    from sim.runner import serve
    from vehicles.signing import read_key_option

    if (args.scenario is None) == (not args.vehicle):
        raise CliError("give either a SCENARIO or --vehicle FILE…, not both or neither")
    if args.vehicle:
        specs = [vehicles.spec.with_wind(vehicles.load(f), args.wind) for f in args.vehicle]
    else:
        specs = sim_specs(load_and_warn(args.scenario), args.wind)
    if args.autopilot is not None:
        specs = [vehicles.spec.replace(s, autopilot=args.autopilot) for s in specs]
    key = read_key_option(args.signing_key)
    return serve(specs, args.port, args.speedup, args.duration, prog="gcs sim", signing_key=key)


def _fly_cmd(name: str):
    def run(args: argparse.Namespace) -> int:
        from gcs import fly_command

        if getattr(args, "speedup", 1.0) <= 0:
            raise CliError(f"--speedup {args.speedup} must be > 0")
        if args.timeout <= 0:
            raise CliError(f"--timeout {args.timeout} must be > 0")
        return getattr(fly_command, name)(args)

    return run


def make_parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="gcs", description="MAVLink ground-control mission planner (UxAS services)")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("plan", help="plan a scenario offline through the services")
    p.add_argument("scenario", help="OpenUxAS cfg XML, AMASE scenario XML, or a message folder")
    p.add_argument("--json", action="store_true", help="print the plan JSON on stdout")
    p.add_argument("--log", metavar="FILE", help="write the bus log (one JSON line per message)")
    p.add_argument("--rrd", metavar="FILE", help="write a Rerun recording of the plan")
    p.add_argument("--plan-dir", metavar="DIR", help="write one QGroundControl .plan per vehicle")
    diagram_option(p)
    p.set_defaults(func=cmd_plan)

    r = sub.add_parser("replay", help="feed a bus log back through the services")
    r.add_argument("log", metavar="LOG", help="a bus log written by --log")
    r.add_argument("--json", action="store_true", help="print the plan JSON of the replay")
    r.add_argument(
        "--scenario",
        metavar="CFG",
        help="take the services and parameters from this cfg (default: the default pipeline)",
    )
    r.set_defaults(func=cmd_replay)

    d = sub.add_parser("demo", help="fly the bundled demo scenario with simulated aircraft")
    d.add_argument(
        "--rrd",
        metavar="FILE",
        help="save the Rerun recording here (default: "
        "live viewer when one can open, else demo.rrd)",
    )
    d.add_argument("--timeout", type=float, default=600.0, help="wall seconds (default 600)")
    d.set_defaults(func=_fly_cmd("run_demo"))

    f = sub.add_parser("fly", help="plan and fly a scenario with simulated aircraft")
    f.add_argument("scenario")
    flight_options(f)
    f.add_argument(
        "--speedup", type=float, default=10.0, help="sim seconds per wall second (default 10)"
    )
    wind_option(f)
    autopilot_option(f)
    variation_options(f)
    f.set_defaults(func=_fly_cmd("run_fly"))

    s = sub.add_parser("sim", help="run only the simulated aircraft, for an external GCS")
    s.add_argument("scenario", nargs="?", help="scenario whose air vehicles to simulate")
    s.add_argument(
        "--vehicle",
        nargs="+",
        action="extend",
        metavar="FILE",
        default=[],
        help="vehicle definition TOML file(s) instead of a scenario",
    )
    s.add_argument(
        "--port",
        type=int,
        default=14550,
        help="ground station UDP port on 127.0.0.1 (default 14550)",
    )
    s.add_argument(
        "--speedup",
        type=float,
        default=1.0,
        help="sim seconds per wall second; 0 = unpaced (default 1)",
    )
    s.add_argument(
        "--duration",
        type=float,
        default=None,
        help="stop after this many sim seconds (default: until Ctrl-C)",
    )
    signing_option(p=s, what="the aircraft sign everything and obey only messages signed with it")
    wind_option(s)
    autopilot_option(s)
    s.set_defaults(func=cmd_sim)

    c = sub.add_parser("connect", help="fly a scenario with external MAVLink vehicles")
    c.add_argument(
        "targets",
        nargs="+",
        metavar="URL… SCENARIO",
        help="MAVLink URLs (udpin://HOST:PORT, udpout://…, tcpout://…) then the scenario",
    )
    flight_options(c)
    c.set_defaults(func=_fly_cmd("run_connect"))

    r = sub.add_parser("run", help="run a cfg as a UxAS node: its services and its <Bridge>s")
    r.add_argument("cfg", metavar="CFG", help="OpenUxAS cfg XML (services and bridges)")
    r.add_argument(
        "--duration",
        type=float,
        default=None,
        metavar="S",
        help="stop after S wall seconds (default: until Ctrl-C)",
    )
    r.add_argument("--log", metavar="FILE", help="write the bus log (one JSON line per message)")
    r.add_argument(
        "--bind-address",
        metavar="ADDR",
        help="bind the bridges' '*' endpoints to ADDR instead of every interface (e.g. 127.0.0.1)",
    )
    r.add_argument(
        "--network-device",
        metavar="IFACE",
        help="use IFACE for ZeroMQ/Zyre discovery instead of the cfg's NetworkDevice (e.g. lo)",
    )
    r.set_defaults(func=cmd_run)

    from gcs.campaign.command import add_parser as add_campaign  # its handler imports the rest

    add_campaign(sub)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = make_parser().parse_args(argv)
    try:
        return args.func(args)
    except (CliError, ScenarioError, LmcpError, ConfigError, ValueError, RuntimeError) as exc:
        print(f"gcs {args.command}: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"gcs {args.command}: interrupted", file=sys.stderr)
        return 130


def console() -> None:
    """The installed ``gcs`` command: main(), then a quick end (gcs/process.py)."""
    finish(main())


if __name__ == "__main__":
    console()
