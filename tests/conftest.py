"""Helpers shared by the tests: the command line in a subprocess and what a refusal looks
like, the short and heavy-bus parameter sets, and a journal in a housing held by a connection. Tests import them with
`from conftest import ...`. And the check that keeps the quick tier quick (its rules below)."""
import contextlib
import multiprocessing
import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

import runs as _one_blas_thread  # noqa: F401  (before numpy loads: one OpenBLAS thread, as the command line runs)

ROOT = Path(__file__).resolve().parents[1]

# The free case's first 0.2 s with a rigid panel: a run of well under a second.
SHORT = {"free_duration": 0.2, "panel_model": "rigid"}

# A bus too heavy to move and a camera at rest: the camera vibrates on its bearings alone.
HEAVY_BUS = {"bus_mass": 1e9, "bus_inertia": (1e12, 1e12, 1e12), "panel_model": "rigid",
             "bus_initial_angular_velocity": (0.0, 0.0, 0.0), "camera_initial_state": "at_rest"}


def set_args(params) -> list[str]:
    """`--set NAME=VALUE` options of the command line for a parameter mapping."""
    return [arg for name, value in params.items() for arg in ("--set", f"{name}={value}")]


SHORT_ARGS = set_args(SHORT)


def runs(*args, env=None, timeout=300) -> subprocess.CompletedProcess:
    """`python -m runs ARGS` from the repository, as a user types it; the timeout only ends a hang."""
    return subprocess.run([sys.executable, "-m", "runs", *args], cwd=ROOT, capture_output=True, text=True,
                          env=env, timeout=timeout)


def assert_refused(result: subprocess.CompletedProcess, message: str = "") -> None:
    """A refused command: exit 2, one line on stderr holding `message`, no traceback."""
    assert result.returncode == 2, result.stderr
    assert len(result.stderr.splitlines()) == 1 and message in result.stderr, result.stderr
    assert "Traceback" not in result.stderr


def journal_model(attach, params, velocity=(0.0, 0.0, 0.0), load=None, spin=0.0):
    """A 30 kg journal at the bearing centre inside a 1e9 kg housing (the wall; no spacecraft),
    joined by `attach` (a connection's attach function), its step hooks installed; `load`: a
    force pair [N] pressing the journal against the housing; `spin` [rad/s] about the bearing
    axis. Returns (system, mbs, attachment, journal velocity sensor), assembled."""
    import exudyn as exu
    import exudyn.itemInterface as items
    import exudyn.utilities as eu
    import numpy as np

    from models.geometry import bearing_center
    from models.hooks import StepHooks

    system = exu.SystemContainer()
    mbs = system.AddSystem()
    housing = mbs.CreateRigidBody(referencePosition=[0.0, 0.0, 0.0],
                                  inertia=eu.InertiaCuboid(1e9 / 8.0, [2.0, 2.0, 2.0]),
                                  nodeType=exu.NodeType.RotationEulerParameters)
    centre = bearing_center(params)
    journal = mbs.CreateRigidBody(referencePosition=list(centre), initialVelocity=list(velocity),
                                  initialAngularVelocity=[0.0, 0.0, spin],
                                  inertia=eu.InertiaSphere(params["camera_mass"], 0.05),
                                  nodeType=exu.NodeType.RotationEulerParameters)
    bodies = SimpleNamespace(bus=housing, bus_node=mbs.GetObject(housing)["nodeNumber"], bus_origin=np.zeros(3),
                             camera=journal)
    attachment = attach(mbs, bodies, {**params, "camera_centroid": tuple(centre)})
    hooks = StepHooks()
    hooks.add(attachment)
    hooks.install(mbs)
    speed = mbs.AddSensor(items.SensorNode(nodeNumber=mbs.GetObject(journal)["nodeNumber"], storeInternal=True,
                                           writeToFile=False, outputVariableType=exu.OutputVariableType.Velocity))
    if load is not None:
        for body, sign in ((journal, 1.0), (housing, -1.0)):
            marker = mbs.AddMarker(items.MarkerBodyRigid(bodyNumber=body, localPosition=[0.0, 0.0, 0.0]))
            mbs.AddLoad(items.LoadForceVector(markerNumber=marker, loadVector=list(sign * np.asarray(load))))
    mbs.Assemble()
    return system, mbs, attachment, speed


def runs_on_mpi(*args, ranks=3, timeout=300) -> subprocess.CompletedProcess:
    """`mpiexec -n RANKS python -m mpi4py.futures -m runs ARGS` (rank 0 runs the command, the
    others its points); skips the test where the [mpi] extra (mpi4py, MPICH's mpiexec) is missing."""
    import shutil

    pytest.importorskip("mpi4py", reason="the [mpi] extra: pip install -e '.[mpi]'")
    mpiexec = shutil.which("mpiexec", path=str(Path(sys.executable).parent)) or shutil.which("mpiexec")
    if mpiexec is None:
        pytest.skip("no mpiexec (the [mpi] extra installs MPICH's)")
    return subprocess.run([mpiexec, "-n", str(ranks), sys.executable, "-m", "mpi4py.futures", "-m", "runs", *args],
                          cwd=ROOT, capture_output=True, text=True, timeout=timeout)


# The quick tier (-m "not slow") stays quick by what its tests do, not by a timer: a test not
# marked slow fails when it (or a fixture it is the first to use) breaks one of these rules.
#
# (a) It starts a Python subprocess (`python -m runs` through `runs()`, `subprocess` or mpiexec,
#     or `python -c ...`): a fresh interpreter pays about a second of imports before any work,
#     and what it then integrates is out of this check's sight.
# (b) It integrates more than QUICK_STEP_BUDGET time steps in all, with Exudyn's dynamic solvers,
#     sweep workers forked from this process included. A step costs from 0.06 ms (rigid bodies)
#     to 0.3 ms (the clearance bearing in contact) on 2 cores, more with the flexible panel.
# (c) It builds a panel's FE model (models.panel._build_fem: a netgen mesh and Craig-Bampton
#     modes, seconds). The default panel is built before the first test if its cache lacks it.
#
# The budget is what the quick tests' short runs need: SHORT (the free case's first 0.2 s) is
# 200 steps, the longest (the controlled bus holding still for 3 s) 3000. Above it begin the
# runs of several seconds (4000 to 7500 steps) and the paper's cases at their own length
# (10 000 steps for the free case and more for the others).
QUICK_STEP_BUDGET = 3000

_RULES = {
    "subprocess": "(a) a quick test starts no Python subprocess: it ran {detail}. Mark it @pytest.mark.slow, or "
                  "call the code in this process (runs.cli.main, runs.api)",
    "steps": "(b) a quick test integrates at most QUICK_STEP_BUDGET = {budget} time steps in all: it {detail}. "
             "Mark it @pytest.mark.slow, or shorten what it integrates (a shorter duration, a rigid panel)",
    "panel": "(c) a quick test builds no panel FE model: it built one with {detail}. Mark it @pytest.mark.slow, "
             "or use the default panel (built once per session) or panel_model = rigid",
}


class _QuickCheck:
    """The rules' state: whether the running test is a quick one, and the steps it integrated
    so far (in shared memory, so that sweep workers forked from this process add theirs)."""

    def __init__(self):
        self.pid = os.getpid()
        self.steps = multiprocessing.Value("q", 0)
        self.quick = False

    def start(self, item):
        self.quick = item.get_closest_marker("slow") is None
        self.steps.value = 0

    def checking(self) -> bool:
        return self.quick and os.getpid() == self.pid   # forked workers only count

    @contextlib.contextmanager
    def unchecked(self):
        quick, self.quick = self.quick, False
        try:
            yield
        finally:
            self.quick = quick

    def broken(self, rule: str, detail: str):
        pytest.fail("this test or a fixture it uses breaks the quick tier's rule "
                    + _RULES[rule].format(detail=detail, budget=QUICK_STEP_BUDGET), pytrace=False)

    def add_steps(self, steps: int):
        with self.steps.get_lock():
            self.steps.value += steps

    def check_steps(self):
        if self.checking() and self.steps.value > QUICK_STEP_BUDGET:
            self.broken("steps", f"integrated {self.steps.value}")


_quick = _QuickCheck()


def _command(args) -> list[str]:
    return [str(a) for a in ([args] if isinstance(args, (str, bytes, os.PathLike)) else args)]


def pytest_configure(config):
    """Wrap the subprocesses, Exudyn's dynamic solvers and the panel build in the rules'
    checks, for the whole session."""
    import exudyn as exu

    from models import panel

    popen_init = subprocess.Popen.__init__

    def checked_popen(process, args, *rest, **kwargs):
        command = _command(args)   # a list, or one string for the shell
        if _quick.checking() and any(word.split(" ")[0] == sys.executable for word in command):
            _quick.broken("subprocess", " ".join(command))
        popen_init(process, args, *rest, **kwargs)

    subprocess.Popen.__init__ = checked_popen

    for solver_class in (exu.MainSolverImplicitSecondOrder, exu.MainSolverExplicit):
        def checked_solve(solver, mbs, settings, *rest, _solve=solver_class.SolveSystem, **kwargs):
            try:
                return _solve(solver, mbs, settings, *rest, **kwargs)
            finally:
                _quick.add_steps(max(0, int(solver.it.currentStepIndex) - 1))   # the index is the next step's
                _quick.check_steps()

        solver_class.SolveSystem = checked_solve

    build_fem = panel._build_fem

    def checked_build(params):
        if _quick.checking():
            _quick.broken("panel", f"panel_mesh_size = {params['panel_mesh_size']} m and "
                                   f"panel_mode_count = {params['panel_mode_count']}")
        return build_fem(params)

    panel._build_fem = checked_build


@pytest.fixture(scope="session", autouse=True)
def _default_panel():
    """The default panel, in its cache before the first test (built only if missing): which
    test meets an empty cache first then decides nothing (rule (c))."""
    from models import panel
    from models.parameters import resolve

    params = resolve()
    if not panel._cache_file(panel._fem_inputs(params), None).exists():
        with _quick.unchecked():
            panel.reduced_panel(params)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_setup(item):
    _quick.start(item)
    yield
    _quick.check_steps()


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item):
    yield
    _quick.check_steps()
