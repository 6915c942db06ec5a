"""Parameter sweeps: a grid of parameter values, each point a run of one case with one
connection, run through Exudyn's exudyn.processing.ParameterVariation: in this process
(1 worker), on a multiprocessing pool (--workers N), or on the ranks of an MPI job across
machines (--mpi, started as `mpiexec -n K python -m mpi4py.futures -m runs sweep ...`: rank 0
runs the command, the other K-1 ranks run points).

Per-point completion: ParameterVariation collects the values in grid order and returns them at
the end (its resultsFile is written from that ordered stream, in its own format), so a point
finished while an earlier one still runs would be lost to an interruption. Each point therefore
appends its own row to <folder>/table.csv from the process that ran it (runs/table.py). With
--resume the indices already in the table go to the points as functionData, and those return
at once, so only the missing points run.

A point's status: ok; unstable (reached the end although the closed loop is unstable under
mag_sign, so its numbers describe a bearing that cannot exist); diverged (unstable, and the
solver stopped); failed (the solver stopped, or the model could not be built, on a stable point);
refused (a value is not physical, e.g. a clearance <= 0). A sweep runs unstable points rather
than refusing them (the CLI's --allow-unstable), so that a study shows where stability ends."""
from __future__ import annotations

import difflib
import json
import math
import os
import shutil
import socket
import tempfile
import time
import tomllib
import warnings
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np
from exudyn.processing import ParameterVariation

from joints import CONNECTIONS
from models.parameters import PARAMETERS, ParameterError, check_names, parse_table, resolve
from runs import outputs, plots, table
from runs.cases import CASES
from runs.metrics import ARCSEC_PER_DEG
from runs.simulate import SimulationError, run

TABLE, SPEC, PLOTS = "table.csv", "sweep.json", "plots"
DEFAULT_METRIC = "camera_attitude_error_max_deg"
POINTING_REQUIREMENT_ARCSEC = 1.0   # the question: which gains keep the error under 1 arcsec
_AXIS_FORMS = "write NAME=START:STOP:N, NAME=START:STOP:N:log or NAME=V1,V2,..."


class SweepError(ValueError):
    """The sweep cannot run as asked; the message says what to do (one line, exit code 2)."""


@dataclass(frozen=True)
class Axis:
    """One swept parameter and its values in grid order; `log`: geometric spacing."""
    name: str
    values: tuple
    log: bool = False


def _number(value, where: str) -> float:
    try:
        number = float(value) if not isinstance(value, bool) else math.nan
    except (TypeError, ValueError):
        number = math.nan
    if not math.isfinite(number):
        raise ParameterError(f"{where}: '{value}' is not a finite number; {_AXIS_FORMS}")
    return number


def parse_axis(name: str, spec, where: str) -> Axis:
    """The axis NAME = `spec`: 'START:STOP:N' (N values, linear), 'START:STOP:N:log'
    (geometric) or a list of values ('V1,V2,...' or a TOML array)."""
    check_names([name], f"{where}: ")
    default = PARAMETERS[name].value
    if type(default) not in (int, float):
        raise ParameterError(f"{where}: {name} is not a number ({PARAMETERS[name].unit}, default "
                             f"{default!r}); sweep numbers only and run one sweep per value of {name}")
    log = False
    if isinstance(spec, str) and ":" in spec:
        parts = [part.strip() for part in spec.split(":")]
        log = parts[3:] == ["log"]
        if len(parts) not in (3, 4) or (len(parts) == 4 and not log):
            raise ParameterError(f"{where}: {_AXIS_FORMS}")
        start, stop = (_number(part, where) for part in parts[:2])
        if not parts[2].isdigit() or int(parts[2]) < 1:
            raise ParameterError(f"{where}: N = '{parts[2]}' must be a whole number >= 1")
        if log and not (start > 0 and stop > 0):
            raise ParameterError(f"{where}: a log axis needs START > 0 and STOP > 0")
        values = (np.geomspace if log else np.linspace)(start, stop, int(parts[2])).tolist()
    else:
        items = spec.split(",") if isinstance(spec, str) else spec
        values = [_number(item, where) for item in (items if isinstance(items, list) else [items])]
    if not values:
        raise ParameterError(f"{where}: no values; {_AXIS_FORMS}")
    if isinstance(default, int):
        if any(v != round(v) for v in values):
            raise ParameterError(f"{where}: {name} is a whole number; these values are not: "
                                 f"{', '.join(f'{v:g}' for v in values if v != round(v))}")
        values = [int(round(v)) for v in values]
    return Axis(name, tuple(values), log)


def parse_axes(items, where: str = "--vary") -> list[Axis]:
    """Axes from ['NAME=SPEC', ...] (the CLI's --vary), in the order given: the first varies
    slowest in the grid."""
    axes = []
    for item in items:
        name, sep, spec = item.partition("=")
        if not sep:
            raise ParameterError(f"{where} {item}: {_AXIS_FORMS}")
        axes.append(parse_axis(name.strip(), spec.strip(), f"{where} {item}"))
    return axes


_FILE_KEYS = {"case": str, "connection": str, "vary": dict, "workers": int, "out": str, "metric": str}


def parse_file(text: str, source: str) -> tuple[dict, dict]:
    """A parameter file (--params) that may hold a [sweep] table of case, connection, workers,
    out, metric and [sweep.vary] NAME = "START:STOP:N[:log]" or [V1, V2, ...]: (parameter
    overrides, sweep options with `vary` as axes)."""
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ParameterError(f"{source}: malformed TOML: {error}") from None
    options = document.pop("sweep", {})
    if not isinstance(options, dict):
        raise ParameterError(f"{source}: sweep = {options!r}: write the sweep as a table, [sweep]")
    problems = []
    for key, value in options.items():
        kind = _FILE_KEYS.get(key)
        if kind is None:
            near = difflib.get_close_matches(key, _FILE_KEYS, n=1)
            problems.append(f"{source}: [sweep] {key}: unknown key" + (f"; did you mean '{near[0]}'?" if near
                            else f"; the keys are {', '.join(_FILE_KEYS)}"))
        elif not isinstance(value, kind) or isinstance(value, bool):
            problems.append(f"{source}: [sweep] {key} = {value!r}: expected {'a table' if kind is dict else kind.__name__}")
    if problems:
        raise ParameterError("\n".join(problems))
    axes = [parse_axis(name, spec, f"{source}: [sweep.vary] {name}") for name, spec in options.get("vary", {}).items()]
    return parse_table(document, source), {**options, "vary": axes}


@dataclass(frozen=True)
class Sweep:
    """A grid of runs: every combination of the axes' values (the first axis slowest), each
    point one run of `case` with `connection` and `params` with the point's values."""
    case: str
    connection: str
    axes: tuple
    params: Mapping          # every parameter's value; a swept one's is replaced per point
    metric: str = DEFAULT_METRIC

    def __post_init__(self):
        names = [axis.name for axis in self.axes]
        if not names:
            raise SweepError("a sweep needs at least one --vary NAME=START:STOP:N")
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise SweepError(f"--vary names {', '.join(twice)} more than once")

    @property
    def size(self) -> int:
        return math.prod(len(axis.values) for axis in self.axes)

    def identity(self) -> dict:
        """What makes two sweeps the same grid of runs (kept in sweep.json, checked by --resume)."""
        return json.loads(json.dumps({
            "case": self.case, "connection": self.connection,
            "axes": [{"name": a.name, "values": list(a.values), "log": a.log} for a in self.axes],
            "parameters": dict(self.params)}))


def evaluate(case: str, connection: str, overrides: Mapping) -> dict:
    """One point's columns: status, wall time, worker, the run's metrics (a list spread over
    NAME_0, NAME_1, ...) and notes (why it is not ok, and the run's warnings)."""
    start = time.perf_counter()
    worker = f"{socket.gethostname()}:{os.getpid()}"
    try:
        params = resolve(overrides)
    except ParameterError as error:
        return {"status": "refused", "wall_time_s": 0.0, "worker": worker,
                "notes": " | ".join(str(error).splitlines())}
    unstable = getattr(CONNECTIONS[connection], "stability_problems", lambda _: [])(params)
    metrics, stopped = {}, []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            metrics = run(CASES[case], connection, params).metrics
        except SimulationError as error:
            stopped = [str(error)]
        except Exception as error:   # a model this point cannot build must not stop the other points
            stopped = [f"{type(error).__name__}: {error}"]
    status = ("diverged" if unstable else "failed") if stopped else ("unstable" if unstable else "ok")
    flat = {}
    for name, value in metrics.items():
        flat.update({f"{name}_{i}": v for i, v in enumerate(value)} if isinstance(value, list) else {name: value})
    notes = [*unstable, *stopped, *(f"warning: {w.message}" for w in caught)]
    return {"status": status, "wall_time_s": round(time.perf_counter() - start, 3), "worker": worker,
            **flat, "notes": " | ".join(notes).replace("\n", " ")}      # one line a row


def run_point(point: dict):
    """ParameterVariation's parameter function: run the grid point `point` unless the table
    holds it and append its row there; returns the row (None for a point already done)."""
    job = point["functionData"]
    index = point["computationIndex"]
    if index in job["done"]:
        return None
    values = {name: point[name] for name in job["names"]}
    row = {"index": index, **values, **evaluate(job["case"], job["connection"], {**job["parameters"], **values})}
    table.append(Path(job["table"]), row)
    shown = ", ".join(f"{name} = {value:g}" for name, value in values.items())
    print(f"[sweep] point {index + 1}/{job['size']} ({shown}): {row['status']} in {row['wall_time_s']:.2f} s",
          flush=True)
    return row


def mpi_workers() -> int:
    """The ranks that run points: all but rank 0 of the `python -m mpi4py.futures` job."""
    try:
        from mpi4py import MPI
    except ImportError:
        raise SweepError("--mpi needs mpi4py and an MPI library: pip install -e '.[mpi]' (both from PyPI)") from None
    world = MPI.COMM_WORLD
    if world.Get_size() < 2 or world.Get_rank() != 0:
        raise SweepError("--mpi: start the sweep as 'mpiexec -n K python -m mpi4py.futures -m runs sweep ... "
                         "--mpi' (rank 0 runs the command, the other K-1 ranks run points)")
    return world.Get_size() - 1


def _difference(stored: dict, asked: dict) -> str:
    for key in ("case", "connection", "axes"):
        if stored.get(key) != asked[key]:
            return f"its {key} differ" if key == "axes" else f"its {key} is {stored.get(key)!r}, not {asked[key]!r}"
    before, now = stored.get("parameters", {}), asked["parameters"]
    names = [n + (" (new here)" if n not in before else "") for n in now if before.get(n) != now[n]]
    names += [f"{n} (gone here)" for n in before if n not in now]
    return f"parameters differ: {', '.join(names[:3])}{' ...' if len(names) > 3 else ''}"


def _prepare(folder: Path, sweep: Sweep, resume: bool, overwrite: bool, command: str) -> None:
    """Check that `folder` may take this sweep (a new folder, the same sweep with --resume, or
    any sweep with --overwrite) and write its sweep.json."""
    spec = folder / SPEC
    if spec.exists():
        stored = json.loads(spec.read_text())["grid"]
        if not overwrite and not resume:
            done = len(table.finished(folder / TABLE))
            raise outputs.OutputError(f"{folder} already holds a sweep ({done} of {sweep.size} points done); "
                                      "pass --resume to run the missing points, --overwrite to start again "
                                      "or --out DIR to write elsewhere")
        if not overwrite:
            if stored != sweep.identity():
                raise SweepError(f"{folder} holds another sweep ({_difference(stored, sweep.identity())}); "
                                 "pass --overwrite to replace it or --out DIR to write elsewhere")
            return
        for name in (TABLE, f".{TABLE}.lock", SPEC):
            (folder / name).unlink(missing_ok=True)
        shutil.rmtree(folder / PLOTS, ignore_errors=True)
    elif folder.exists() and any(folder.iterdir()):
        raise outputs.OutputError(f"{folder} is not a sweep folder (it has files but no {SPEC}); "
                                  "choose another --out")
    folder.mkdir(parents=True, exist_ok=True)
    staging = folder / f".{SPEC}.incomplete"
    staging.write_text(json.dumps({"grid": sweep.identity(), "command": command,
                                   "versions": outputs.versions()}, indent=1) + "\n")
    os.replace(staging, spec)


def run_sweep(sweep: Sweep, folder: Path, workers: int = 1, mpi: bool = False, resume: bool = False,
              overwrite: bool = False, command: str = "") -> list[dict]:
    """Run the points of `sweep` that `folder`/table.csv lacks, through ParameterVariation on
    `workers` processes (or the MPI ranks, with `mpi`); returns the table's rows in grid order."""
    workers = mpi_workers() if mpi else workers
    folder = Path(folder)
    _prepare(folder, sweep, resume, overwrite, command)
    path = folder / TABLE
    done = frozenset(table.finished(path))
    print(f"[sweep] {folder}: running {sweep.size - len(done)} of {sweep.size} points on {workers} "
          f"{'MPI ' if mpi else ''}worker{'s' * (workers != 1)}", flush=True)
    start = time.perf_counter()
    try:
        if len(done) < sweep.size:
            ParameterVariation(
                parameterFunction=run_point, parameters={a.name: list(a.values) for a in sweep.axes},
                addComputationIndex=True, useMultiProcessing=mpi or workers > 1, numberOfThreads=workers,
                useMPI=mpi, showProgress=False,
                parameterFunctionData={"case": sweep.case, "connection": sweep.connection,
                                       "parameters": dict(sweep.params), "names": [a.name for a in sweep.axes],
                                       "table": str(path), "done": done, "size": sweep.size})
    except KeyboardInterrupt:
        raise KeyboardInterrupt(f"interrupted: {len(table.finished(path))} of {sweep.size} points are in "
                                f"{path}; rerun with --resume to run the rest") from None
    rows = table.finished(path)
    counts = ", ".join(f"{n} {status}" for status, n in Counter(r["status"] for r in rows.values()).items())
    missing = sweep.size - len(rows)
    print(f"[sweep] {len(rows)} of {sweep.size} points in {path} ({counts}); this command "
          f"{time.perf_counter() - start:.1f} s wall"
          + (f"; {missing} missing (a worker stopped): --resume runs them" if missing else ""), flush=True)
    return [rows[i] for i in sorted(rows)]


def _label(axis: Axis) -> str:
    unit = PARAMETERS[axis.name].unit
    return axis.name if unit == "-" else f"{axis.name} [{unit}]"


def _log_axis(axis: Axis) -> bool:
    positive = min(axis.values) > 0
    return axis.log or (positive and max(axis.values) >= 10 * min(axis.values))


def thresholds(metric: str) -> list[tuple[str, float]]:
    """The pointing requirement in the metric's unit, for camera attitude and pointing errors."""
    if not metric.startswith(("camera_attitude_error", "camera_pointing_error")):
        return []
    scale = {"_deg": 1.0 / ARCSEC_PER_DEG, "_arcsec": 1.0}
    unit = next((u for u in scale if metric.endswith(u)), None)
    return [(f"{POINTING_REQUIREMENT_ARCSEC:g} arcsec", POINTING_REQUIREMENT_ARCSEC * scale[unit])] if unit else []


def plot(sweep: Sweep, rows, folder: Path, references: Mapping | None = None) -> list[Path]:
    """`folder`/plots/: the metric versus each swept parameter (one curve per combination of the
    others) and, for a two-parameter sweep, a contour over both; `references` maps an axis name
    (or 'contour') to (label, xs, ys) curves drawn with it. Written complete or not at all."""
    references = references or {}
    if rows and not any(sweep.metric in r for r in rows):
        columns = sorted({c for r in rows for c in r} - {"index", "status", "notes", "worker"})
        raise SweepError(f"--metric {sweep.metric}: not a column of the table; choose one of {', '.join(columns)}")
    staging = Path(tempfile.mkdtemp(prefix=f".{PLOTS}.incomplete-", dir=folder))
    title = f"{sweep.case} / {sweep.connection}: {sweep.metric}"
    made = []
    try:
        for axis in sweep.axes:
            others = [a.name for a in sweep.axes if a is not axis]
            made.append(plots.sweep_curves(rows, axis.name, others, sweep.metric,
                                           staging / f"{sweep.metric}_vs_{axis.name}.png", title, _log_axis(axis),
                                           _label(axis), thresholds(sweep.metric), references.get(axis.name, ())))
        if len(sweep.axes) == 2:
            x, y = sweep.axes
            made.append(plots.sweep_contour(rows, x.name, y.name, sweep.metric, staging / f"{sweep.metric}_contour.png",
                                            title, _log_axis(x), _log_axis(y), _label(x), _label(y),
                                            thresholds(sweep.metric), references.get("contour", ())))
        outputs.move_into_place(staging, folder / PLOTS)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return [folder / PLOTS / p.name for p in made]
