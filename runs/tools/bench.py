"""Speed as a user waits for it, and of the solver alone (`python -m runs bench [--connection C]
[--repeat N]`; docs/speed.md comes from it).

Whole process: for each connection the command `python -m runs sinusoidal --connection C
--no-plots` (the 40 s maneuver, Sec. 4.3.1) in a subprocess, its wall time split into the
interpreter's start and the imports, build (the model, the panel from its cache), solve, write
(metrics, summary.json) and the rest (arguments, exit), from the phases the command records
(runs.core.phases); its plot time from the same command with plots. The reference is the
floor: the same case and outputs with the magnetic bearings on Exudyn's built-in connector and
no Python step hook at all (`python -m runs.tools.bench --floor`: no reaction moment and no
excursion check, so not a valid run), measured in the same round as the others. Each number is
the best of `repeat` rounds, the least disturbed on a shared machine; the load average is
printed with it.

Solver: the free case (Sec. 4.2) with every connection and every force law in this process,
`free_duration` long (`bench_clearance_duration` for the clearance bearing): the solver's wall
time (model building and metrics excluded), steps per second, real-time factor (simulated /
wall), the ratio of wall time to the built-in connector's, the Python law's time over this
row's, per run and per step (an impact case is chaotic, so its laws need different step
counts), and the per-step cost of the connection's pre-step and post-Newton hooks, timed on the
assembled model at its initial state.

Main job: the phases of the README's main job that `paper` and `studies` recorded in
<job>/timings.json (runs.core.phases.job_phase): per phase its wall and CPU time (the pool's
workers included) and the idle fraction of the machine's cores, 1 - CPU / (wall x cores); on
a shared machine the others' processes count as idle here. With --against OTHER, the runs both
jobs ran to the same row (every sweep point and ensemble sample whose columns but wall time and
worker are equal: the same run on the same code) compare the two moments' machine speed, and the
job's total is scaled by that factor."""
from __future__ import annotations

import csv
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

from joints import CONNECTIONS
from models.parameters import to_toml
from runs.core.cases import CASES

CASE = "sinusoidal"
PHASES = ("import", "build", "solve", "write", "other")
_HOOK_CALLS = 200    # calls per timed batch of the hooks; the fastest of _HOOK_BATCHES counts
_HOOK_BATCHES = 5
JOB_BUDGET_S = 480.0    # the main job's target on the project's 2-core machine: 8 minutes (docs/speed.md)


def machine() -> str:
    """CPU model, cores, Python and Exudyn versions: where the figures came from."""
    import exudyn as exu

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as info:
            cpu = next(line.split(":", 1)[1].strip() for line in info if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return (f"{cpu}, {os.cpu_count()} cores; {platform.system()}; Python {platform.python_version()}; "
            f"Exudyn {exu.__version__}")


def load() -> str:
    return "load average " + " ".join(f"{v:.2f}" for v in os.getloadavg()) + " (1, 5, 15 min)"


# --- whole process ---------------------------------------------------------------------------

def _timed_process(command: list[str], folder: Path) -> dict:
    """Run `command` with $SATELLITE_PHASES set; its wall time split into PHASES and plot [s]."""
    from runs.core.phases import VARIABLE

    record = folder / "phases.json"
    record.unlink(missing_ok=True)
    spawned = time.time()
    result = subprocess.run(command, env={**os.environ, VARIABLE: str(record)}, capture_output=True, text=True)
    whole = time.time() - spawned
    if result.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed:\n{result.stderr}")
    phases = json.loads(record.read_text())
    row = {"import": phases.pop("main_started") - spawned + phases.get("import", 0.0),
           **{name: phases.get(name, 0.0) for name in ("build", "solve", "write", "plot")}, "whole": whole}
    row["other"] = whole - sum(row[name] for name in ("import", "build", "solve", "write", "plot"))
    return row


def _commands(connection: str | None, params_file: Path, out: Path, plots: bool = False) -> list[str]:
    """The command of a row: `connection`'s run of CASE, or for None the floor."""
    if connection is None:
        return [sys.executable, "-m", "runs.tools.bench", "--floor", str(params_file), str(out)]
    return [sys.executable, "-m", "runs", CASE, "--connection", connection, "--params", str(params_file),
            "--out", str(out), "--overwrite", *([] if plots else ["--no-plots"])]


def whole_process(params, connections, repeat: int) -> list[dict]:
    """Rows of the whole-process table: the floor, then each connection (best of `repeat`
    rounds per phase; `plot` from one more round with plots)."""
    rows = {None: {"connection": "floor", "force_law": "builtin*"}}
    rows.update({c: {"connection": c, "force_law": params["force_law"] if CONNECTIONS[c].force_laws else "-"}
                 for c in connections})
    with tempfile.TemporaryDirectory() as scratch:
        scratch = Path(scratch)
        params_file = scratch / "params.toml"
        params_file.write_text(to_toml(params))
        for _ in range(repeat):
            for connection, row in rows.items():
                timed = _timed_process(_commands(connection, params_file, scratch / "out"), scratch)
                for name in (*PHASES, "whole"):
                    row[name] = min(row.get(name, timed[name]), timed[name])
        for connection in connections:
            timed = _timed_process(_commands(connection, params_file, scratch / "out", plots=True), scratch)
            rows[connection].update(plot=timed["plot"], with_plots=timed["whole"])
    floor = rows[None]["whole"]
    for row in rows.values():
        row["ratio"] = row["whole"] / floor
    return list(rows.values())


def whole_table(rows) -> str:
    lines = [f"{'connection':10s} {'force law':9s} " + " ".join(f"{n:>7s}" for n in PHASES)
             + f" {'whole [s]':>9s} {'/floor':>6s} {'plot':>6s} {'with plots [s]':>14s}"]
    for row in rows:
        plot = f"{row['plot']:6.2f} {row['with_plots']:14.2f}" if "plot" in row else f"{'-':>6s} {'-':>14s}"
        lines.append(f"{row['connection']:10s} {row['force_law']:9s} "
                     + " ".join(f"{row[n]:7.2f}" for n in PHASES) + f" {row['whole']:9.2f} {row['ratio']:6.2f} {plot}")
    return "\n".join(lines)


def floor(params_file: Path, out: Path) -> None:
    """The floor's process: CASE with the magnetic bearings on the built-in connector, written
    as a run folder like the command line's, with no step hook."""
    from models.parameters import parse_toml, resolve
    from runs.core import outputs, phases

    started = time.time()
    try:
        params = resolve({**parse_toml(params_file.read_text(), str(params_file)), "force_law": "builtin"})
        with phases.phase("import"):
            from runs.core import simulate
        case = CASES[CASE]
        with outputs.staged_folder(outputs.run_folder(out, CASE, "magnetic"), overwrite=True) as staging:
            result = simulate.run(case, "magnetic", params, sensor_dir=staging / "sensors",
                                  solution_file=staging / outputs.SOLUTION_FILE, step_hooks=False)
            with phases.phase("write"):
                outputs.write_summary(staging, case, "magnetic", params, result)
    finally:
        phases.write_if_asked(started)


# --- main job --------------------------------------------------------------------------------

def _job_records(folder: Path) -> list[dict] | None:
    """The phases `paper` and `studies` recorded in `folder` (runs.core.phases.job_phase), None without any."""
    from runs.core.phases import JOB_TIMINGS

    path = Path(folder) / JOB_TIMINGS
    return json.loads(path.read_text()) if path.exists() else None


def job_table(folder: Path) -> str:
    """The main job's phases as `paper` and `studies` recorded them in `folder`, and their sum."""
    from runs.core.phases import JOB_TIMINGS, idle_fraction

    records = _job_records(folder)
    if records is None:
        return f"no main job recorded in {folder} (python -m runs paper and studies write {Path(folder) / JOB_TIMINGS})"
    total = {"command": "main job", "phase": "total", "wall_s": sum(r["wall_s"] for r in records),
             "cpu_s": sum(r["cpu_s"] for r in records), "cores": records[0]["cores"] if records else 1,
             "load_average": [records[0]["load_average"][0], records[-1]["load_average"][1]] if records else [0, 0]}
    lines = [f"{'command':8s} {'phase':21s} {'wall [s]':>9s} {'CPU [s]':>9s} {'idle':>6s} {'load before-after':>18s}"]
    for r in [*records, total]:
        lines.append(f"{r['command']:8s} {r['phase']:21s} {r['wall_s']:9.1f} {r['cpu_s']:9.1f} "
                     f"{idle_fraction(r):6.1%} {r['load_average'][0]:8.2f}-{r['load_average'][1]:<8.2f}")
    return "\n".join(lines)


def same_runs(folder: Path, other: Path) -> list[tuple[float, float]]:
    """(wall time in `folder`, wall time in `other`) [s] of every sweep point and ensemble
    sample that both main jobs ran (neither took it from elsewhere) to the same row: every cell
    but wall time and worker written alike, so the same run on the same code."""
    pairs = []
    for path in sorted((Path(folder) / "studies").glob("*/table.csv")):
        twins = _rows(Path(other) / "studies" / path.parent.name / path.name)
        for index, row in _rows(path).items():
            twin = twins.get(index)
            if twin is None or _alike(row) != _alike(twin):
                continue
            here, there = float(row["wall_time_s"]), float(twin["wall_time_s"])
            if here > 0.0 < there:
                pairs.append((here, there))
    return pairs


def _rows(path: Path) -> dict[str, dict]:
    """A sweep table's rows by index as written (the first of a point written twice)."""
    if not path.exists():
        return {}
    with path.open(newline="") as file:
        rows = {}
        for row in csv.DictReader(file):
            rows.setdefault(row["index"], row)
        return rows


def _alike(row: dict) -> dict:
    return {k: v for k, v in row.items() if k not in ("wall_time_s", "worker")}


def against_lines(folder: Path, other: Path) -> str:
    """How fast the machine ran `folder`'s job against `other`'s (same_runs: their summed time
    ratio and its 5-95 % spread) and `folder`'s total scaled by that factor."""
    records = _job_records(folder)
    pairs = same_runs(folder, other) if records is not None else []
    if not pairs:
        return f"no run of {folder} is the same in {other} (another code, or no studies there)"
    ratios = [a / b for a, b in pairs]
    factor = sum(a for a, _ in pairs) / sum(b for _, b in pairs)
    total = sum(r["wall_s"] for r in records)
    return (f"against {other}: {len(pairs)} sweep points and ensemble samples the same in both took "
            f"{factor:.3g} times as long here in all (each {np.quantile(ratios, 0.05):.3g} to "
            f"{np.quantile(ratios, 0.95):.3g} times, 5-95 %); this job's total at the other's speed: "
            f"{total / factor:.1f} s")


def connection_seconds(folder: Path) -> dict[str, float]:
    """Run time [s] of the main job in `folder` by connection: each paper run's solve
    (<case>/<connection>/summary.json), each sweep point's and ensemble sample's whole
    evaluation (studies/*/table.csv, the connection from its sweep.json; a row taken from
    another run counts 0), each design's CPU time (design/<connection>/design.json: its search
    and its runs, counted with the connection designed). A run on its own core costs its wall
    time in CPU, so these add up to nearly the job's CPU less its plots and reports."""
    seconds: dict[str, float] = {}

    def add(connection: str, value: float) -> None:
        seconds[connection] = seconds.get(connection, 0.0) + value

    for path in Path(folder).glob("*/*/summary.json"):
        summary = json.loads(path.read_text())
        add(summary["connection"], float(summary["wall_time_s"]))
    for path in Path(folder).glob("studies/*/sweep.json"):
        connection = json.loads(path.read_text())["grid"]["connection"]
        add(connection, sum(float(row["wall_time_s"] or 0.0) for row in _rows(path.parent / "table.csv").values()))
    for path in Path(folder).glob("design/*/design.json"):
        add(path.parent.name, float(json.loads(path.read_text())["cpu_seconds"]))
    return dict(sorted(seconds.items(), key=lambda item: -item[1]))


def budget_lines(folder: Path, budget_s: float, connection: str = "clearance") -> str:
    """What the job in `folder` would need to fit its phases into `budget_s`: the share of its
    CPU time that `connection`'s runs take (connection_seconds) and the factor their time would
    have to shrink by, everything else as it is, with the wall time scaled as the CPU time
    (the same packing on the cores); and the phases' wall time were they free."""
    records = _job_records(folder)
    if records is None:
        return ""
    wall, cpu = sum(r["wall_s"] for r in records), sum(r["cpu_s"] for r in records)
    by_connection = connection_seconds(folder)
    lines = ["run time by connection [s] (each run's wall time; a design's CPU): " + ", ".join(
        f"{name} {value:.1f} ({value / cpu:.0%} of the CPU)" for name, value in by_connection.items())]
    runs_of = by_connection.get(connection, 0.0)
    if not runs_of or not cpu or not wall:
        return lines[0]
    without = wall * (cpu - runs_of) / cpu
    factor = (budget_s * cpu / wall - cpu + runs_of) / runs_of
    need = (f"the {connection} runs at {factor:.2f} times their time ({1.0 - factor:.0%} less)" if factor > 0.0
            else f"more than the {connection} runs' whole time")
    lines.append(f"for the phases in {budget_s:g} s ({wall:.1f} s here) with all else as it is: {need}; "
                 f"with no {connection} run at all they would take {without:.1f} s")
    return "\n".join(lines)


# --- solver ----------------------------------------------------------------------------------

def _case(connection, params):
    """The bench case's parameters: the free case, `bench_clearance_duration` long for the clearance bearing."""
    duration = params["bench_clearance_duration"] if connection == "clearance" else params["free_duration"]
    return {**params, "free_duration": duration}


def hook_cost_us(connection, params) -> float:
    """Microseconds per step of the connection's pre-step and post-Newton functions, called
    alternately as the solver does, on the assembled model's initial state (the fastest batch)."""
    from runs.core import simulate

    import exudyn as exu

    model = simulate.assemble(CASES["free"], connection, params)
    model.hooks.bind(exu.MainSolverImplicitSecondOrder())    # for a next_step hook (contact_step_fraction)
    hooks = [h for h, registered in ((model.hooks.run_pre_step, model.hooks.pre_step),
                                     (model.hooks.run_post_newton, model.hooks.post_newton)) if registered]
    if not hooks:
        return 0.0
    batches = []
    for _ in range(_HOOK_BATCHES):
        start = time.perf_counter()
        for _ in range(_HOOK_CALLS):
            for hook in hooks:
                hook(model.mbs, 0.0)
        batches.append((time.perf_counter() - start) / _HOOK_CALLS * 1e6)
    return min(batches)


def measure(connection, force_law, params, repeat) -> dict:
    """The best of `repeat` runs of the bench case of `connection` with `force_law`."""
    from runs.core import simulate

    params = _case(connection, params if force_law is None else {**params, "force_law": force_law})
    best = None
    for _ in range(repeat):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            result = simulate.run(CASES["free"], connection, params)
        if best is None or result.wall_time_s < best.wall_time_s:
            best = result
    steps = best.solver["steps"]
    return {"connection": connection, "force_law": force_law or "-", "simulated_s": best.simulated_time_s,
            "steps": steps, "wall_s": best.wall_time_s, "steps_per_s": steps / best.wall_time_s,
            "real_time_factor": best.simulated_time_s / best.wall_time_s,
            "hooks_us_per_step": hook_cost_us(connection, params)}


def _ratio(rows, row, law, key, inverse=False) -> str:
    """row[key] / key of the row with `law` for the same connection (its inverse with
    `inverse`), or '-' if there is no such row."""
    other = next((r for r in rows if r["connection"] == row["connection"] and r["force_law"] == law), None)
    if other is None:
        return "-"
    ratio = row[key] / other[key]
    return f"{1.0 / ratio if inverse else ratio:.2f}"


def table(rows) -> str:
    lines = [f"{'connection':10s} {'force law':9s} {'sim [s]':>7s} {'steps':>6s} {'wall [s]':>8s} "
             f"{'steps/s':>8s} {'RTF':>6s} {'wall/builtin':>12s} {'python/this':>11s} "
             f"{'(per step)':>10s} {'hooks [us/step]':>15s}"]
    for row in rows:
        lines.append(f"{row['connection']:10s} {row['force_law']:9s} {row['simulated_s']:7.3g} "
                     f"{row['steps']:6d} {row['wall_s']:8.3f} {row['steps_per_s']:8.0f} "
                     f"{row['real_time_factor']:6.2f} {_ratio(rows, row, 'builtin', 'wall_s'):>12s} "
                     f"{_ratio(rows, row, 'python', 'wall_s', inverse=True):>11s} "
                     f"{_ratio(rows, row, 'python', 'steps_per_s'):>10s} {row['hooks_us_per_step']:15.1f}")
    return "\n".join(lines)


def main(params, connections, repeat: int, job: Path = Path("results"), job_only: bool = False,
         against: Path | None = None, budget_s: float = JOB_BUDGET_S) -> int:
    from models import panel

    print(f"main job [s] in {job} ({os.cpu_count()} cores; idle: 1 - CPU / (wall x cores)):")
    print(job_table(job), flush=True)
    budget = budget_lines(job, budget_s)
    if budget:
        print(budget, flush=True)
    if against is not None:
        print(against_lines(job, against), flush=True)
    if job_only:
        return 0
    start = time.perf_counter()
    panel.reduced_panel(params)
    print(f"machine: {machine()}; panel model ready in {time.perf_counter() - start:.2f} s (cache)")
    print(f"{load()} at the start", flush=True)
    print(f"\nwhole process [s], {CASE} case ({CASES[CASE].duration(params):g} s simulated): "
          f"python -m runs {CASE} --connection C --no-plots, best of {repeat}; plot: the plots of the same "
          "command (its run and comparison figures)", flush=True)
    print(whole_table(whole_process(params, connections, repeat)))
    print("* the floor: the magnetic bearings on Exudyn's built-in connector and no Python step hook")
    print(f"\nsolver, best of {repeat} runs each; free case, {params['free_duration']:g} s "
          f"(clearance: {params['bench_clearance_duration']:g} s)", flush=True)
    rows = []
    for connection in connections:
        for force_law in CONNECTIONS[connection].force_laws or (None,):
            rows.append(measure(connection, force_law, params, repeat))
            print(f"[{connection}/{rows[-1]['force_law']}] {rows[-1]['wall_s']:.3f} s", flush=True)
    print(table(rows))
    print(f"\nlaunch case, one {params['launch_duration']:g} s realisation per connection (target 30 s wall):")
    print(launch_table(params, connections))
    print(f"{load()} at the end")
    return 0


def launch_table(params, connections) -> str:
    """Solver wall time and the process's CPU time (build, solve, metrics) of one launch run per
    connection (docs/launch.md)."""
    from runs.core import simulate

    lines = ["| connection | solver wall [s] | CPU [s] |", "|---|---|---|"]
    for connection in connections:
        cpu = time.process_time()
        wall = simulate.run(CASES["launch"], connection, params).wall_time_s
        lines.append(f"| {connection} | {wall:.1f} | {time.process_time() - cpu:.1f} |")
    return "\n".join(lines)


if __name__ == "__main__":
    if sys.argv[1:2] != ["--floor"] or len(sys.argv) != 4:
        sys.exit("usage: python -m runs.tools.bench --floor PARAMS_FILE OUT (the floor of python -m runs bench)")
    floor(Path(sys.argv[2]), Path(sys.argv[3]))
