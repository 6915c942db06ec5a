"""Build one case with one connection, integrate it, and return sensor data and metrics."""
from __future__ import annotations

import time
from dataclasses import dataclass

import exudyn as exu

from joints import CONNECTIONS
from models import satellite
from runs.cases import Case
from runs.metrics import summary_metrics


class SimulationError(RuntimeError):
    """The solver stopped before the end time; the message names case, connection and time."""


@dataclass
class RunResult:
    sensor_data: dict          # name -> array (time in column 0)
    metrics: dict
    solver: dict
    wall_time_s: float
    simulated_time_s: float


def solver_settings(params, duration: float, progress: bool = False) -> exu.SimulationSettings:
    """Implicit generalized-alpha with a fixed step (MODEL-NOTES §5: explicit solvers refuse the
    Euler-parameter nodes; generalized-alpha with Euler parameters keeps tiny rotations)."""
    settings = exu.SimulationSettings()
    integration = settings.timeIntegration
    integration.endTime = duration
    integration.numberOfSteps = max(1, round(duration / params["step_size"]))
    integration.generalizedAlpha.spectralRadius = params["spectral_radius"]
    integration.newton.relativeTolerance = params["newton_relative_tolerance"]
    integration.newton.absoluteTolerance = params["newton_absolute_tolerance"]
    integration.verboseMode = 1 if progress else 0  # 1: progress line every 2 s
    settings.solution.sensors.writePeriod = params["output_period"]
    settings.solution.file.write = False
    settings.solution.precision = 12                # sensor files: enough digits for µrad tilts
    return settings


@dataclass
class Model:
    system: exu.SystemContainer    # keeps the system (and its user functions) alive
    mbs: exu.MainSystem
    bodies: satellite.Bodies
    sensors: dict


def assemble(case: Case, connection: str, params, sensor_dir=None) -> Model:
    """The satellite with `connection`, the case's drive and the sensors, assembled."""
    system = exu.SystemContainer()
    mbs = system.AddSystem()
    bodies, joint_sensors = satellite.build(mbs, params, CONNECTIONS[connection])
    if case.drive is not None:
        case.drive(mbs, bodies, params)
    sensors = {**satellite.add_sensors(mbs, bodies, sensor_dir), **joint_sensors}
    mbs.Assemble()
    return Model(system, mbs, bodies, sensors)


def run(case: Case, connection: str, params, sensor_dir=None, progress=False) -> RunResult:
    """Simulate `case` with `connection`; sensor files go to `sensor_dir` if given; `progress`
    prints Exudyn's progress lines."""
    model = assemble(case, connection, params, sensor_dir)
    mbs = model.mbs

    duration = params[case.duration_parameter]
    settings = solver_settings(params, duration, progress)
    solver = exu.MainSolverImplicitSecondOrder()
    start = time.perf_counter()
    if not solver.SolveSystem(mbs, settings):
        raise SimulationError(f"{case.name}/{connection}: the solver stopped at t = "
                              f"{solver.it.currentTime:.6g} s of {duration:g} s "
                              f"({solver.GetErrorString() or 'no reason given'})")
    wall = time.perf_counter() - start

    data = {name: mbs.GetSensorStoredData(index) for name, index in model.sensors.items()}
    metrics = {**summary_metrics(data, model.bodies, params),
               **CONNECTIONS[connection].summarize(data, params)}
    solver_info = {
        "type": "generalized-alpha (implicit, fixed step)",
        "step_size_s": duration / settings.timeIntegration.numberOfSteps,
        "spectral_radius": params["spectral_radius"],
        "newton_relative_tolerance": params["newton_relative_tolerance"],
        "newton_absolute_tolerance": params["newton_absolute_tolerance"],
        "steps": int(settings.timeIntegration.numberOfSteps),
        "newton_iterations": int(solver.it.newtonStepsCount),
        "jacobian_evaluations": int(solver.it.newtonJacobiCount),
    }
    return RunResult(data, metrics, solver_info, wall, duration)
