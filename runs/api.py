"""The Python API: one case to memory or to a run folder, the paper job, sweeps and the studies.

    from runs.api import run_case
    result = run_case("free", "magnetic", free_duration=1.0)
    print(result.metrics["camera_attitude_error_max_deg"])

Parameters are given as a mapping (`params`, e.g. from models.parameters.parse_toml) and/or as
keyword overrides; both are resolved against the defaults (models.parameters.resolve), so a
bad name or value raises ParameterError with one line per problem. The command line
(runs.cli) only parses its arguments and calls these functions."""
from __future__ import annotations

import difflib
import functools
import os
import sys
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Mapping, Sequence

from joints import CONNECTIONS
from models.parameters import ParameterError, resolve
from runs.core import outputs
from runs.core.cases import CASES, expected_cost
from runs.core.errors import SimulationError
from runs.core.phases import job_phase, phase
from runs.core.specification import RunSpec, checked, run_problems, specify
from runs.sweeps.spec import DEFAULT_METRIC, Axis, Sweep, parse_axes

if TYPE_CHECKING:
    from runs.core.simulate import RunResult


class UsageError(ValueError):
    """A case, connection or option that does not exist or cannot be combined; the message
    says what to choose instead."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a run; the message says what was removed and what was kept."""


def _suggestion(name: str, names) -> str:
    near = difflib.get_close_matches(str(name), list(names), n=1)
    return f"; did you mean '{near[0]}'?" if near else "."


def case_named(name: str):
    if name not in CASES:
        raise UsageError(f"unknown case '{name}'{_suggestion(name, CASES)} Cases: {', '.join(CASES)}")
    return CASES[name]


def connections_named(choice: str | Sequence[str], case=None) -> list[str]:
    """Connection names from one name, 'all', or a list of names; unknown ones are refused, and
    so are those `case` (a Case) does not run with ('all' means those it does)."""
    allowed = list(CONNECTIONS) if case is None or case.connections is None else list(case.connections)
    names = allowed if choice == "all" else [choice] if isinstance(choice, str) else list(choice)
    for name in names:
        if name not in CONNECTIONS:
            raise UsageError(f"unknown connection '{name}'{_suggestion(name, CONNECTIONS)} "
                             f"Choose one of {', '.join(CONNECTIONS)} or all")
        if name not in allowed:
            raise UsageError(f"case {case.name} runs with {', '.join(allowed)} only, not with {name}")
    return names


def parameters(params: Mapping | None = None, **overrides) -> Mapping:
    """Every parameter's value: the defaults, then `params`, then `overrides`."""
    return resolve({**(params or {}), **overrides})


def check_grid(grid) -> None:
    """Refuse, as one ParameterError, a sweep or an ensemble (`grid`: its case, connection,
    params and point_overrides()) whose fixed settings can never run: the problems every one of
    its points has, or, where no point can run, the first point's. A point's own value that is not
    physical is that point's refusal, recorded in its row; a sweep runs unstable points
    (runs.sweeps.engine)."""
    case = CASES[grid.case]
    per_point = []
    for overrides in grid.point_overrides():
        try:
            per_point.append(run_problems(case, grid.connection, resolve({**grid.params, **overrides}))[0])
        except ParameterError as error:
            per_point.append(str(error).splitlines())
    common = [p for p in per_point[0] if all(p in problems for problems in per_point[1:])]
    if common:
        raise ParameterError("\n".join(common))
    if all(per_point):
        raise ParameterError(f"none of the {len(per_point)} points can run; the first: " + "; ".join(per_point[0]))


def _say(verbose: bool, text: str, **kwargs) -> None:
    if verbose:
        print(text, flush=True, **kwargs)


def run_case(case: str, connection: str, params: Mapping | None = None, out: Path | str | None = None,
             overwrite: bool = False, allow_unstable: bool = False, plots: bool = True,
             verbose: bool = False, **overrides) -> RunResult:
    """Simulate `case` with `connection`. Without `out` nothing is written; with it the run
    folder <out>/<case>/<connection>/ is written as the command line writes it (staged: it
    appears only when complete; an existing one is replaced only with `overwrite`), with
    `plots` unless asked not to. `verbose` prints progress and the result line."""
    connections_named(connection, case_named(case))
    spec = specify(CASES[case], connection, parameters(params, **overrides), allow_unstable)
    from runs.core import simulate   # Exudyn: imported only when something runs

    if out is None:
        return simulate.run_spec(spec, progress=verbose)
    return _run_to_folder(spec, outputs.run_folder(Path(out), case, connection), overwrite, plots, verbose)


def _run_to_folder(spec: RunSpec, folder: Path, overwrite: bool, plots: bool, verbose: bool) -> RunResult:
    """One checked run, staged: its folder appears only when complete, summary.json written
    last. The plots are drawn from the run's data in memory."""
    with phase("import"):
        from runs.core import simulate

    case, connection, params = spec.case, spec.connection, spec.parameters
    label = f"[{case.name}/{connection}]"
    _say(verbose, f"{label} simulating {case.duration(params):g} s ...")
    with outputs.staged_folder(folder, overwrite) as staging:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            result = simulate.run_spec(spec, sensor_dir=staging / "sensors", progress=verbose,
                                       solution_file=staging / outputs.SOLUTION_FILE)
        for warning in caught:
            if verbose:
                print(f"{label} warning: {warning.message}", file=sys.stderr)
            else:
                warnings.warn(str(warning.message), stacklevel=3)
        if plots:
            _plot_runs({connection: result.sensor_data}, staging / "plots", f"{case.name}: {connection}")
            if "jitter_rms_deg" in result.metrics:     # the run has an analysis window
                with phase("plot"):
                    from runs.report import pointing_plots

                    pointing_plots.jitter_spectra({connection: result.sensor_data},
                                                  staging / "plots" / "jitter_spectrum.png",
                                                  f"{case.name}: {connection}: jitter after "
                                                  f"{case.quiet_from(params):g} s", case.quiet_from(params), params)
        with phase("write"):
            outputs.write_summary(staging, case, connection, params, result, [str(w.message) for w in caught])
    result.folder = folder
    m = result.metrics
    drift = (f", momentum drift L {m['angular_momentum_drift']:.1e}, P {m['linear_momentum_drift']:.1e}"
             if all(m.get(f"{kind}_momentum_drift") is not None for kind in ("angular", "linear")) else "")
    _say(verbose, f"{label} done in {result.wall_time_s:.1f} s wall: camera attitude error "
                  f"max {m['camera_attitude_error_max_deg']:.3e} deg{drift} -> {folder}")
    return result


def _plot_runs(runs: Mapping, folder: Path, title: str) -> Path:
    """The spacecraft attitude and camera attitude error of `runs` (connection -> sensor data or
    run folder) into `folder`."""
    with phase("plot"):
        from runs.report import plots as figures

        folder.mkdir(exist_ok=True)
        figures.spacecraft_attitude(runs, folder / "spacecraft_attitude.png", title)
        figures.camera_attitude_error(runs, folder / "camera_attitude_error.png", title)
    return folder


def _aftermath(folder: Path, kept: list) -> str:
    """What a stopped run leaves behind: nothing of its own; an earlier run in its folder and
    the runs this command finished are kept."""
    earlier = f" ({folder} still holds the earlier run, unchanged)" if folder.exists() else ""
    return (f"its unfinished run was removed{earlier}; kept from this command: "
            f"{', '.join(str(f) for f in kept) or 'nothing'}")


def run_connections(case: str, connections: str | Sequence[str], params: Mapping | None = None,
                    out: Path | str = "results", overwrite: bool = False, allow_unstable: bool = False,
                    verbose: bool = True, plots: bool = True) -> dict[str, RunResult]:
    """`case` with each of `connections` ('all', a name or names) into <out>/<case>/<connection>/,
    then (with `plots`) each run's plots and the case's comparison plots of every finished
    connection. Every destination is checked before any run starts; a failure or Ctrl-C says
    what was removed and kept."""
    spec = case_named(case)
    names, out = connections_named(connections, spec), Path(out)
    resolved = parameters(params)
    checked_runs = {c: specify(spec, c, resolved, allow_unstable) for c in names}
    folders = {c: outputs.run_folder(out, spec.name, c) for c in names}
    for folder in folders.values():        # refuse before spending any time
        outputs.check_destination(folder, overwrite)
    kept, results = [], {}
    for connection, folder in folders.items():
        try:
            results[connection] = _run_to_folder(checked_runs[connection], folder, overwrite, plots, verbose)
        except KeyboardInterrupt:
            raise Interrupted(f"interrupted during {spec.name}/{connection}: {_aftermath(folder, kept)}") from None
        except SimulationError as error:
            error.aftermath = _aftermath(folder, kept)
            raise
        kept.append(folder)
    if plots:
        _say(verbose, f"[{spec.name}] comparison plots -> "
                      f"{_comparison_plots(spec, out, {c: r.sensor_data for c, r in results.items()})}")
    return results


def _comparison_plots(case, out: Path, in_memory: Mapping | None = None) -> Path:
    """<out>/<case>/plots/: every finished connection of `case`, from `in_memory` (connection ->
    sensor data) where given, else from its run folder."""
    in_memory = in_memory or {}
    finished = {c: in_memory.get(c, outputs.run_folder(out, case.name, c)) for c in CONNECTIONS
                if (outputs.run_folder(out, case.name, c) / "summary.json").exists()}
    return _plot_runs(finished, out / case.name / "plots",
                      f"{case.name} ({case.paper_reference}): {', '.join(finished)}")


def paper_connections() -> list[str]:
    return [name for name, connection in CONNECTIONS.items() if connection.in_paper]


def reproduce_paper(out: Path | str = "results", workers: int | None = None, overwrite: bool = False,
                    params: Mapping | None = None, allow_unstable: bool = False, publish: Path | str | None = None,
                    command: str = "runs.api.reproduce_paper", plots: bool = True, mpi: bool = False) -> Path:
    """Every paper-job case with every paper connection it runs with into `out`, then
    `out`/REPORT.md (returned).
    The runs go to `workers` processes (None: one per core; 1: this process; `mpi`: the ranks
    of an MPI job, as for sweeps), longest first, through the sweeps' pool
    (runs.sweeps.engine.run_on_pool); each writes its run folder as the serial job would. Then
    (with `plots`) each case's comparison plots on the same pool, and the report. Finished runs made with the
    same parameters are reused, so an interrupted job resumes; a folder holding another run is
    refused before anything runs unless `overwrite`. A run that fails does not stop the others;
    the first failure is raised after them. `publish`: also copy the report and its figures there."""
    out, resolved = Path(out), parameters(params)
    cases = [case for case in CASES.values() if case.in_paper]
    names = {case.name: [c for c in paper_connections() if case.connections is None or c in case.connections]
             for case in cases}
    for case in cases:
        for connection in names[case.name]:
            specify(case, connection, resolved, allow_unstable)
    pending = []
    for case in cases:
        for connection in names[case.name]:
            folder = outputs.run_folder(out, case.name, connection)
            if not overwrite and outputs.finished_with(folder, resolved):
                print(f"[{case.name}/{connection}] reusing {folder}", flush=True)
            elif not overwrite and folder.exists():    # refuse before spending any time
                raise outputs.OutputError(
                    f"{folder} holds a run made with other parameters (or unfinished); pass "
                    "--overwrite to rerun it or --out DIR to write elsewhere")
            else:
                pending.append((case.name, connection))
    if pending:
        _run_paper(sorted(pending, key=lambda run: -expected_cost(*run, resolved)), resolved, out, overwrite,
                   plots, workers, mpi)
    with job_phase(out, "paper", "report"):
        return build_report(out, resolved, command, publish)


def _run_paper(runs: list, params, out: Path, overwrite: bool, plots: bool, workers: int | None, mpi: bool) -> None:
    """`runs` ((case, connection) pairs) on the pool, then (with `plots`) the comparison plots
    of their cases, one case per task."""
    from runs.sweeps.engine import mpi_workers, run_on_pool

    workers = mpi_workers() if mpi else workers or os.cpu_count() or 1
    print(f"[paper] {len(runs)} runs on {workers} {'MPI ' if mpi else ''}worker{'s' * (workers != 1)}, "
          "longest first", flush=True)
    cases = list(dict.fromkeys(case for case, _ in runs))
    job = {"runs": runs, "cases": cases, "parameters": dict(params), "out": str(out), "overwrite": overwrite,
           "plots": plots}
    try:
        with job_phase(out, "paper", "runs"):
            failures = [f for f in run_on_pool(_paper_run, {"run": list(range(len(runs)))}, job, workers, mpi) if f]
        if plots:
            with job_phase(out, "paper", "comparison plots"):
                run_on_pool(_paper_comparison, {"case": list(range(len(cases)))}, job, workers, mpi)
    except KeyboardInterrupt:
        raise Interrupted(f"interrupted: the finished runs are kept in {out} (the next paper command reuses "
                          "them); unfinished ones were removed") from None
    if failures:
        kept = [str(outputs.run_folder(out, *run)) for run in runs
                if (outputs.run_folder(out, *run) / "summary.json").exists()]
        error = failures[0]
        error.aftermath = (f"{len(failures)} of {len(runs)} runs failed; their unfinished runs were removed; "
                           f"kept from this command: {', '.join(kept) or 'nothing'}")
        raise error


def _paper_comparison(point) -> None:
    """The pool's function for one case's comparison plots (run_on_pool)."""
    job = point["functionData"]
    case = CASES[job["cases"][point["case"]]]
    print(f"[{case.name}] comparison plots -> {_comparison_plots(case, Path(job['out']))}", flush=True)


def _paper_run(point) -> SimulationError | None:
    """The pool's function for one paper run (run_on_pool): its run folder, or the error that
    stopped it (returned, so that the other runs go on). reproduce_paper checked the run."""
    job = point["functionData"]
    case, connection = job["runs"][point["run"]]
    folder = outputs.run_folder(Path(job["out"]), case, connection)
    try:
        _run_to_folder(checked(CASES[case], connection, job["parameters"]), folder, job["overwrite"], job["plots"],
                       True)
    except SimulationError as error:
        print(f"error: {error}", file=sys.stderr, flush=True)
        return error
    return None


def build_report(out: Path | str, params: Mapping | None = None, command: str = "runs.api.build_report",
                 publish: Path | str | None = None) -> Path:
    """`out`/REPORT.md from what `out` holds (runs and studies); `publish`: copy it there too."""
    from runs.report import report
    from runs.tools.replay import report_stills

    path = report.build(Path(out), parameters(params), command, report_stills(Path(out), Path(out) / "figures"))
    print(f"report -> {path}", flush=True)
    if publish is not None:
        print(f"report copied -> {report.publish(Path(out), Path(publish))}", flush=True)
    return path


def sweep(case: str, connection: str, vary: Sequence[str | Axis], out: Path | str | None = None,
          params: Mapping | None = None, workers: int = 1, mpi: bool = False, resume: bool = False,
          overwrite: bool = False, metric: str = DEFAULT_METRIC, command: str = "runs.api.sweep") -> list[dict]:
    """A grid of runs of `case` with `connection`: `vary` holds axes ('NAME=START:STOP:N[:log]'
    or 'NAME=V1,V2,...', or Axis objects; the first varies slowest). Each finished point is a
    row of <out>/table.csv; then the plots. Returns the rows in grid order."""
    from runs.report.sweep_plots import plot
    from runs.sweeps.engine import run_sweep

    connections_named([connection], case_named(case))
    axes = [a for a in vary if isinstance(a, Axis)] + parse_axes([a for a in vary if not isinstance(a, Axis)])
    out = Path(out) if out is not None else Path("results", "sweeps", "-".join([case, connection,
                                                                                 *(a.name for a in axes)]))
    spec = Sweep(case, connection, tuple(axes), parameters(params), metric)
    check_grid(spec)
    rows = run_sweep(spec, out, workers, mpi, resume, overwrite, command)
    for path in plot(spec, rows, out):
        print(f"[sweep] plot -> {path}", flush=True)
    return rows


def stability(out: Path | str = "results", params: Mapping | None = None, overwrite: bool = False,
              verbose: bool = True) -> Path:
    """The magnetic bearing's linear stability review into <out>/stability/ (stability.json and
    plots: poles, per-loop sensitivity, ISO 14839-3 zones, margins, the zone-A gain study);
    returns the JSON file. Refused like a run: bad input and impossible bearings."""
    resolved = parameters(params)
    specify(CASES["free"], "magnetic", {**resolved, "mag_controller": "digital"})
    from runs.core import stability_record
    from runs.report import stability as review

    path = stability_record.write(Path(out), resolved, overwrite, review.plot_review)
    if verbose:
        import json

        for line in review.summary_lines(json.loads(path.read_text())):
            print(line)
        print(f"stability -> {path}", flush=True)
    return path


def run_studies(out: Path | str = "results", params: Mapping | None = None, workers: int = 1, mpi: bool = False,
                overwrite: bool = False, publish: Path | str | None = None,
                command: str = "runs.api.run_studies") -> Path:
    """The report's studies (runs.sweeps.studies) into `out`/studies/: the parameter sweeps,
    then the ensembles, each resumed if its folder holds the same grid or samples; the magnetic
    bearing's stability review into `out`/stability/. A point or an ensemble's control that
    the paper command already ran in `out` with these parameters takes that run's numbers. Then
    the report with everything `out` holds."""
    from runs.report import side_by_side
    from runs.report.sweep_plots import plot
    from runs.sweeps import studies
    from runs.sweeps.engine import Batch, longest_first
    from runs.sweeps.ensemble import run_ensembles

    out, resolved = Path(out), parameters(params)
    grids = {study.name: studies.sweep_of(study, resolved) for study in studies.STUDIES}
    every_ensemble = studies.all_ensembles()
    ensembles = {study.name: studies.ensemble_of(study, resolved) for study in every_ensemble}
    for grid in (*grids.values(), *ensembles.values()):
        check_grid(grid)
    for study in studies.STUDIES:
        print(f"[study {study.name}] {study.title}", flush=True)
    for study in every_ensemble:
        print(f"[study {study.name}] the control and {study.samples - 1} perturbed samples", flush=True)
    with job_phase(out, "studies", "sweeps and ensembles"):
        # every sweep point and ensemble sample on one pool, the longest first: no serial tail per study
        results, rows = run_ensembles(
            [(ensembles[study.name], studies.folder(out, study)) for study in every_ensemble],
            workers, mpi, not overwrite, overwrite, command,
            [Batch(grids[study.name], studies.folder(out, study), not overwrite, overwrite, command)
             for study in studies.STUDIES], longest_first, functools.partial(_paper_run_columns, out))
    with job_phase(out, "studies", "plots"):
        side_by_side.draw([(plot, (grids[study.name], table, studies.folder(out, study),
                                   studies.references(study, grids[study.name])))
                           for study, table in zip(studies.STUDIES, rows, strict=True)]
                          + [(_histograms, (result, studies.folder(out, study)))
                             for study, result in zip(every_ensemble, results, strict=True)], None if mpi else workers)
    with job_phase(out, "studies", "stability review and designs"):
        _review_and_designs(out, resolved, overwrite)
    with job_phase(out, "studies", "report"):
        return build_report(out, resolved, command, publish)


# The stability review and the designs in two shares of about the same CPU: the magnetic design,
# whose search is serial, and the rest, whose ensembles are most of it (136 to 151 s and 147 s of
# CPU in the jobs on 3079f4e and 8c48529, docs/speed.md). With two cores or more the shares run side by side.
REVIEW_AND_DESIGN_SHARES = (("magnetic",), ("stability", "ball", "clearance"))


def _paper_run_columns(out: Path, case: str, connection: str, params) -> dict | None:
    """The table columns of the paper command's run of `case` with `connection` in `out` if
    these parameters would reproduce it (an ensemble's control, a sweep's default point)."""
    from runs.sweeps.engine import finished_run_columns

    folder = outputs.run_folder(out, case, connection)
    return finished_run_columns(folder) if outputs.finished_with(folder, params) else None


def _review_and_designs(out: Path, resolved, overwrite: bool) -> None:
    """The main job's stability review and designs (each connection with a search against the
    default requirement), each reused only when made with these parameters (and requirement
    and code); the shares on a process each where there are two cores, their ensembles then on
    the cores' share each."""
    cores = os.cpu_count() or 1
    shares = REVIEW_AND_DESIGN_SHARES
    if cores < len(shares):
        for share in shares:
            _review_or_design(out, resolved, overwrite, share, None)
        return
    import concurrent.futures
    import multiprocessing

    # forked, as the sweep pool's workers are: they inherit the loaded panel and modules
    with concurrent.futures.ProcessPoolExecutor(len(shares), mp_context=multiprocessing.get_context("fork")) as pool:
        futures = [pool.submit(_review_or_design, out, dict(resolved), overwrite, share, cores // len(shares))
                   for share in shares]
        try:
            for future in futures:
                future.result()
        except BaseException:     # a share's refusal, or Ctrl-C sent to this process alone: stop the other
            for process in multiprocessing.active_children():
                process.terminate()
            raise


def _review_or_design(out: Path, params: Mapping, overwrite: bool, names, workers: int | None) -> None:
    """The stability review ("stability") or a connection's design for each of `names`, with
    the resolved `params` (a plain mapping, as a process pool hands it over), their ensembles
    on `workers` processes (None: the CPU count)."""
    from runs.design import record
    from runs.report import stability as review

    resolved = parameters(params)

    for name in names:
        if name == "stability":
            if not overwrite and outputs.finished_with(out / review.FOLDER, resolved, review.RECORD):
                print(f"[study stability] reusing {out / review.FOLDER}", flush=True)
            else:
                print("[study stability] the magnetic bearing's linear review", flush=True)
                stability(out, resolved, overwrite=overwrite, verbose=False)
            continue
        default = record.load_requirement(name, resolved)
        if not overwrite and record.reusable(out, name, resolved, default):
            print(f"[study design] reusing {record.folder(out, name)}", flush=True)
            continue
        print(f"[study design] the {name} bearing designed to the default requirement", flush=True)
        result = design(name, None, out, resolved, verbose=False, overwrite=True, workers=workers)
        print(f"[study design] {name}: {result['cpu_seconds']:.1f} s of CPU", flush=True)


def _ensemble_to(grid, folder: Path, workers: int, mpi: bool, resume: bool, overwrite: bool, command: str) -> dict:
    from runs.sweeps.ensemble import run_ensemble

    result = run_ensemble(grid, folder, workers, mpi, resume, overwrite, command)
    _histograms(result, folder)
    return result


def _histograms(result: dict, folder: Path) -> None:
    from runs.report.ensemble_plots import histograms

    for path in histograms(result, folder):
        print(f"[ensemble] plot -> {path}", flush=True)


def ensemble(case: str, connection: str, samples: int, perturb: Sequence = (), out: Path | str | None = None,
             params: Mapping | None = None, workers: int = 1, mpi: bool = False, resume: bool = False,
             overwrite: bool = False, seed: int = 0, allow_unstable: bool = False,
             command: str = "runs.api.ensemble") -> dict:
    """`samples` runs of `case` with `connection`, each with seeded perturbations
    (runs.sweeps.ensemble: by default the initial bus rates and the camera's initial spin by
    1e-6; `perturb` holds 'NAME=DIST' items, e.g. 'restitution=uniform(0.85,0.95)', that add to
    or replace them); sample i's seed derives from `seed`. One row per sample in <out>/table.csv
    (resumable, as a sweep's), then <out>/ensemble.json and histograms in <out>/plots/.
    Returns ensemble.json's content: per metric the samples, median, 5 % and 95 % quantiles,
    mean, standard deviation and bootstrap 95 % confidence interval of the median."""
    from runs.sweeps.ensemble import Ensemble, perturbations_of

    spec = case_named(case)
    if connection == "all":
        raise UsageError(f"ensemble: choose one connection: {', '.join(CONNECTIONS)}")
    connections_named([connection], spec)
    resolved = parameters(params)
    specify(spec, connection, resolved, allow_unstable)
    grid = Ensemble(spec.name, connection, samples, perturbations_of(perturb, resolved), resolved, seed)
    out = Path(out) if out is not None else Path("results", "ensembles", f"{case}-{connection}")
    return _ensemble_to(grid, out, workers, mpi, resume, overwrite, command)


def design(connection: str, requirement: str | Path | None = None, out: Path | str | None = None,
           params: Mapping | None = None, verbose: bool = True, overwrite: bool = False,
           workers: int | None = None) -> dict:
    """Design `connection`'s bearing to a pointing requirement (docs/design.md): `requirement`
    a TOML file (None: the documented default for a rotating-scan TDI camera). Returns the
    design (what design.json holds); with `out`, writes <out>/design/<connection>/ (design.toml,
    design.json, pareto.png). Bad input raises UsageError before anything is solved; an
    infeasible requirement is a result (`feasible` False, `binding_line`); an existing design
    folder is replaced only with `overwrite`. Its ensembles run on `workers` processes (None:
    the CPU count)."""
    from runs.design import record
    from runs.design.requirement import RequirementError

    resolved = parameters(params)
    if connection not in record.CONNECTIONS:
        raise UsageError(f"design: --connection {connection}: a design search exists for "
                         f"{', '.join(record.CONNECTIONS)} (docs/design.md: what is left)")
    specify(CASES["free"], connection, {**resolved, "mag_controller": "digital"})
    if out is not None and not overwrite and record.folder(Path(out), connection).exists():
        raise UsageError(f"{record.folder(Path(out), connection)} exists; --overwrite replaces it")
    try:
        text = None if requirement is None else Path(requirement).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise UsageError(f"--requirement {requirement}: cannot read it ({error})") from None
    from runs.core.linearize import plant

    try:
        checked_requirement = record.load_requirement(connection, resolved, text, str(requirement or "default"))
        result = record.run(connection, resolved, plant, checked_requirement, workers=workers)
    except RequirementError as error:
        raise UsageError(str(error)) from None
    if out is not None:
        from runs.report.design import plot_pareto

        folder = record.write(result, Path(out))
        if connection == "magnetic":
            plot_pareto(result, folder / "pareto.png")
        if verbose:
            print(f"design -> {folder}", flush=True)
    if verbose:
        state = "met" if result["feasible"] else f"not met (binding: {result['binding_line']})"
        print(f"[design {connection}] requirement {state}, predicted; verified in the time domain: "
              f"{'met' if result['verified_feasible'] else 'not met'} ({result['seconds']:.0f} s, "
              f"{result['cpu_seconds']:.0f} s of CPU)", flush=True)
    return result
