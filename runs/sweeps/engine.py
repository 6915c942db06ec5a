"""Running a sweep: a grid of parameter values, each point a run of one case with one
connection, run through Exudyn's exudyn.processing.ParameterVariation: in this process
(1 worker), on a multiprocessing pool (--workers N), or on the ranks of an MPI job across
machines (--mpi, started as `mpiexec -n K python -m mpi4py.futures -m runs sweep ...`: rank 0
runs the command, the other K-1 ranks run points).

Per-point completion: ParameterVariation collects the values in grid order and returns them at
the end (its resultsFile is written from that ordered stream, in its own format), so a point
finished while an earlier one still runs would be lost to an interruption. Each point therefore
appends its own row to <folder>/table.csv from the process that ran it (runs/sweeps/table.py). With
--resume the indices already in the table go to the points as functionData, and those return
at once, so only the missing points run.

A point's status: ok; unstable (reached the end although the closed loop is unstable under
mag_sign, so its numbers describe a bearing that cannot exist); diverged (unstable, and the
solver stopped); failed (the solver stopped, or the model could not be built, on a stable point);
refused (a value is not physical, e.g. a clearance <= 0, or the point cannot run:
runs.core.specification.specify; a command whose fixed settings can never run is refused
before any point, runs.api.check_grid). A sweep runs unstable points rather than refusing them (the CLI's
--allow-unstable), so that a study shows where stability ends."""
from __future__ import annotations

import json
import os
import shutil
import socket
import time
import warnings
from collections import Counter
from pathlib import Path
from typing import Mapping

from models.parameters import ParameterError, resolve
from runs.core import outputs
from runs.core.cases import CASES
from runs.core.errors import SimulationError
from runs.core.simulate import run_spec
from runs.core.specification import specify
from runs.sweeps import table
from runs.sweeps.spec import Sweep, SweepError

TABLE, SPEC, PLOTS = "table.csv", "sweep.json", "plots"
POINTING_REQUIREMENT_ARCSEC = 1.0   # the studies' question: which designs keep the error under 1 arcsec


def evaluate(case: str, connection: str, overrides: Mapping) -> dict:
    """One point's columns: status, wall time, worker, the simulated time at which the solver
    stopped (empty if it did not), the run's metrics (a list spread over NAME_0, NAME_1, ...,
    a mapping over NAME_KEY) and notes (why it is not ok, and the run's warnings)."""
    start = time.perf_counter()
    worker = f"{socket.gethostname()}:{os.getpid()}"
    try:
        spec = specify(CASES[case], connection, resolve(overrides), allow_unstable=True)
    except ParameterError as error:
        return {"status": "refused", "wall_time_s": 0.0, "worker": worker,
                "notes": " | ".join(str(error).splitlines())}
    unstable = spec.unstable
    metrics, stopped, stopped_at = {}, [], None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            metrics = run_spec(spec).metrics
        except SimulationError as error:
            stopped, stopped_at = [str(error)], error.stop_time
        except Exception as error:   # a model this point cannot build must not stop the other points
            stopped = [f"{type(error).__name__}: {error}"]
    status = ("diverged" if unstable else "failed") if stopped else ("unstable" if unstable else "ok")
    flat = {}
    for name, value in metrics.items():
        parts = (enumerate(value) if isinstance(value, list) else value.items() if isinstance(value, dict)
                 else None)
        flat.update({f"{name}_{key}": v for key, v in parts} if parts is not None else {name: value})
    notes = [*unstable, *stopped, *(f"warning: {w.message}" for w in caught)]
    return {"status": status, "wall_time_s": round(time.perf_counter() - start, 3), "worker": worker,
            "stopped_at_s": stopped_at, **flat, "notes": " | ".join(notes).replace("\n", " ")}   # one line a row


def run_point(point: dict):
    """ParameterVariation's parameter function: run the grid point `point` unless the table
    holds it and append its row there; returns the row (None for a point already done). The
    job's `values` gives the point's own columns and overrides (spec.AxisValues for a grid,
    ensemble.SampleDraws for an ensemble's seeded sample)."""
    job = point["functionData"]
    index = point["computationIndex"]
    if index in job["done"]:
        return None
    columns, overrides, shown = job["values"](point)
    row = {"index": index, **columns,
           **evaluate(job["case"], job["connection"], {**job["parameters"], **overrides})}
    table.append(Path(job["table"]), row)
    print(f"[{job['label']}] point {index + 1}/{job['size']} ({shown}): {row['status']} in "
          f"{row['wall_time_s']:.2f} s", flush=True)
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


def run_on_pool(function, parameters: Mapping, data: Mapping, workers: int, mpi: bool = False) -> list:
    """`function` on every point of the grid `parameters` (name -> values, the first varying
    slowest) through ParameterVariation: each call gets the point's values, its
    computationIndex and `data` as functionData. In this process for 1 worker, else on a
    multiprocessing pool of `workers` (or, with `mpi`, the MPI job's ranks), handing out the
    points one at a time in grid order; returns the values in grid order. The panel of the
    job's "parameters" is loaded here first, so that forked workers inherit it instead of
    loading it each (0.4 s)."""
    from exudyn.processing import ParameterVariation

    if "parameters" in data and data["parameters"]["panel_model"] == "ffrf":
        from models.panel import reduced_panel
        from models.satellite import bus_node_position

        reduced_panel(data["parameters"], reference_origin=bus_node_position(data["parameters"]))
    return ParameterVariation(parameterFunction=function, parameters=dict(parameters), addComputationIndex=True,
                              useMultiProcessing=mpi or workers > 1, numberOfThreads=workers, useMPI=mpi,
                              showProgress=False, parameterFunctionData=dict(data))[1]


def _difference(stored: dict, asked: dict) -> str:
    for key in (k for k in asked if k not in ("parameters", "code")):   # case, connection, axes, ...
        if stored.get(key) != asked[key]:
            plural = isinstance(asked[key], list)
            return f"its {key} differ" if plural else f"its {key} is {stored.get(key)!r}, not {asked[key]!r}"
    if stored.get("code") != asked["code"]:
        return "it was run with other model code or library versions"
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
              overwrite: bool = False, command: str = "", label: str = "sweep") -> list[dict]:
    """Run the points of `sweep` that `folder`/table.csv lacks, through ParameterVariation on
    `workers` processes (or the MPI ranks, with `mpi`); returns the table's rows in grid order.
    `sweep` is a Sweep or anything with its size, identity(), variation() and point_values()
    (runs.sweeps.ensemble.Ensemble); `label` starts the progress lines."""
    workers = mpi_workers() if mpi else workers
    folder = Path(folder)
    _prepare(folder, sweep, resume, overwrite, command)
    path = folder / TABLE
    done = frozenset(table.finished(path))
    print(f"[{label}] {folder}: running {sweep.size - len(done)} of {sweep.size} points on {workers} "
          f"{'MPI ' if mpi else ''}worker{'s' * (workers != 1)}", flush=True)
    start = time.perf_counter()
    try:
        if len(done) < sweep.size:
            run_on_pool(run_point, sweep.variation(),
                        {"case": sweep.case, "connection": sweep.connection, "parameters": dict(sweep.params),
                         "values": sweep.point_values(), "label": label, "table": str(path), "done": done,
                         "size": sweep.size}, workers, mpi)
    except KeyboardInterrupt:
        raise KeyboardInterrupt(f"interrupted: {len(table.finished(path))} of {sweep.size} points are in "
                                f"{path}; rerun with --resume to run the rest") from None
    rows = table.finished(path)
    counts = ", ".join(f"{n} {status}" for status, n in Counter(r["status"] for r in rows.values()).items())
    missing = sweep.size - len(rows)
    print(f"[{label}] {len(rows)} of {sweep.size} points in {path} ({counts}); this command "
          f"{time.perf_counter() - start:.1f} s wall"
          + (f"; {missing} missing (a worker stopped): --resume runs them" if missing else ""), flush=True)
    return [rows[i] for i in sorted(rows)]
