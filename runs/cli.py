"""Command line: `python -m runs list | params [--params FILE] [--set NAME=VALUE ...]
| <case> --connection C [--out DIR] [--params FILE] [--set NAME=VALUE ...] [--overwrite]
[--allow-unstable] | sweep [CASE] --connection C --vary NAME=SPEC ... [--workers N | --mpi]
[--out DIR] [--resume | --overwrite] [--metric M] | studies [--publish DIR]
| bench [--connection C] [--repeat N] (runs/bench.py) | view FOLDER
| render FOLDER [--frames N] [--video] [--scale S]` (sweeps: runs/sweep.py, runs/studies.py; the
last two: runs/replay.py). Every input error is one line `error: ...` on stderr and exit code 2."""
from __future__ import annotations

import argparse
import difflib
import os
import sys
import warnings
from pathlib import Path

from joints import CONNECTIONS
from models.parameters import PARAMETERS, ParameterError, parse_assignments, parse_toml, resolve, to_toml
from runs import bench, outputs, plots, replay, report, simulate, studies, sweep
from runs.cases import CASES


class UsageError(ValueError):
    """Bad command-line input; reported as one line, exit code 2."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a run; the message says what was removed and what was kept."""


class _Parser(argparse.ArgumentParser):
    """argparse prints usage and an error over several lines and exits; this raises instead,
    so that main reports every input error the same way (subcommand parsers inherit it)."""

    def error(self, message):
        raise UsageError(message)


def _suggestion(name: str, names) -> str:
    near = difflib.get_close_matches(name, list(names), n=1)
    return f"; did you mean '{near[0]}'?" if near else "."


def _add_parameter_options(p) -> None:
    p.add_argument("--params", type=Path, metavar="FILE",
                   help="parameter file (TOML, NAME = VALUE); 'python -m runs params' writes one")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="override a parameter, after --params (repeatable); see 'python -m runs params'")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m runs", description=__doc__)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.add_parser("list", help="list cases, connections and parameters")
    _add_parameter_options(sub.add_parser(
        "params", help="print every parameter (value, unit, source) as a TOML file for --params"))
    for case in CASES.values():
        p = sub.add_parser(case.name, help=f"{case.description} ({case.paper_reference})")
        p.add_argument("--connection", default="all",
                       help=f"{' | '.join(CONNECTIONS)} | all (default: all)")
        p.add_argument("--out", type=Path, default=Path("results"), help="output folder (default: results)")
        _add_parameter_options(p)
        p.add_argument("--overwrite", action="store_true", help="replace existing run folders")
        p.add_argument("--allow-unstable", action="store_true",
                       help="run magnetic gains whose closed loop is unstable under mag_sign")
    p = sub.add_parser("paper", help="every case with every connection, then REPORT.md (the paper reproduced)")
    p.add_argument("--out", type=Path, default=Path("results"), help="output folder (default: results)")
    _add_parameter_options(p)
    p.add_argument("--overwrite", action="store_true", help="rerun cases whose run folders exist")
    p.add_argument("--allow-unstable", action="store_true",
                   help="run magnetic gains whose closed loop is unstable under mag_sign")
    p.add_argument("--publish", type=Path, metavar="DIR",
                   help="also copy REPORT.md and its figures to DIR (the repository keeps docs/reproduction)")
    p = sub.add_parser("bench", help="speed of every connection with every force law on a fixed case "
                                     "(wall time, steps/s, real-time factor, ratios)")
    p.add_argument("--connection", default="all", help=f"{' | '.join(CONNECTIONS)} | all (default: all)")
    p.add_argument("--repeat", type=int, default=3, help="runs per row, the fastest counts (default: 3)")
    _add_parameter_options(p)
    _add_sweep_commands(sub)
    replay.add_commands(sub)
    return parser


def _add_workers_options(p) -> None:
    group = p.add_mutually_exclusive_group()
    group.add_argument("--workers", type=int, metavar="N",
                       help="processes on this machine (default: its CPU count; 1 runs in this process)")
    group.add_argument("--mpi", action="store_true",
                       help="run the points on the MPI job's ranks: mpiexec -n K python -m mpi4py.futures "
                            "-m runs ... --mpi (K-1 workers)")


def _add_sweep_commands(sub) -> None:
    p = sub.add_parser("sweep", help="a grid of runs of one case and connection through Exudyn's "
                                     "ParameterVariation: a CSV row per finished point, and plots")
    p.add_argument("case", nargs="?", help=f"{' | '.join(CASES)} (or case = ... in [sweep] of --params)")
    p.add_argument("--connection", help=f"{' | '.join(CONNECTIONS)}")
    p.add_argument("--vary", action="append", default=[], metavar="NAME=SPEC",
                   help="a swept parameter: START:STOP:N, START:STOP:N:log or V1,V2,... (repeatable; "
                        "the first varies slowest; also [sweep.vary] in --params)")
    _add_workers_options(p)
    p.add_argument("--out", type=Path, help="sweep folder (default: results/sweeps/<case>-<connection>-<names>)")
    p.add_argument("--metric", help=f"the plotted metric, a column of the table (default {sweep.DEFAULT_METRIC})")
    again = p.add_mutually_exclusive_group()
    again.add_argument("--resume", action="store_true", help="run only the points the folder's table lacks")
    again.add_argument("--overwrite", action="store_true", help="discard the folder's sweep and start again")
    _add_parameter_options(p)
    p = sub.add_parser("studies", help="the report's parameter studies into <out>/studies, then REPORT.md")
    p.add_argument("--out", type=Path, default=Path("results"), help="output folder (default: results)")
    _add_workers_options(p)
    p.add_argument("--overwrite", action="store_true", help="rerun studies whose folders hold another grid")
    p.add_argument("--publish", type=Path, metavar="DIR",
                   help="also copy REPORT.md and its figures to DIR (the repository keeps docs/reproduction)")
    _add_parameter_options(p)


def _check_command(argv) -> None:
    """argparse's message for an unknown command lists the choices but suggests none."""
    commands = ["list", "params", "paper", "sweep", "studies", "bench", *CASES, *replay.COMMANDS]
    if argv and not argv[0].startswith("-") and argv[0] not in commands:
        raise UsageError(f"unknown case or command '{argv[0]}'{_suggestion(argv[0], commands)} Cases: "
                         f"{', '.join(CASES)}; commands: list, params, paper, sweep, studies, bench, "
                         f"{', '.join(replay.COMMANDS)}")


def _connections(choice: str) -> list[str]:
    if choice == "all":
        return list(CONNECTIONS)
    if choice not in CONNECTIONS:
        raise UsageError(f"unknown connection '{choice}'{_suggestion(choice, CONNECTIONS)} "
                         f"Choose one of {', '.join(CONNECTIONS)} or all")
    return [choice]


def _file_text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise UsageError(f"--params {path}: cannot read it ({error})") from None


def _params(args):
    """The resolved parameters: defaults, then the --params file, then --set."""
    overrides = {}
    if args.params is not None:
        overrides = parse_toml(_file_text(args.params), str(args.params))
    return resolve({**overrides, **parse_assignments(args.set)})


def _workers(args, default=None) -> int:
    workers = args.workers if args.workers is not None else default or os.cpu_count() or 1
    if workers < 1:
        raise UsageError(f"--workers {workers}: choose 1 or more")
    return workers


def _sweep(args, argv) -> None:
    """A sweep from the command line and the [sweep] table of --params (the command line wins;
    a --vary replaces the file's axis of the same name)."""
    overrides, options = {}, {"vary": []}
    if args.params is not None:
        overrides, options = sweep.parse_file(_file_text(args.params), str(args.params))
    params = resolve({**overrides, **parse_assignments(args.set)})
    case = args.case or options.get("case")
    if case not in CASES:
        raise UsageError(f"unknown case '{case}'{_suggestion(case, CASES)} Cases: {', '.join(CASES)}" if case
                         else "sweep: name the case: python -m runs sweep CASE ... (or case = ... in [sweep])")
    connection = args.connection or options.get("connection")
    if connection in (None, "all"):
        raise UsageError(f"sweep: choose one --connection: {', '.join(CONNECTIONS)}")
    _connections(connection)
    given = sweep.parse_axes(args.vary)
    axes = [a for a in options["vary"] if a.name not in {g.name for g in given}] + given
    out = args.out or Path(options.get("out") or Path("results", "sweeps",
                                                      "-".join([case, connection, *(a.name for a in axes)])))
    spec = sweep.Sweep(case, connection, tuple(axes), params, args.metric or options.get("metric", sweep.DEFAULT_METRIC))
    rows = sweep.run_sweep(spec, out, _workers(args, options.get("workers")), args.mpi, args.resume,
                           args.overwrite, "python -m runs " + " ".join(argv))
    for path in sweep.plot(spec, rows, out):
        print(f"[sweep] plot -> {path}")


def _studies(params, args, argv) -> None:
    """The report's studies (runs/studies.py), then the report with what else `--out` holds."""
    command = "python -m runs " + " ".join(argv)
    studies.run_studies(params, args.out, _workers(args), args.mpi, args.overwrite, command)
    print(f"report -> {report.build(args.out, params, command)}")
    if args.publish is not None:
        print(f"report copied -> {report.publish(args.out, args.publish)}")


def _parameter_problems(connections, params) -> list[str]:
    """Why a chosen connection cannot run with `params` at all (a connection module may define
    parameter_problems(params) -> list of lines)."""
    return [problem for c in connections
            for problem in getattr(CONNECTIONS[c], "parameter_problems", lambda _: [])(params)]


def _stability_problems(connections, params) -> list[str]:
    """What makes a chosen connection unstable with `params` (a connection module may define
    stability_problems(params) -> list of lines)."""
    return [f"{problem}; pass --allow-unstable to run it anyway"
            for c in connections
            for problem in getattr(CONNECTIONS[c], "stability_problems", lambda _: [])(params)]


def _list() -> None:
    print("cases:")
    for case in CASES.values():
        print(f"  {case.name:12s} {case.description} ({case.paper_reference})")
    print("connections:", ", ".join(CONNECTIONS), "(or all)")
    print("parameters (override with --params FILE or --set NAME=VALUE; 'params' prints them as TOML):")
    for p in PARAMETERS.values():
        value = ",".join(str(v) for v in p.value) if isinstance(p.value, tuple) else p.value
        print(f"  {p.name:30s} = {value!s:22s} [{p.unit}]  {p.source}")


def _run_connection(case, connection, params, folder: Path, overwrite: bool) -> None:
    """One run, staged: its folder appears only when complete, summary.json written last."""
    print(f"[{case.name}/{connection}] simulating {case.duration(params):g} s ...", flush=True)
    with outputs.staged_folder(folder, overwrite) as staging:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            result = simulate.run(case, connection, params, sensor_dir=staging / "sensors", progress=True,
                                  solution_file=staging / outputs.SOLUTION_FILE)
        for warning in caught:
            print(f"[{case.name}/{connection}] warning: {warning.message}", file=sys.stderr)
        title = f"{case.name}: {connection}"
        plots.spacecraft_attitude({connection: staging}, staging / "plots" / "spacecraft_attitude.png", title)
        plots.camera_attitude_error({connection: staging}, staging / "plots" / "camera_attitude_error.png", title)
        outputs.write_summary(staging, case, connection, params, result)
    m = result.metrics
    drift = (f", momentum drift L {m['angular_momentum_drift']:.1e}, P {m['linear_momentum_drift']:.1e}"
             if "angular_momentum_drift" in m else "")
    print(f"[{case.name}/{connection}] done in {result.wall_time_s:.1f} s wall: camera attitude error "
          f"max {m['camera_attitude_error_max_deg']:.3e} deg{drift} -> {folder}")


def _aftermath(folder: Path, kept: list) -> str:
    """What a stopped run leaves behind: nothing of its own; an earlier run in its folder and
    the runs this command finished are kept."""
    earlier = f" ({folder} still holds the earlier run, unchanged)" if folder.exists() else ""
    return (f"its unfinished run was removed{earlier}; kept from this command: "
            f"{', '.join(str(f) for f in kept) or 'nothing'}")


def _run_case(case, connections, params, out: Path, overwrite: bool) -> None:
    folders = {c: outputs.run_folder(out, case.name, c) for c in connections}
    for folder in folders.values():        # refuse before spending any time
        outputs.check_destination(folder, overwrite)
    kept = []
    for connection, folder in folders.items():
        try:
            _run_connection(case, connection, params, folder, overwrite)
        except KeyboardInterrupt:
            raise Interrupted(f"interrupted during {case.name}/{connection}: {_aftermath(folder, kept)}") from None
        except simulate.SimulationError as error:
            raise simulate.SimulationError(f"{error}; {_aftermath(folder, kept)}") from None
        kept.append(folder)
    finished = {c: outputs.run_folder(out, case.name, c) for c in CONNECTIONS
                if (outputs.run_folder(out, case.name, c) / "summary.json").exists()}
    comparison = out / case.name / "plots"
    comparison.mkdir(exist_ok=True)
    title = f"{case.name} ({case.paper_reference}): {', '.join(finished)}"
    plots.spacecraft_attitude(finished, comparison / "spacecraft_attitude.png", title)
    plots.camera_attitude_error(finished, comparison / "camera_attitude_error.png", title)
    print(f"[{case.name}] comparison plots -> {comparison}")


def _paper(params, out: Path, overwrite: bool, publish, argv) -> None:
    """Run what is missing of every case and connection (finished runs with the same parameters
    are reused, so an interrupted reproduction resumes), then write the report."""
    pending = {}
    for case in CASES.values():
        for connection in CONNECTIONS:
            folder = outputs.run_folder(out, case.name, connection)
            if not overwrite and outputs.finished_with(folder, params):
                print(f"[{case.name}/{connection}] reusing {folder}")
            elif not overwrite and folder.exists():    # refuse before spending any time
                raise outputs.OutputError(
                    f"{folder} holds a run made with other parameters (or unfinished); pass "
                    "--overwrite to rerun it or --out DIR to write elsewhere")
            else:
                pending.setdefault(case, []).append(connection)
    for case, connections in pending.items():
        _run_case(case, connections, params, out, overwrite)
    path = report.build(out, params, "python -m runs " + " ".join(argv))
    print(f"report -> {path}")
    if publish is not None:
        print(f"report copied -> {report.publish(out, publish)}")


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        _check_command(argv)
        args = _parser().parse_args(argv)
        if args.command in replay.COMMANDS:
            return replay.main(args)
        if args.command in (None, "list"):
            _list()
            return 0
        if args.command == "sweep":
            _sweep(args, argv)
            return 0
        params = _params(args)
        if args.command == "params":
            print(to_toml(params), end="")
            return 0
        if args.command == "studies":
            _studies(params, args, argv)
            return 0
        if args.command == "bench":
            if args.repeat < 1:
                raise UsageError(f"--repeat {args.repeat}: give at least 1 run per row")
            return bench.main(params, _connections(args.connection), args.repeat)
        connections = list(CONNECTIONS) if args.command == "paper" else _connections(args.connection)
        refused = _parameter_problems(connections, params)
        if refused:
            raise ParameterError("\n".join(refused))
        if not args.allow_unstable:
            unstable = _stability_problems(connections, params)
            if unstable:
                raise ParameterError("\n".join(unstable))
        if args.command == "paper":
            _paper(params, args.out, args.overwrite, args.publish, argv)
        else:
            _run_case(CASES[args.command], connections, params, args.out, args.overwrite)
    except (ParameterError, UsageError, outputs.OutputError, sweep.SweepError) as error:
        for line in str(error).splitlines():
            print(f"error: {line}", file=sys.stderr)
        return 2
    except OSError as error:        # e.g. --out names a file, or a folder that cannot be created
        print(f"error: cannot write the results: {error}", file=sys.stderr)
        return 2
    except simulate.SimulationError as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as interrupt:
        print(str(interrupt) or "interrupted: run folders completed before it are kept", file=sys.stderr)
        return 130
    return 0
