"""The free-floating case (Sec. 4.2): conservation laws, an independent rigid-body check, and
regression of its summary metrics."""
import json
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from models.geometry import BEARING_AXIS
from models.parameters import resolve
from models.satellite import bus_inertia, rigid_panel_inertia, system_mass_centre
from runs.core.cases import CASES
from runs.core.simulate import run


@pytest.fixture(scope="module")
def free_runs():
    """The paper's free case (flexible panel, 10 s) for both connections."""
    params = resolve()
    return {connection: run(CASES["free"], connection, params) for connection in ("ideal", "magnetic")}


@pytest.mark.slow
@pytest.mark.parametrize("connection, tolerance", [("ideal", 1e-8), ("magnetic", 1e-6)])
def test_momentum_conserved(free_runs, connection, tolerance):
    """No external load: total linear and angular momentum (about the mass centre, flexible panel
    included) stay constant."""
    metrics = free_runs[connection].metrics
    assert metrics["linear_momentum_drift"] <= tolerance
    assert metrics["angular_momentum_drift"] <= tolerance


def composite_inertia_about_mass_centre(params):
    """With an isotropic camera centred on the bearing axis and no spin about it, the camera's
    axial spin stays zero (the joint transmits no axial torque and the camera has no gyroscopic
    term), so the satellite turns like one rigid body whose camera contributes its mass and
    I_c (1 - a a^T)."""
    axis = np.asarray(BEARING_AXIS)
    camera = params["camera_mass"]
    centroid = np.asarray(params["camera_centroid"])
    rest = bus_inertia(params) + rigid_panel_inertia(params)
    inertia = (rest.Inertia() + camera * (centroid @ centroid * np.eye(3) - np.outer(centroid, centroid))
               + params["camera_inertia"][0] * (np.eye(3) - np.outer(axis, axis)))
    centre = system_mass_centre(params)
    total = rest.Mass() + camera
    return inertia - total * (centre @ centre * np.eye(3) - np.outer(centre, centre))


def rigid_body_angular_velocity(inertia, omega0, times):
    """Euler's equations in the body frame plus the attitude; ω in the global frame."""
    def rates(t, y):
        omega, rotation = y[:3], y[3:].reshape(3, 3)
        omega_dot = np.linalg.solve(inertia, -np.cross(omega, inertia @ omega))
        skew = np.array([[0, -omega[2], omega[1]], [omega[2], 0, -omega[0]], [-omega[1], omega[0], 0]])
        return np.concatenate([omega_dot, (rotation @ skew).ravel()])

    y0 = np.concatenate([omega0, np.eye(3).ravel()])
    solution = solve_ivp(rates, (0, times[-1]), y0, t_eval=times, rtol=1e-12, atol=1e-14, method="DOP853")
    omega_body, rotations = solution.y[:3].T, solution.y[3:].T.reshape(-1, 3, 3)
    return np.einsum("tij,tj->ti", rotations, omega_body)


@pytest.mark.slow
def test_ideal_joint_turns_like_one_rigid_body():
    params = resolve({"panel_model": "rigid"})
    assert params["camera_inertia"][0] == params["camera_inertia"][1] == params["camera_inertia"][2]
    result = run(CASES["free"], "ideal", params)
    measured = result.sensor_data["bus_angular_velocity"]
    expected = rigid_body_angular_velocity(composite_inertia_about_mass_centre(params),
                                           np.asarray(params["bus_initial_angular_velocity"]),
                                           measured[:, 0])
    scale = np.linalg.norm(params["bus_initial_angular_velocity"])
    assert np.max(np.abs(measured[:, 1:4] - expected)) <= 1e-8 * scale
    # and the motion is far from trivial: ω changes by tens of percent over the run
    assert np.max(np.abs(expected - expected[0])) >= 0.1 * scale


REGRESSION = json.loads((Path(__file__).parent / "data" / "free_regression.json").read_text())
# Relative tolerances: the free case has no impacts, so it is deterministic; these leave room
# for BLAS and compiler differences between machines, not for model changes (the panel build
# is repeatable: models/panel.py fixes the eigensolver's start vector).
REGRESSION_TOLERANCE = {"bus_angular_velocity_final_rad_s": 1e-6, "panel_first_frequency_hz": 1e-6,
                        "camera_attitude_error_max_deg": 1e-4, "camera_attitude_error_final_deg": 1e-3,
                        "bearing_excursion_max_m": 1e-4, "bearing_excursion_axial_m": 1e-3}


@pytest.mark.slow
@pytest.mark.parametrize("connection", ["ideal", "magnetic"])
def test_regression_of_free_case_metrics(free_runs, connection):
    metrics = free_runs[connection].metrics
    for name, stored in REGRESSION[connection].items():
        assert metrics[name] == pytest.approx(stored, rel=REGRESSION_TOLERANCE[name]), name
