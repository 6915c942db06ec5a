"""Helpers shared by the tests: the command line in a subprocess and what a refusal looks
like, the short and heavy-bus parameter sets, and a journal in a housing held by a connection. Tests import them with
`from conftest import ...`."""
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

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

    import pytest

    pytest.importorskip("mpi4py", reason="the [mpi] extra: pip install -e '.[mpi]'")
    mpiexec = shutil.which("mpiexec", path=str(Path(sys.executable).parent)) or shutil.which("mpiexec")
    if mpiexec is None:
        pytest.skip("no mpiexec (the [mpi] extra installs MPICH's)")
    return subprocess.run([mpiexec, "-n", str(ranks), sys.executable, "-m", "mpi4py.futures", "-m", "runs", *args],
                          cwd=ROOT, capture_output=True, text=True, timeout=timeout)
