"""Command line, `python -m runs COMMAND ...`: it parses arguments and calls runs.api (and the
tools); `python -m runs --help` lists the commands. Every input error is one line
`error: ...` on stderr and exit code 2; a solver failure exit code 1; Ctrl-C exit code 130."""
from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

from joints import CONNECTIONS
from models.parameters import PARAMETERS, ParameterError, parse_assignments, parse_toml, to_toml
from runs import api
from runs.api import Interrupted, UsageError
from runs.core import outputs, phases
from runs.core.cases import CASES
from runs.core.errors import ReplayError, SimulationError
from runs.sweeps.spec import DEFAULT_METRIC, SweepError

TOOLS = ("view", "render")
COMMANDS = ("list", "params", "paper", "sweep", "ensemble", "studies", "stability", "design", "bench", "convergence",
            *TOOLS)


class _Parser(argparse.ArgumentParser):
    """argparse prints usage and an error over several lines and exits; this raises instead,
    so that main reports every input error the same way (subcommand parsers inherit it)."""

    def error(self, message):
        raise UsageError(message)


def _add_parameter_options(p) -> None:
    p.add_argument("--params", type=Path, metavar="FILE",
                   help="parameter file (TOML, NAME = VALUE); 'python -m runs params' writes one")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="override a parameter, after --params (repeatable); see 'python -m runs params'")


def _add_run_options(p, overwrite_help: str) -> None:
    p.add_argument("--out", type=Path, default=Path("results"), help="output folder (default: results)")
    _add_parameter_options(p)
    p.add_argument("--overwrite", action="store_true", help=overwrite_help)
    p.add_argument("--allow-unstable", action="store_true",
                   help="run magnetic gains whose closed loop is unstable under mag_sign")
    p.add_argument("--no-plots", dest="plots", action="store_false",
                   help="write no plots of the runs (their sensor files hold the same data)")


def _add_workers_options(p) -> None:
    group = p.add_mutually_exclusive_group()
    group.add_argument("--workers", type=int, metavar="N",
                       help="processes on this machine (default: its CPU count; 1 runs in this process)")
    group.add_argument("--mpi", action="store_true",
                       help="run the points on the MPI job's ranks: mpiexec -n K python -m mpi4py.futures "
                            "-m runs ... --mpi (K-1 workers)")


def _add_tool_commands(sub) -> None:
    from runs.tools import DEFAULT_SIZE, DEFAULT_VIDEO_FRAMES

    scale_help = "exaggerate the camera's displacement and tilt relative to the bus by S (default 1)"
    p = sub.add_parser("view", help="replay a run folder in Exudyn's SolutionViewer (needs a display)")
    p.add_argument("folder", type=Path, help="run folder, e.g. results/free/magnetic")
    p.add_argument("--scale", type=float, default=1.0, metavar="S", help=scale_help)
    p = sub.add_parser("render", help="raytrace a run folder to PNG frames or an MP4 (no display needed)")
    p.add_argument("folder", type=Path, help="run folder, e.g. results/free/magnetic")
    p.add_argument("--frames", type=int, default=None, metavar="N",
                   help="frames evenly over the run (default: 1, the final state; with --video "
                        f"{DEFAULT_VIDEO_FRAMES})")
    p.add_argument("--video", action="store_true", help="write replay.mp4 instead of PNG frames")
    p.add_argument("--scale", type=float, default=1.0, metavar="S", help=scale_help)
    p.add_argument("--size", default=f"{DEFAULT_SIZE[0]}x{DEFAULT_SIZE[1]}", metavar="WxH",
                   help="image size in pixels (default %(default)s)")
    p.add_argument("--fps", type=float, default=25.0, help="video frame rate (default 25)")
    p.add_argument("--out", type=Path, default=None, help="output folder (default: <folder>/render)")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m runs", description=__doc__)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.add_parser("list", help="list cases, connections and parameters")
    _add_parameter_options(sub.add_parser(
        "params", help="print every parameter (value, unit, source) as a TOML file for --params"))
    for case in CASES.values():
        p = sub.add_parser(case.name, help=f"{case.description} ({case.paper_reference})")
        p.add_argument("--connection", default="all", help=f"{' | '.join(CONNECTIONS)} | all (default: all)")
        _add_run_options(p, "replace existing run folders")
    p = sub.add_parser("paper", help="every case with every connection, then REPORT.md (the paper reproduced)")
    _add_run_options(p, "rerun cases whose run folders exist")
    _add_workers_options(p)
    p.add_argument("--publish", type=Path, metavar="DIR",
                   help="also copy REPORT.md and its figures to DIR (the repository keeps docs/reproduction)")
    p = sub.add_parser("sweep", help="a grid of runs of one case and connection through Exudyn's "
                                     "ParameterVariation: a CSV row per finished point, and plots")
    p.add_argument("case", nargs="?", help=f"{' | '.join(CASES)} (or case = ... in [sweep] of --params)")
    p.add_argument("--connection", help=f"{' | '.join(CONNECTIONS)}")
    p.add_argument("--vary", action="append", default=[], metavar="NAME=SPEC",
                   help="a swept parameter: START:STOP:N, START:STOP:N:log or V1,V2,... (repeatable; "
                        "the first varies slowest; also [sweep.vary] in --params)")
    _add_workers_options(p)
    p.add_argument("--out", type=Path, help="sweep folder (default: results/sweeps/<case>-<connection>-<names>)")
    p.add_argument("--metric", help=f"the plotted metric, a column of the table (default {DEFAULT_METRIC})")
    again = p.add_mutually_exclusive_group()
    again.add_argument("--resume", action="store_true", help="run only the points the folder's table lacks")
    again.add_argument("--overwrite", action="store_true", help="discard the folder's sweep and start again")
    _add_parameter_options(p)
    p = sub.add_parser("ensemble", help="one case and connection run N times with seeded perturbations "
                                        "(sweep engine): a CSV row per sample, ensemble.json statistics, histograms")
    p.add_argument("case", help=" | ".join(CASES))
    p.add_argument("--connection", required=True, help=" | ".join(CONNECTIONS))
    p.add_argument("--samples", type=int, required=True, metavar="N", help="number of runs (at least 2; 32 or more "
                   "for the 5-95 %% range)")
    p.add_argument("--perturb", action="append", default=[], metavar="NAME=DIST",
                   help="a perturbed parameter: uniform(a,b), normal(mu,sigma), loguniform(a,b), relative(eps) "
                        "or offset(delta) (repeatable; adds to or replaces the default: "
                        "bus_initial_angular_velocity=relative(1e-6), camera_initial_spin_rate=offset(1e-6 |ω0|))")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the samples' seeds (default 0)")
    _add_workers_options(p)
    p.add_argument("--out", type=Path, help="ensemble folder (default: results/ensembles/<case>-<connection>)")
    again = p.add_mutually_exclusive_group()
    again.add_argument("--resume", action="store_true", help="run only the samples the folder's table lacks")
    again.add_argument("--overwrite", action="store_true", help="discard the folder's ensemble and start again")
    p.add_argument("--allow-unstable", action="store_true",
                   help="run magnetic gains whose closed loop is unstable under mag_sign")
    _add_parameter_options(p)
    p = sub.add_parser("studies", help="the report's parameter studies into <out>/studies, then REPORT.md")
    p.add_argument("--out", type=Path, default=Path("results"), help="output folder (default: results)")
    _add_workers_options(p)
    p.add_argument("--overwrite", action="store_true", help="rerun studies whose folders hold another grid")
    p.add_argument("--publish", type=Path, metavar="DIR",
                   help="also copy REPORT.md and its figures to DIR (the repository keeps docs/reproduction)")
    _add_parameter_options(p)
    p = sub.add_parser("stability", help="the magnetic bearing's linear stability review: closed-loop poles, "
                                         "sensitivity, ISO 14839-3 zones and margins per loop (continuous and "
                                         "digital), into <out>/stability")
    p.add_argument("--out", type=Path, default=Path("results"), help="output folder (default: results)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing <out>/stability")
    _add_parameter_options(p)
    p = sub.add_parser("design", help="tune a bearing to a pointing requirement on the linearised satellite and "
                                      "verify it in the time domain, into <out>/design/<connection> (docs/design.md)")
    p.add_argument("--connection", default="magnetic", help="the bearing to design (default: magnetic)")
    p.add_argument("--requirement", type=Path, metavar="FILE",
                   help="requirement TOML (default: the documented rotating-scan TDI camera's)")
    p.add_argument("--out", type=Path, default=Path("results"), help="output folder (default: results)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing <out>/design/<connection>")
    _add_parameter_options(p)
    p = sub.add_parser("bench", help="speed of every connection with every force law on a fixed case "
                                     "(wall time, steps/s, real-time factor, ratios)")
    p.add_argument("--connection", default="all", help=f"{' | '.join(CONNECTIONS)} | all (default: all)")
    p.add_argument("--repeat", type=int, default=3, help="runs per row, the fastest counts (default: 3)")
    p.add_argument("--job", type=Path, default=Path("results"),
                   help="folder of the main job whose phases to print (default: results)")
    p.add_argument("--job-only", action="store_true", help="print the main job's phases only")
    p.add_argument("--against", type=Path, default=None,
                   help="folder of another main job: how fast the machine ran this one against it, from the runs "
                        "both made alike")
    p.add_argument("--budget", type=float, default=None, metavar="SECONDS",
                   help="the main job's phases' target [s]: what its clearance runs would need to fit "
                        "(default: 480, 8 minutes)")
    _add_parameter_options(p)
    p = sub.add_parser("convergence", help="the clearance bearing's step-control convergence study (free case)")
    p.add_argument("--duration", type=float, default=1.0, help="simulated time [s] (default 1)")
    p.add_argument("--out", type=Path, default=Path("results/convergence"), help="output folder")
    _add_tool_commands(sub)
    return parser


def _check_command(argv) -> None:
    """argparse's message for an unknown command lists the choices but suggests none."""
    commands = [*COMMANDS, *CASES]
    if argv and not argv[0].startswith("-") and argv[0] not in commands:
        raise UsageError(f"unknown case or command '{argv[0]}'{api._suggestion(argv[0], commands)} Cases: "
                         f"{', '.join(CASES)}; commands: {', '.join(COMMANDS)}")


def _file_text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise UsageError(f"--params {path}: cannot read it ({error})") from None


def _overrides(args) -> dict:
    """Typed overrides: the --params file, then --set."""
    overrides = parse_toml(_file_text(args.params), str(args.params)) if args.params is not None else {}
    return {**overrides, **parse_assignments(args.set)}


def _workers(value, default=None) -> int:
    workers = value if value is not None else default or os.cpu_count() or 1
    if workers < 1:
        raise UsageError(f"--workers {workers}: choose 1 or more")
    return workers


def _sweep(args, command: str) -> None:
    """A sweep from the command line and the [sweep] table of --params (the command line wins;
    a --vary replaces the file's axis of the same name)."""
    from runs.sweeps.spec import parse_axes, parse_file

    overrides, options = {}, {"vary": []}
    if args.params is not None:
        overrides, options = parse_file(_file_text(args.params), str(args.params))
    params = api.parameters({**overrides, **parse_assignments(args.set)})
    case = args.case or options.get("case")
    if not case:
        raise UsageError("sweep: name the case: python -m runs sweep CASE ... (or case = ... in [sweep])")
    api.case_named(case)
    connection = args.connection or options.get("connection")
    if connection in (None, "all"):
        raise UsageError(f"sweep: choose one --connection: {', '.join(CONNECTIONS)}")
    api.connections_named(connection)
    given = parse_axes(args.vary)
    axes = [a for a in options["vary"] if a.name not in {g.name for g in given}] + given
    api.sweep(case, connection, axes, args.out or options.get("out"), params,
              _workers(args.workers, options.get("workers")), args.mpi, args.resume, args.overwrite,
              args.metric or options.get("metric", DEFAULT_METRIC), command)


def _list() -> None:
    width = max(len(name) for name in (*CASES, *CONNECTIONS))
    print("cases:")
    for case in CASES.values():
        print(f"  {case.name:{width}s}  {case.description} ({case.paper_reference})")
    print("connections (or all):")
    for connection in CONNECTIONS.values():
        print(f"  {connection.name:{width}s}  {connection.summary}")
    print("parameters (override with --params FILE or --set NAME=VALUE; 'params' prints them as TOML):")
    for p in PARAMETERS.values():
        value = ",".join(str(v) for v in p.value) if isinstance(p.value, tuple) else p.value
        print(f"  {p.name:30s} = {value!s:22s} [{p.unit}]  {p.source}")


def _size(text: str) -> tuple[int, int]:
    width, _, height = text.lower().partition("x")
    try:
        return int(width), int(height)
    except ValueError:
        raise UsageError(f"--size {text}: write WIDTHxHEIGHT, e.g. 1280x720") from None


def _tool(args) -> None:
    from runs.tools import replay

    if args.command == "view":
        replay.view(args.folder, args.scale)
        return
    paths = replay.render(args.folder, args.out, args.frames, args.video, args.scale, _size(args.size), args.fps)
    shown = str(paths[0]) if len(paths) == 1 else f"{len(paths)} frames {paths[0]} ... {paths[-1].name}"
    print(f"[render] {shown}")


def _dispatch(args, command: str) -> int:
    if args.command in TOOLS:
        _tool(args)
    elif args.command in (None, "list"):
        _list()
    elif args.command == "sweep":
        _sweep(args, command)
    elif args.command == "ensemble":
        api.ensemble(args.case, args.connection, args.samples, args.perturb, args.out, _overrides(args),
                     _workers(args.workers), args.mpi, args.resume, args.overwrite, args.seed,
                     args.allow_unstable, command)
    elif args.command == "params":
        print(to_toml(api.parameters(_overrides(args))), end="")
    elif args.command == "studies":
        api.run_studies(args.out, _overrides(args), _workers(args.workers), args.mpi, args.overwrite,
                        args.publish, command)
    elif args.command == "stability":
        api.stability(args.out, _overrides(args), args.overwrite)
    elif args.command == "design":
        api.design(args.connection, args.requirement, args.out, _overrides(args), overwrite=args.overwrite)
    elif args.command == "bench":
        from runs.tools import bench

        if args.repeat < 1:
            raise UsageError(f"--repeat {args.repeat}: give at least 1 run per row")
        if args.against is not None and not args.against.is_dir():
            raise UsageError(f"--against {args.against}: no such folder; give the results folder of another main job")
        if args.budget is not None and not (args.budget > 0.0 and math.isfinite(args.budget)):
            raise UsageError(f"--budget {args.budget:g}: give the phases' target in seconds, a positive number")
        return bench.main(api.parameters(_overrides(args)), api.connections_named(args.connection), args.repeat,
                          args.job, args.job_only, args.against,
                          bench.JOB_BUDGET_S if args.budget is None else args.budget)
    elif args.command == "convergence":
        from runs.sweeps import convergence

        convergence.run(args.duration, args.out)
    elif args.command == "paper":
        api.reproduce_paper(args.out, _workers(args.workers), args.overwrite, _overrides(args), args.allow_unstable,
                            args.publish, command, args.plots, args.mpi)
    else:
        api.run_connections(args.command, args.connection, _overrides(args), args.out, args.overwrite,
                            args.allow_unstable, plots=args.plots)
    return 0


def main(argv=None) -> int:
    started = time.time()
    try:
        return _main(sys.argv[1:] if argv is None else list(argv))
    finally:
        phases.write_if_asked(started)


def _main(argv) -> int:
    try:
        _check_command(argv)
        return _dispatch(_parser().parse_args(argv), "python -m runs " + " ".join(argv))
    except (ParameterError, UsageError, outputs.OutputError, SweepError, ReplayError) as error:
        for line in str(error).splitlines():
            print(f"error: {line}", file=sys.stderr)
        return 2
    except OSError as error:        # e.g. --out names a file, or a folder that cannot be created
        print(f"error: cannot write the results: {error}", file=sys.stderr)
        return 2
    except SimulationError as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as interrupt:
        text = str(interrupt) if isinstance(interrupt, Interrupted) else ""
        print(text or "interrupted: run folders completed before it are kept", file=sys.stderr)
        return 130
