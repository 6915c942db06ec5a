"""The force laws' three forms (force_law: python, the reference; symbolic; builtin for the linear
magnetic bearing) give the same forces on grids of states that cross contact onset and
separation, the same summary metrics on short runs and the same bearing modes; every form keeps
the reaction moment, so momentum is conserved; the clearance bearing refuses builtin. The
drives' two forms (drive_law) give the same runs; `python -m runs bench` prints its table."""
import functools
import json
import itertools
import math
from types import SimpleNamespace

import exudyn as exu
import exudyn.utilities as eu
import numpy as np
import pytest

from conftest import HEAVY_BUS, SHORT, assert_refused, runs
from joints import CONNECTIONS, clearance, magnetic, magnetic_law
from joints.bearing import BearingConnector, FrictionalConnector, connector_states, evaluated_states
from joints.clearance import parameter_problems
from joints.contact import CONTACTS
from joints.journal import ClearanceBearing
from models.geometry import bearing_center, radial_bearing_positions
from models.parameters import ParameterError, resolve
from runs.tools import bench
from runs.core.cases import CASES
from runs.core.simulate import assemble, run, solver_settings

esym = exu.symbolic
FORCE = exu.OutputVariableType.ForceLocal


def _housing_and_journal(params):
    """A housing at the origin and a journal at the bearing centre (Euler parameters), for
    connectors between them; the journal's state is set directly."""
    system = exu.SystemContainer()
    mbs = system.AddSystem()
    housing = mbs.CreateRigidBody(referencePosition=[0.0, 0.0, 0.0], inertia=eu.InertiaSphere(1.0, 0.1),
                                  nodeType=exu.NodeType.RotationEulerParameters)
    centre = bearing_center(params)
    journal = mbs.CreateRigidBody(referencePosition=list(centre), inertia=eu.InertiaSphere(1.0, 0.1),
                                  nodeType=exu.NodeType.RotationEulerParameters)
    bodies = SimpleNamespace(bus=housing, bus_origin=np.zeros(3), camera=journal)
    return system, mbs, bodies, {**params, "camera_centroid": tuple(centre)}


def _set_journal(mbs, offset, tilt, velocity, tilt_rate):
    """Journal displaced by `offset`, tilted by `tilt` about x, moving at `velocity` and turning
    at `tilt_rate` about x (housing at rest)."""
    half = 0.5 * tilt
    q = np.zeros(14)
    q[7:10] = offset
    q[10:14] = [math.cos(half) - 1.0, math.sin(half), 0.0, 0.0]
    q_t = np.zeros(14)
    q_t[7:10] = velocity
    q_t[10:14] = [-0.5 * math.sin(half) * tilt_rate, 0.5 * math.cos(half) * tilt_rate, 0.0, 0.0]
    mbs.systemData.SetODE2Coordinates(q)
    mbs.systemData.SetODE2Coordinates_t(q_t)


def _clearance_grid(params):
    """Offsets around the radial clearance c (normal along a tilted direction) and the axial
    one, with normal velocities that compress, separate slowly and separate fast (where the
    hysteresis term alone would pull), tilts that put one plane in contact and not the other,
    and the exact start state u = 0, where the normal is undefined."""
    c, ca = params["clearance_radial"], params["clearance_axial"]
    direction = np.array([math.cos(0.3), math.sin(0.3), 0.0])
    states = [(np.zeros(3), 0.0, np.zeros(3), 0.0)]
    for depth, speed, tilt in itertools.product((-2e-6, 0.0, 1e-7, 5e-6, 3e-5), (-0.3, -0.01, 0.0, 0.05, 0.3),
                                                (0.0, 2e-4)):
        states.append(((c + depth) * direction, tilt, speed * direction + [0.0, 0.0, 0.01], 0.5))
        for face in (1.0, -1.0):     # the upper and the lower thrust face
            states.append((np.array([0.0, 0.0, face * (ca + depth)]), tilt, np.array([0.0, 0.0, face * speed]), 0.0))
    return states


def test_clearance_symbolic_law_equals_the_python_law_across_onset_and_separation():
    """Both laws in one model, with the same impact memory (δ̇⁻ per contact: a resting contact
    below the floor, impacts of 0.05 and 0.26 m/s)."""
    system, mbs, bodies, params = _housing_and_journal(resolve())
    bearing = ClearanceBearing(params)
    bearing.memory.approach = [0.26, 1e-6, 0.05, 0.26]
    impact_velocities = tuple(esym.Real(f"impact_velocity_{name}", v)
                              for name, v in zip(CONTACTS, bearing.memory.approach, strict=True))
    python = (functools.partial(bearing.radial_force, 0), functools.partial(bearing.radial_force, 1),
              bearing.axial_force)
    symbolic = bearing.force_expressions(esym, impact_velocities)
    lower, upper = radial_bearing_positions(params)
    pairs = [(BearingConnector(mbs, bodies, {**params, "force_law": "python"}, position, law),
              BearingConnector(mbs, bodies, {**params, "force_law": "symbolic"}, position, law, expression))
             for position, law, expression in zip((lower, upper, bearing_center(params)), python, symbolic,
                                                  strict=True)]
    mbs.Assemble()
    touching, clamped, free = 0, 0, 0
    for state in _clearance_grid(params):
        _set_journal(mbs, *state)
        for reference, compiled in pairs:
            expected = mbs.GetObjectOutput(reference.index, FORCE)
            np.testing.assert_allclose(mbs.GetObjectOutput(compiled.index, FORCE), expected, rtol=1e-10, atol=1e-6)
        states = connector_states(mbs, [reference for reference, _ in pairs])
        for index, (penetration, rate) in enumerate(bearing.gaps(states[:2], states[2])):
            force = bearing.law.force(penetration, rate, bearing.memory.approach[index])
            touching += penetration > 0.0 and force > 0.0
            clamped += penetration > 0.0 and force == 0.0
            free += penetration <= 0.0
    assert touching > 20 and clamped > 2 and free > 20    # the grid crosses onset and separation


def _set_spinning_journal(mbs, offset, tilt, velocity, omega):
    """Journal displaced by `offset`, tilted by `tilt` about x, moving at `velocity` and turning
    at `omega` (global; housing at rest)."""
    half = 0.5 * tilt
    p = np.array([math.cos(half), math.sin(half), 0.0, 0.0])
    q, q_t = np.zeros(14), np.zeros(14)
    q[7:10], q[10:14] = offset, p - [1.0, 0.0, 0.0, 0.0]
    q_t[7:10], q_t[10:14] = velocity, eu.AngularVelocity2EulerParameters_t(list(omega), list(p))
    mbs.systemData.SetODE2Coordinates(q)
    mbs.systemData.SetODE2Coordinates_t(q_t)


def test_clearance_friction_symbolic_law_equals_the_python_law():
    """With friction the connectors also give a torque, from the journal's relative angular
    velocity: both forms agree, force and torque, on states that touch or not, spin either way
    or slowly (inside the regularisation band), slide axially and tilt."""
    system, mbs, bodies, params = _housing_and_journal(resolve({"bearing_friction": "on", "friction_coefficient": 0.3}))
    bearing = ClearanceBearing(params)
    bearing.memory.approach = [0.26, 1e-6, 0.05, 0.26]
    impact_velocities = tuple(esym.Real(f"impact_velocity_{name}", v)
                              for name, v in zip(CONTACTS, bearing.memory.approach, strict=True))
    loads = (functools.partial(bearing.radial_load, 0), functools.partial(bearing.radial_load, 1), bearing.axial_load)
    normals = (functools.partial(bearing.radial_force, 0), functools.partial(bearing.radial_force, 1),
               bearing.axial_force)
    expressions = bearing.load_expressions(esym, impact_velocities)
    lower, upper = radial_bearing_positions(params)
    pairs = [(FrictionalConnector(mbs, bodies, {**params, "force_law": "python"}, position, load, normal),
              FrictionalConnector(mbs, bodies, {**params, "force_law": "symbolic"}, position, load, normal,
                                  expression))
             for position, load, normal, expression in zip((lower, upper, bearing_center(params)), loads, normals,
                                                           expressions, strict=True)]
    mbs.Assemble()
    torque = exu.OutputVariableType.TorqueLocal
    rubbing = 0
    for (offset, tilt, velocity, _), spin in itertools.product(_clearance_grid(params), (-6.0, 2e-3, 0.3, 60.0)):
        _set_spinning_journal(mbs, offset, tilt, velocity, [0.5, -0.2, spin])
        for reference, compiled in pairs:
            np.testing.assert_allclose(mbs.GetObjectOutput(compiled.index, FORCE),
                                       mbs.GetObjectOutput(reference.index, FORCE), rtol=1e-10, atol=1e-6)
            np.testing.assert_allclose(mbs.GetObjectOutput(compiled.index, torque),
                                       mbs.GetObjectOutput(reference.index, torque), rtol=1e-10, atol=1e-8)
            rubbing += np.linalg.norm(mbs.GetObjectOutput(reference.index, torque)) > 0.0
    assert rubbing > 50


def test_magnetic_laws_give_the_same_forces():
    """python, symbolic and builtin connectors of each bearing, on offsets and velocities up
    to the air gap in every direction."""
    system, mbs, bodies, params = _housing_and_journal(resolve())
    connectors = []
    for _, position, radial, axial in magnetic_law.bearings(params):
        law = functools.partial(magnetic_law.bearing_force, radial, axial)
        linear = magnetic_law.linear_coefficients(radial, axial)
        connectors.append([BearingConnector(mbs, bodies, {**params, "force_law": force_law}, position, law,
                                            linear=linear) for force_law in magnetic.CONNECTION.force_laws])
    mbs.Assemble()
    rng = np.random.default_rng(1)
    for _ in range(30):
        _set_journal(mbs, rng.uniform(-5e-4, 5e-4, 3), rng.uniform(-1e-3, 1e-3), rng.uniform(-0.05, 0.05, 3),
                     rng.uniform(-0.1, 0.1))
        for forms in connectors:
            forces = [mbs.GetObjectOutput(c.index, FORCE) for c in forms]
            assert np.linalg.norm(forces[0]) > 1.0
            for force in forces[1:]:
                np.testing.assert_allclose(force, forces[0], rtol=1e-12, atol=1e-9)


def test_magnetic_modes_agree_across_laws():
    """Eigenfrequencies of the camera on its bearings: the built-in connector's analytic
    Jacobian against the user functions' numerical one (differences 4e-8)."""
    frequencies = {}
    for force_law in magnetic.CONNECTION.force_laws:
        model = assemble(CASES["free"], "magnetic", resolve({**HEAVY_BUS, "force_law": force_law}))
        values, _ = model.mbs.ComputeODE2Eigenvalues(convert2Frequencies=True)
        frequencies[force_law] = np.sort([f for f in values if f > 0.05])
    assert len(frequencies["builtin"]) == 5
    for force_law in ("python", "symbolic"):
        np.testing.assert_allclose(frequencies[force_law], frequencies["builtin"], rtol=1e-6)


MAGNETIC_METRICS = ("bus_angular_velocity_final_rad_s", "camera_attitude_error_max_deg",
                    "camera_attitude_error_final_deg", "bearing_excursion_max_m", "bearing_excursion_axial_m")


@pytest.fixture(scope="module")
def magnetic_runs():
    return {force_law: run(CASES["free"], "magnetic", resolve({"force_law": force_law}))
            for force_law in magnetic.CONNECTION.force_laws}


@pytest.mark.slow
@pytest.mark.parametrize("force_law", magnetic.CONNECTION.force_laws)
def test_magnetic_momentum_conserved_on_every_path(magnetic_runs, force_law):
    """The free case (10 s): without the reaction moment the drift would be 2.8e-5."""
    metrics = magnetic_runs[force_law].metrics
    assert metrics["angular_momentum_drift"] <= 1e-6
    assert metrics["linear_momentum_drift"] <= 1e-6


@pytest.mark.slow
def test_magnetic_metrics_agree_across_laws(magnetic_runs):
    """The symbolic law's reaction moment is a symbolic load on the connectors' latest
    arguments (joints.bearing), as the Python law's is cached from its latest evaluation: the
    two give the same run. The built-in law holds it over each step, which moves the free
    case's metrics by 5e-8 (final ω) to 2e-6 (final attitude error), a thousandth of what
    halving the step moves them."""
    reference = magnetic_runs["python"].metrics
    for name in MAGNETIC_METRICS:
        assert magnetic_runs["symbolic"].metrics[name] == pytest.approx(reference[name], rel=1e-11), name
        assert magnetic_runs["builtin"].metrics[name] == pytest.approx(reference[name], rel=1e-5), name


def test_symbolic_reaction_moment_is_kept_with_the_system():
    """The symbolic load that applies the reaction moment lives as long as the system that uses it."""
    model = assemble(CASES["free"], "magnetic", resolve({"panel_model": "rigid"}))
    assert len(model.mbs.sys["symbolic_functions"]) == 1
    assert "symbolic_functions" not in assemble(CASES["free"], "magnetic",
                                                resolve({"panel_model": "rigid", "force_law": "python"})).mbs.sys


@pytest.mark.slow
def test_clearance_impacts_agree_across_laws():
    """The free case's first 0.2 s: impacts make it chaotic (the camera's attitude differs by
    1e-3 after 0.1 s), so the impacts' summary is compared, not trajectories. Both paths keep
    momentum (reaction moment of the latest evaluation, cached or a symbolic load)."""
    results = {force_law: run(CASES["free"], "clearance", resolve({**SHORT, "force_law": force_law})).metrics
               for force_law in clearance.CONNECTION.force_laws}
    reference = results["python"]
    assert reference["contact_events_total"] > 10
    for name in ("first_impact_velocity_m_s", "first_impact_penetration_m", "first_impact_force_n",
                 "penetration_max_m", "contact_force_max_n"):
        assert results["symbolic"][name] == pytest.approx(reference[name], rel=1e-6), name
    for metrics in results.values():
        assert metrics["angular_momentum_drift"] <= 1e-5
        assert metrics["linear_momentum_drift"] <= 1e-5


@pytest.mark.parametrize("force_law", clearance.CONNECTION.force_laws)
def test_latest_evaluation_is_the_converged_state(force_law):
    """The clearance step control reads the connectors' states after each Newton solve from
    their latest evaluation (evaluated_states), not by querying them again: exactly the
    converged state, on every step of a run with impacts and rejected steps."""
    params = resolve({"free_duration": 0.2, "panel_model": "rigid", "force_law": force_law})
    model = assemble(CASES["free"], "clearance", params)
    connectors = model.connection.post_newton[0].__self__.connectors     # ContactSteps.post_newton's
    compared = []

    def compare(mbs, t):
        compared.append(evaluated_states(mbs, connectors) == connector_states(mbs, connectors))
        return 0.0, -1.0

    model.hooks.post_newton.append(compare)
    settings = solver_settings({**params, **model.connection.solver}, 0.2)
    solver = exu.MainSolverImplicitSecondOrder()
    model.hooks.bind(solver)     # the free case's step after an accepted one (paper_contact_step_fraction)
    assert solver.SolveSystem(model.mbs, settings)
    assert len(compared) > 250 and all(compared)          # more Newton solves than the 200 long steps


def test_symbolic_functions_are_kept_with_the_model():
    model = assemble(CASES["free"], "magnetic", resolve({"panel_model": "rigid"}))
    assert len(model.connection.keep) == 3
    model = assemble(CASES["free"], "clearance", resolve({"panel_model": "rigid"}))
    assert len(model.connection.keep) == len(CONTACTS) + 3   # impact velocities, spring functions


@pytest.mark.slow
def test_clearance_refuses_builtin():
    params = resolve({"force_law": "builtin", "panel_model": "rigid"})
    assert len(parameter_problems(params)) == 1 and "not linear" in parameter_problems(params)[0]
    with pytest.raises(ParameterError, match="force_law = builtin"):
        assemble(CASES["free"], "clearance", params)
    result = runs("free", "--connection", "clearance", "--set", "force_law=builtin")
    assert_refused(result, "force_law = builtin")


@pytest.mark.slow
def test_bench_command_prints_its_table():
    """Both tables. The whole process of the sinusoidal case (here shortened) per connection
    and the floor: its phases add up to its wall time, the floor against itself is 1, plotting
    takes time. The solver: a row per connection and force law, each for the simulated time
    asked (steps of step_size where no contact shortens them), and the compiled law's time over
    the built-in one's, where a connection has a built-in law."""
    duration, step = 0.05, resolve()["step_size"]
    maneuver = {"sin_t1": duration, "sin_t2": duration, "sin_t3": duration, "settle_duration": duration,
                "pointing_window": duration}      # the shortened run's analysis window is that short
    result = runs("bench", "--repeat", "1", "--set", f"free_duration={duration}",
                  "--set", f"bench_clearance_duration={duration}", "--set", "panel_model=rigid",
                  "--set", f"launch_duration={duration}",
                  *(arg for name, value in maneuver.items() for arg in ("--set", f"{name}={value}")))
    assert result.returncode == 0, result.stderr
    assert "machine:" in result.stdout and "load average" in result.stdout
    whole, solver = result.stdout.split("\nsolver, ")
    lines = whole.splitlines()
    table = lines[next(i for i, line in enumerate(lines) if line.startswith("connection ")) + 1:]
    rows = {row[0]: row for row in (line.split() for line in table) if row and row[0] in ("floor", *CONNECTIONS)}
    assert list(rows) == ["floor", *CONNECTIONS]
    assert rows["floor"][1] == "builtin*" and rows["floor"][8] == "1.00"       # the floor against itself
    for connection in CONNECTIONS:
        phases, total = [float(v) for v in rows[connection][2:7]], float(rows[connection][7])
        # six numbers printed to 0.01 s: their rounding adds up to 6 x 0.005 s
        assert sum(phases) == pytest.approx(total, abs=0.03) and float(rows[connection][9]) > 0.0, connection
    assert "wall/builtin" in solver and "launch case, one" in solver
    lines = solver.splitlines()
    table = lines[next(i for i, line in enumerate(lines) if line.startswith("connection ")) + 1:]
    rows = {(row[0], row[1]): row for row in (line.split() for line in table) if row and row[0] in CONNECTIONS}
    assert list(rows) == [(name, law) for name, c in CONNECTIONS.items() for law in c.force_laws or ("-",)]
    for (connection, law), row in rows.items():
        assert float(row[2]) == pytest.approx(duration), (connection, law)
        if connection != "clearance":
            assert int(row[3]) == round(duration / step), (connection, law)
        has_builtin = "builtin" in CONNECTIONS[connection].force_laws
        assert (row[7] == "-") == (not has_builtin), (connection, law)
    assert float(rows["magnetic", "symbolic"][7]) > 0.0       # symbolic wall time / builtin wall time


def test_bench_compares_two_jobs_by_their_runs_made_alike(tmp_path):
    """--against: the runs both jobs made to the same row give the machines' speed ratio (their
    summed times'); a row that differs, a run taken from elsewhere (no wall time) or a study the
    other lacks does not count; the job's total is scaled by the ratio."""
    from runs.core.phases import JOB_TIMINGS
    from runs.sweeps import table as tables

    rows = {"here": [(0, 2.0, 1.0), (1, 4.0, 1.0), (2, 9.0, 5.0), (3, 0.0, 1.0)], "there": [(0, 1.0, 1.0),
            (1, 2.0, 1.0), (2, 1.0, 6.0), (3, 1.0, 1.0)]}     # (index, wall time, metric)
    for job, made in rows.items():
        for index, wall, metric in made:
            tables.append(tmp_path / job / "studies" / "ensemble_x" / "table.csv",
                          {"index": index, "status": "ok", "wall_time_s": wall, "worker": job, "m": metric,
                           "n": float("nan")})
        (tmp_path / job / JOB_TIMINGS).write_text(json.dumps([{"wall_s": 30.0}]))
    tables.append(tmp_path / "here" / "studies" / "only_here" / "table.csv", {"index": 0, "wall_time_s": 5.0})
    assert bench.same_runs(tmp_path / "here", tmp_path / "there") == [(2.0, 1.0), (4.0, 2.0)]
    line = bench.against_lines(tmp_path / "here", tmp_path / "there")
    assert "2 sweep points and ensemble samples the same in both took 2 times as long here" in line
    assert line.endswith("at the other's speed: 15.0 s")
    assert bench.against_lines(tmp_path / "there", tmp_path / "nowhere").startswith("no run of")


def test_bench_budget_counts_each_connections_runs_and_what_would_fit(tmp_path):
    """The job's run time by connection adds the paper runs, the studies' rows (a taken row
    counts 0) and the designs' CPU; the factor that fits the phases into the budget solves
    wall x (CPU - runs + factor x runs) / CPU = budget: 100 s of wall, 200 s of CPU of which
    100 s clearance runs, a 75 s budget needs them at half their time; a budget below the rest's
    share cannot be met by them."""
    from runs.core.phases import JOB_TIMINGS
    from runs.sweeps import table as tables

    job = tmp_path / "job"
    for case, connection, wall in (("sinusoidal", "clearance", 20.0), ("sinusoidal", "magnetic", 5.0)):
        (job / case / connection).mkdir(parents=True)
        (job / case / connection / "summary.json").write_text(json.dumps({"connection": connection,
                                                                          "wall_time_s": wall}))
    study = job / "studies" / "ensemble_sinusoidal_clearance"
    for index, wall in enumerate((0.0, 30.0, 40.0)):
        tables.append(study / "table.csv", {"index": index, "status": "ok", "wall_time_s": wall, "worker": "w"})
    (study / "sweep.json").write_text(json.dumps({"grid": {"case": "sinusoidal", "connection": "clearance"}}))
    (job / "design" / "clearance").mkdir(parents=True)
    (job / "design" / "clearance" / "design.json").write_text(json.dumps({"cpu_seconds": 10.0}))
    (job / JOB_TIMINGS).write_text(json.dumps([{"wall_s": 60.0, "cpu_s": 120.0}, {"wall_s": 40.0, "cpu_s": 80.0}]))
    assert bench.connection_seconds(job) == {"clearance": 100.0, "magnetic": 5.0}
    lines = bench.budget_lines(job, 75.0).splitlines()
    assert lines[0].startswith("run time by connection [s]") and "clearance 100.0 (50% of the CPU)" in lines[0]
    assert "the clearance runs at 0.50 times their time (50% less)" in lines[1]
    assert lines[1].endswith("with no clearance run at all they would take 50.0 s")
    assert "more than the clearance runs' whole time" in bench.budget_lines(job, 40.0)
    assert bench.budget_lines(tmp_path / "nowhere", 75.0) == ""


@pytest.mark.slow
def test_bench_against_a_missing_folder_is_one_line(tmp_path):
    assert_refused(runs("bench", "--job-only", "--against", str(tmp_path / "nowhere")), "no such folder")
    assert_refused(runs("bench", "--job-only", "--budget", "0"), "--budget 0: give the phases' target in seconds")


def test_bench_table_ratios():
    rows = [{"connection": "magnetic", "force_law": law, "simulated_s": 10.0, "steps": steps, "wall_s": wall,
             "steps_per_s": steps / wall, "real_time_factor": 10.0 / wall, "hooks_us_per_step": 1.0}
            for law, steps, wall in (("symbolic", 100, 2.0), ("python", 100, 4.0), ("builtin", 100, 1.0))]
    lines = bench.table(rows).splitlines()
    assert lines[1].split()[7:10] == ["2.00", "2.00", "2.00"]


@pytest.mark.slow
@pytest.mark.parametrize("case, kept", [("sinusoidal", 2), ("flywheel", 1)])
def test_drives_agree_across_laws(case, kept):
    """The maneuver joint's offsets and the flywheel torque as symbolic or Python user
    functions (drive_law) give the same run; the model keeps the symbolic ones."""
    short = {"sin_t1": 1.0, "sin_t2": 1.0, "sin_t3": 1.0, "settle_duration": 0.5, "flywheel_duration": 1.0,
             "panel_model": "rigid", "pointing_window": 0.1}
    metrics = {law: run(CASES[case], "ideal", resolve({**short, "drive_law": law})).metrics
               for law in ("python", "symbolic")}
    for name in ("camera_pointing_error_max_deg", "bus_angular_velocity_final_rad_s"):
        assert metrics["symbolic"][name] == pytest.approx(metrics["python"][name], rel=1e-12, abs=1e-15), name
    assert len(assemble(CASES[case], "ideal", resolve(short)).drive.keep) == kept


def test_connector_load_is_force_and_moment_of_the_connectors():
    """joints.loads.connector_load (its cross product in plain arithmetic): the housing carries
    -f of each connector and the moment -(arm + u) x f - m, as numpy's cross product gives them."""
    from joints.loads import connector_load

    rng = np.random.default_rng(7)
    pairs = [(rng.normal(size=3).tolist(), rng.normal(size=6).tolist()) for _ in range(3)]
    arms = [rng.normal(size=3) for _ in range(3)]
    force, moment = connector_load(pairs, arms)
    assert force == pytest.approx(-sum(np.array(load[:3]) for _, load in pairs), rel=1e-12)
    expected = -sum(np.cross(arm + np.array(u), load[:3]) + np.array(load[3:])
                    for (u, load), arm in zip(pairs, arms, strict=True))
    assert moment == pytest.approx(expected, rel=1e-12)
