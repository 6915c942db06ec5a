"""The rotating scan (docs/scan.md): unbalance defaults from ISO 21940-11, the scanning camera's
mass distribution, the sampled PI speed loop, the attitude law, and the physics of the scan
cases against independent numbers: momentum in a free spin-up, the bus's counter-rotation, the
unbalance reactions U_s Ω² and U_d Ω², a controlled bus that holds, and a maneuver tracked with
the error the control bandwidth predicts."""
import math

import numpy as np
import pytest
from conftest import assert_refused, runs
from scipy.integrate import solve_ivp

from models import scan
from models.maneuvers import profile
from models.parameters import PARAMETERS, resolve
from models.satellite import camera_inertia, rigid_system_inertia, system_mass_centre
from runs.analysis.harmonics import planar_harmonics
from runs.core.run_summary import momentum_parts
from runs.core import simulate
from runs.core.cases import CASES

BALANCED = {"camera_static_unbalance": 0.0, "camera_dynamic_unbalance": 0.0}
HEAVY_BUS = {"bus_mass": 1e9, "bus_inertia": (1e12, 1e12, 1e12), "panel_model": "rigid"}


def test_unbalance_defaults_follow_iso_21940_11_grade_g_2_5():
    """e_per = G / Ω = 2.5 mm/s / (2π rad/s) = 0.398 mm, U_s = m e_per = 30 kg · 0.398 mm; the
    couple: U_s / 2 at each end of the solid cylinder with the camera's mass and inertias
    (r² = 2 I_a / m = 2/3 m², h² = 12 I_t / m - 3 r² = 2 m²), U_d = U_s h / 2."""
    params = resolve()
    assert params["scan_rate"] == pytest.approx(2 * math.pi)
    static = 30.0 * 2.5e-3 / (2 * math.pi)
    assert params["camera_static_unbalance"] == pytest.approx(static, rel=1e-12)
    assert params["camera_static_unbalance"] / params["camera_mass"] == pytest.approx(0.3979e-3, rel=1e-4)
    assert params["camera_dynamic_unbalance"] == pytest.approx(static * math.sqrt(2.0) / 2.0, rel=1e-12)
    for name in ("drive", "scan_rate", "camera_static_unbalance", "friction_coefficient", "attitude_bandwidth_hz"):
        assert PARAMETERS[name].unit and PARAMETERS[name].source


def test_scanning_camera_mass_distribution():
    """Without unbalance the camera is the Table 1 camera exactly; with it the centroid sits
    U_s / m from the axis at the static phase and the tensor has the couple's products."""
    params = resolve({"camera_static_unbalance_phase": 0.5, "camera_dynamic_unbalance_phase": -1.0})
    balanced = camera_inertia(params)
    assert np.array_equal(camera_inertia({**params, **BALANCED}, unbalanced=True).Inertia(), balanced.Inertia())
    body = camera_inertia(params, unbalanced=True)
    e = params["camera_static_unbalance"] / params["camera_mass"]
    np.testing.assert_allclose(body.COM(), [e * math.cos(0.5), e * math.sin(0.5), 0.0], rtol=1e-12)
    tensor = body.InertiaCOM()
    couple = params["camera_dynamic_unbalance"]
    assert (tensor[0, 2], tensor[1, 2]) == pytest.approx((-couple * math.cos(-1.0), -couple * math.sin(-1.0)))
    assert scan.unbalance_problems(params) == []
    assert scan.unbalance_problems({**params, "camera_dynamic_unbalance": 20.0})


def test_speed_loop_saturates_without_winding_up_and_repeats_a_redone_step():
    loop = scan.SpeedLoop(kp=100.0, ki=1000.0, limit=5.0)
    assert loop.torque(0.0, 6.0) == 5.0
    for k in range(1, 100):           # saturated: the integral is frozen
        assert loop.torque(k * 1e-3, 6.0 - k * 5e-4) == 5.0
    assert loop.integral == 0.0 and loop.saturated_time == pytest.approx(0.099)
    first = loop.torque(0.1, 1e-3)    # inside the band: the integral runs again
    assert loop.torque(0.1, 1e-3) == first            # a redone step gets the same torque
    assert loop.torque(0.101, 1e-3) == pytest.approx(100.0 * 1e-3 + 1000.0 * 1e-3 * 1e-3)


def test_attitude_law_signs_and_feedforward():
    """No error and no feed-forward: no torque; an error about x gives -J K_P φ; with the
    feed-forward, a rigid body turning at ω with a spinning payload h gets ω × (J ω + h) plus
    J α_c and the motor's torque about z."""
    inertia = [[1500.0, 10.0, 0.0], [10.0, 1400.0, 5.0], [0.0, 5.0, 800.0]]
    gains = scan.pd_gains(0.05, 0.7)
    assert gains == pytest.approx(((2 * math.pi * 0.05) ** 2, 2 * 0.7 * 2 * math.pi * 0.05))
    hold = (scan.axis_rotation(0, 0.0), [0.0] * 3, [0.0] * 3)
    assert scan.attitude_torque(inertia, scan.axis_rotation(0, 0.0), [0.0] * 3, hold, gains, 0.0, [0.0] * 3, 0.0,
                                10.0) == [0.0, 0.0, 0.0]
    tilted = scan.attitude_torque(inertia, scan.axis_rotation(0, 1e-3), [0.0] * 3, hold, gains, 0.0, [0.0] * 3,
                                  0.0, 10.0)
    np.testing.assert_allclose(tilted, -np.asarray(inertia) @ [gains[0] * 1e-3, 0.0, 0.0], rtol=1e-6)
    omega, spin, alpha = np.array([0.01, 0.0, 0.0]), np.array([0.0, 0.0, 62.8]), np.array([2e-3, 0.0, 0.0])
    moving = (scan.axis_rotation(0, 0.0), list(omega), list(alpha))
    torque = scan.attitude_torque(inertia, scan.axis_rotation(0, 0.0), list(omega), moving, gains, 1.0, list(spin),
                                  2.0, 100.0)
    expected = np.asarray(inertia) @ alpha + np.cross(omega, np.asarray(inertia) @ omega + spin) + [0.0, 0.0, 2.0]
    np.testing.assert_allclose(torque, expected, rtol=1e-12)
    assert max(scan.attitude_torque(inertia, scan.axis_rotation(0, 0.3), [0.0] * 3, hold, gains, 0.0, [0.0] * 3,
                                    0.0, 0.2)) <= 0.2


def test_planar_harmonics_by_hand():
    t = np.arange(0.0, 7.3, 0.01)
    rate = 6.0
    xy = np.stack([2.0 * np.cos(rate * t) + 0.3 * np.cos(2 * rate * t) + 0.1 * t,
                   2.0 * np.sin(rate * t) - 0.3 * np.sin(2 * rate * t)], axis=1)
    first, second = planar_harmonics(t, xy, rate)
    assert (first.forward, first.backward, first.amplitude) == pytest.approx((2.0, 0.0, 2.0), abs=1e-9)
    assert (second.forward, second.backward) == pytest.approx((0.0, 0.3), abs=1e-9)
    line = planar_harmonics(t, np.stack([np.cos(rate * t), 0 * t], axis=1), rate)[0]
    assert (line.forward, line.backward, line.amplitude) == pytest.approx((0.5, 0.5, 1.0), abs=1e-9)


def _angular_momentum_error(result, model, params):
    parts = momentum_parts(result.sensor_data, model.bodies)
    linear = sum(p for p, _ in parts)
    angular = sum(a for _, a in parts) - np.cross(system_mass_centre(params), linear)
    return np.max(np.linalg.norm(angular - angular[0], axis=1)), np.max(np.linalg.norm(linear - linear[0], axis=1))


@pytest.mark.slow
def test_free_spinup_conserves_momentum_and_counter_rotates_the_bus():
    """scan_spinup, drive = free, ideal joint: the motor's torque pair is internal, so the
    total angular momentum stays 0 (relative to the camera's final spin momentum J_a Ω), and
    at the end the bus turns at -I_sys⁻¹ J_a Ω e_z with I_sys the rigid satellite's inertia.
    Euler-parameter generalized-α carries an O((Ω h)²) error in a spinning body's momentum
    (2.4e-8 at h = 1e-4 s here, docs/scan.md), so the run takes h = 5e-5 s and a 1.3 s spin-up."""
    params = resolve({"drive": "free", "panel_model": "rigid", "step_size": 5e-5, "scan_motor_torque_limit": 50.0,
                      "scan_spinup_duration": 2.0, "scan_transient_duration": 0.5, "pointing_window": 0.1})
    model = simulate.assemble(CASES["scan_spinup"], "ideal", params)
    result = simulate.run(CASES["scan_spinup"], "ideal", params)
    spin = result.metrics["scan_rate_reached_rad_s"]
    assert spin == pytest.approx(params["scan_rate"], rel=1e-4)
    momentum = params["camera_inertia"][2] * spin
    angular, linear = _angular_momentum_error(result, model, params)
    assert result.metrics["angular_momentum_drift"] is None and result.metrics["linear_momentum_drift"] is None
    assert angular <= 1e-8 * momentum
    assert linear <= 1e-8 * params["camera_static_unbalance"] * spin     # the centroid's circling momentum
    expected = -np.linalg.solve(rigid_system_inertia(params), [0.0, 0.0, momentum])
    final = np.asarray(result.metrics["bus_angular_velocity_final_rad_s"])
    assert np.linalg.norm(final - expected) <= 0.01 * np.linalg.norm(expected)


@pytest.fixture(scope="module")
def unbalanced_scans():
    """Steady scan on a bus too heavy to move (so the camera turns about a fixed axis), ideal
    joint: static unbalance alone, dynamic unbalance alone."""
    base = {**HEAVY_BUS, "scan_duration": 6.0, "scan_transient_duration": 1.0}
    return {kind: simulate.run(CASES["scan"], "ideal", resolve({**base, **overrides}))
            for kind, overrides in (("static", {"camera_dynamic_unbalance": 0.0}),
                                    ("dynamic", {"camera_static_unbalance": 0.0}))}


@pytest.mark.slow
def test_static_unbalance_reaction_is_u_s_omega_squared(unbalanced_scans):
    result = unbalanced_scans["static"]
    params = result.parameters
    expected = params["camera_static_unbalance"] * params["scan_rate"] ** 2
    assert result.metrics["bearing_force_1x_n"] == pytest.approx(expected, rel=0.01)
    assert result.metrics["bearing_force_1x_forward_share"] > 0.999     # it turns with the camera
    assert result.metrics["bearing_force_2x_n"] < 1e-3 * expected
    # its moment about the bearing centre: the force at the centroid, 0.25 m above the centre
    arm = params["camera_centroid"][2] - params["bearing_center_z"]
    assert result.metrics["bearing_moment_1x_nm"] == pytest.approx(expected * arm, rel=0.01)


@pytest.mark.slow
def test_dynamic_unbalance_reaction_moment_is_u_d_omega_squared(unbalanced_scans):
    result = unbalanced_scans["dynamic"]
    params = result.parameters
    expected = params["camera_dynamic_unbalance"] * params["scan_rate"] ** 2
    assert result.metrics["bearing_moment_1x_nm"] == pytest.approx(expected, rel=0.01)
    assert result.metrics["bearing_force_1x_n"] < 1e-6 * expected


@pytest.mark.parametrize("connection", ["ideal", "magnetic"])
def test_controlled_bus_holds_without_disturbance(connection):
    """A balanced camera scanning: nothing disturbs the bus, so the controller keeps it on its
    commanded attitude to round-off."""
    result = simulate.run(CASES["scan"], connection, resolve({**BALANCED, "scan_duration": 3.0}))
    assert result.metrics["bus_attitude_error_max_deg"] <= 1e-9
    assert result.metrics["camera_attitude_error_max_deg"] <= 1e-9


def _predicted_error(params, times):
    """The PD loop's error without feed-forward: e'' + K_D e' + K_P e = -α_c(t), from rest."""
    kp, kd = scan.pd_gains(params["attitude_bandwidth_hz"], params["attitude_damping_ratio"])
    alpha = profile("sinusoidal", params)

    def rates(t, y):
        return [y[1], -alpha(t)[2] - kd * y[1] - kp * y[0]]

    solution = solve_ivp(rates, (0.0, times[-1]), [0.0, 0.0], t_eval=times, rtol=1e-10, atol=1e-14, max_step=0.05)
    return np.degrees(solution.y[0])


@pytest.mark.slow
def test_controlled_maneuver_error_is_what_the_bandwidth_predicts():
    """sinusoidal_controlled, ideal joint, rigid panel: with the PD alone the bus lags the 20 deg
    maneuver by the error of the closed loop's second-order model driven by the commanded
    acceleration (peak 1.18 deg at 0.05 Hz); with the feed-forward it tracks (2e-4 deg: the
    unmodelled gyroscopic terms of a rigid body, and the step's zero-order hold)."""
    base = {"panel_model": "rigid", "settle_duration": 5.0}
    alone = simulate.run(CASES["sinusoidal_controlled"], "ideal",
                         resolve({**base, "attitude_feedforward_fraction": 0.0}))
    times = alone.sensor_data["bus_attitude"][:, 0]
    predicted = _predicted_error(alone.parameters, times)
    commanded = np.degrees(profile("sinusoidal", alone.parameters, vectorized=True)(times)[0])
    lag = alone.sensor_data["bus_attitude"][:, 1] - commanded
    assert np.max(np.abs(predicted)) == pytest.approx(alone.metrics["bus_attitude_error_max_deg"], rel=0.02)
    assert np.max(np.abs(lag - predicted)) <= 0.02 * np.max(np.abs(predicted))
    tracked = simulate.run(CASES["sinusoidal_controlled"], "ideal", resolve(base))
    assert tracked.metrics["bus_attitude_error_max_deg"] <= 1e-3 * np.max(np.abs(predicted))


def test_a_torque_limit_too_small_is_a_result_not_an_error():
    """A motor that cannot reach scan_rate in the run: the run finishes and says how far it got."""
    with pytest.warns(UserWarning, match="% of scan_rate"):
        metrics = simulate.run(CASES["scan_spinup"], "ideal", resolve({"scan_motor_torque_limit": 0.5,
                                                                       "scan_spinup_duration": 2.0,
                                                                       "panel_model": "rigid"})).metrics
    # constant torque from rest: Ω = T t / J_a (plus 1 %: the bus turns the other way)
    assert metrics["scan_rate_reached_rad_s"] == pytest.approx(0.5 * 2.0 / 10.0, rel=0.05)


@pytest.mark.slow
@pytest.mark.parametrize("setting, message", [
    ("scan_rate=1e4", "scan_rate = 10000 rad/s"),
    ("scan_motor_kp=-1", "scan_motor_kp = -1"),
    ("scan_motor_ki=1e9", "scan_motor_ki = 1e+09"),
    ("scan_motor_torque_limit=0", "scan_motor_torque_limit = 0"),
    ("camera_static_unbalance=-0.01", "camera_static_unbalance = -0.01"),
    ("camera_dynamic_unbalance=30", "principal moments"),
    ("attitude_bandwidth_hz=0", "attitude_bandwidth_hz = 0"),
    ("attitude_torque_limit=-1", "attitude_torque_limit = -1"),
    ("drive=controlled", "free case's bus can only be free"),
])
def test_bad_scan_input_is_one_line_and_exit_2(setting, message):
    case = "free" if setting.startswith("drive") else "scan"
    assert_refused(runs(case, "--connection", "ideal", "--set", setting), message)


def test_friction_acts_outside_the_papers_cases_only():
    """bearing_friction = auto keeps the paper's cases on the paper's normal-only contact law (their
    comparison unchanged) and puts friction into the scan cases; on and off choose everywhere."""
    from joints.contact import friction_law
    from runs.core.cases import settled

    params = resolve()
    for name in ("free", "sinusoidal", "polynomial", "flywheel", "flywheel_spin", "sinusoidal_controlled"):
        assert friction_law(settled(CASES[name], params)) is None, name
    for name in ("scan", "scan_spinup", "scan_maneuver"):
        assert friction_law(settled(CASES[name], params)).coefficient == params["friction_coefficient"], name
    assert friction_law(settled(CASES["free"], {**params, "bearing_friction": "on"})) is not None
    assert friction_law(settled(CASES["scan"], {**params, "bearing_friction": "off"})) is None
