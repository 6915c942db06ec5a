"""The free-floating case (Sec. 4.2): conservation laws, an independent rigid-body check, and
regression of its summary metrics."""
import json
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from models import momentum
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


def test_momentum_drift_is_relative_to_the_initial_momentum_and_none_from_rest():
    """Two bodies exchanging momentum (one gains what the other loses, plus a drift d): the
    drift is |d| over |L_G(0)| and over the bodies' Σ|p_i(0)|; from rest there is no scale."""
    steady = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    exchange = np.array([[0.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    drift = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1e-6]])
    parts = [(3.0 * steady + exchange, 2.0 * steady + exchange), (steady - exchange + drift, -exchange + drift)]
    linear, angular = momentum.momentum_drift(parts, [0.0, 0.0, 0.0])
    assert linear == pytest.approx(1e-6 / 4.0, rel=1e-9) and angular == pytest.approx(1e-6 / 2.0, rel=1e-9)
    at_rest = [(exchange, exchange), (-exchange + drift, -exchange + drift)]
    assert momentum.momentum_drift(at_rest, [0.0, 0.0, 0.0]) == (None, None)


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
# Relative tolerances, each the power of ten at least 100x the largest change measured under
# round-off (largest over both connections): the panel built and the runs made under
# OPENBLAS_CORETYPE=Prescott and Sandybridge (another SIMD path for the eigensolver and every
# BLAS call), under exudynCPPfast (EXUDYN_MODULE=fast: another build of the solver), and with the
# initial rates scaled by 1 ± 1e-15: final ω 3.9e-11, panel frequency 4.3e-12, largest and final
# attitude error 3.1e-11 and 4.8e-9, largest and axial excursion 1.9e-11 and 1.2e-9. Before the
# panel's exact Ritz projection (models/panel.py) the BLAS path alone moved the frequency by
# 1.4e-5 and the final ω by 2.9e-6.
REGRESSION_TOLERANCE = {"bus_angular_velocity_final_rad_s": 1e-8, "panel_first_frequency_hz": 1e-9,
                        "camera_attitude_error_max_deg": 1e-8, "camera_attitude_error_final_deg": 1e-6,
                        "bearing_excursion_max_m": 1e-8, "bearing_excursion_axial_m": 1e-6}


@pytest.mark.slow
@pytest.mark.parametrize("connection", ["ideal", "magnetic"])
def test_regression_of_free_case_metrics(free_runs, connection):
    """The free case has no impacts, so round-off moves its metrics only as far as measured
    above: the tolerances hold on other machines and stay far below a model change."""
    metrics = free_runs[connection].metrics
    for name, stored in REGRESSION[connection].items():
        assert metrics[name] == pytest.approx(stored, rel=REGRESSION_TOLERANCE[name]), name
