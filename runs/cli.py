"""Command line: `python -m runs list | <case> --connection C [--out DIR] [--set NAME=VALUE ...]`."""
from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

from joints import CONNECTIONS
from models.parameters import PARAMETERS, ParameterError, parse_assignments, resolve
from runs import outputs, plots, simulate
from runs.cases import CASES


class UsageError(ValueError):
    """Bad command-line input; reported as one line, exit code 2."""


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m runs", description=__doc__)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.add_parser("list", help="list cases, connections and parameters")
    for case in CASES.values():
        p = sub.add_parser(case.name, help=f"{case.description} ({case.paper_reference})")
        p.add_argument("--connection", default="all",
                       help=f"{' | '.join(CONNECTIONS)} | all (default: all)")
        p.add_argument("--out", type=Path, default=Path("results"), help="output folder (default: results)")
        p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                       help="override a parameter (repeatable); see 'python -m runs list'")
        p.add_argument("--overwrite", action="store_true", help="replace existing run folders")
    return parser




def _connections(choice: str) -> list[str]:
    if choice == "all":
        return list(CONNECTIONS)
    if choice not in CONNECTIONS:
        raise UsageError(f"unknown connection '{choice}'; choose one of {', '.join(CONNECTIONS)} or all")
    return [choice]


def _list() -> None:
    print("cases:")
    for case in CASES.values():
        print(f"  {case.name:12s} {case.description} ({case.paper_reference})")
    print("connections:", ", ".join(CONNECTIONS), "(or all)")
    print("parameters (override with --set NAME=VALUE):")
    for p in PARAMETERS.values():
        value = ",".join(str(v) for v in p.value) if isinstance(p.value, tuple) else p.value
        print(f"  {p.name:30s} = {value!s:22s} [{p.unit}]  {p.source}")


def _run_case(case, connections, params, out: Path, overwrite: bool) -> None:
    folders = {c: outputs.run_folder(out, case.name, c) for c in connections}
    for folder in folders.values():        # refuse before spending any time
        outputs.check_destination(folder, overwrite)
    for connection, folder in folders.items():
        print(f"[{case.name}/{connection}] simulating {params[case.duration_parameter]:g} s ...", flush=True)
        with outputs.staged_folder(folder, overwrite) as staging:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                result = simulate.run(case, connection, params, sensor_dir=staging / "sensors", progress=True)
            for warning in caught:
                print(f"[{case.name}/{connection}] warning: {warning.message}", file=sys.stderr)
            outputs.write_summary(staging, case, connection, params, result)
            title = f"{case.name}: {connection}"
            plots.spacecraft_attitude({connection: staging}, staging / "plots" / "spacecraft_attitude.png", title)
            plots.camera_attitude_error({connection: staging}, staging / "plots" / "camera_attitude_error.png", title)
        m = result.metrics
        print(f"[{case.name}/{connection}] done in {result.wall_time_s:.1f} s wall: camera attitude error "
              f"max {m['camera_attitude_error_max_deg']:.3e} deg, momentum drift "
              f"L {m['angular_momentum_drift']:.1e}, P {m['linear_momentum_drift']:.1e} -> {folder}")
    finished = {c: outputs.run_folder(out, case.name, c) for c in CONNECTIONS
                if (outputs.run_folder(out, case.name, c) / "summary.json").exists()}
    comparison = out / case.name / "plots"
    comparison.mkdir(exist_ok=True)
    title = f"{case.name} ({case.paper_reference}): {', '.join(finished)}"
    plots.spacecraft_attitude(finished, comparison / "spacecraft_attitude.png", title)
    plots.camera_attitude_error(finished, comparison / "camera_attitude_error.png", title)
    print(f"[{case.name}] comparison plots -> {comparison}")


def main(argv=None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        if args.command in (None, "list"):
            _list()
            return 0
        params = resolve(parse_assignments(args.set))
        _run_case(CASES[args.command], _connections(args.connection), params, args.out, args.overwrite)
    except (ParameterError, UsageError, outputs.OutputError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except simulate.SimulationError as error:
        print(f"error: {error}; no run folder was written for it", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("interrupted: the unfinished run was removed; finished runs are kept", file=sys.stderr)
        return 130
    return 0
