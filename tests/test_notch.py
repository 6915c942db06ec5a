"""The magnetic bearing's unbalance rejection (mag_unbalance_rejection = notch): the generalized
notch filter against its transfer function, the loop with it about the spinning camera
(stable, the notch's poles at its design rate), and in the steady scan what it does to the
controllers' input and to the force on the bus, against the rigid rotor's forced response."""
import math

import numpy as np
import pytest
from conftest import assert_refused, runs

from joints import amb
from joints.magnetic_law import notch_settings
from models.parameters import resolve
from runs.analysis import stability
from runs.analysis.harmonics import planar_harmonics
from runs.analysis.rigid_rotor import rigid_rotor_prediction
from runs.analysis.stability_review import notch_review
from runs.api import run_case
from runs.core.linearize import spinning_state_matrix


@pytest.mark.parametrize("multiple", [1.0, 2.0])
def test_notch_filter_is_its_transfer_function(multiple):
    """Alone (no loop), e = y - w of an input cos(ω t) has the amplitude |N(jω)| of
    N(s) = (s² + Ω²)/(s² + ε(A s + B Ω) + Ω²), A - iB = T: 0 at the scan frequency, within
    the error of its inputs held over a step h, which lag by half a step (ω h / 2 of the input:
    the notch's depth in a run, 0.3 % at 1 rev/s and 1 ms)."""
    rate, width, gain = 2.0 * math.pi, 2.0 * math.pi * 0.2, 0.8 - 0.3j
    notch = amb.SynchronousNotch(rate, width, [gain])
    omega, step = multiple * rate, 1e-3
    times = np.arange(0.0, 30.0, step)
    errors = []
    for t in times:
        y, v = math.cos(omega * t), -omega * math.sin(omega * t)
        errors.append(y - notch.estimate()[0][0])
        notch.advance(step, [y], [v])
    late = times > 20.0                       # 20 s: 12 time constants 2/(ε Re T) of the estimate
    amplitude = planar_harmonics(times[late], np.column_stack([errors, np.zeros(len(times))])[late], omega,
                                 orders=(1,))[0].amplitude
    s = 1j * omega
    expected = abs((s * s + rate * rate) / (s * s + width * (gain.real * s - gain.imag * rate) + rate * rate))
    assert amplitude == pytest.approx(expected, abs=0.55 * omega * step)


def test_loop_with_the_notch_is_stable_about_the_spinning_camera():
    """The continuous loop about the camera spinning at 1 rev/s with the notch on the four radial
    axes is stable, and the notch's poles converge near the design rate ε/2 (T = 1/S of the
    single axis; the camera's tilt couples the axes, within 15 %)."""
    params = resolve({"panel_model": "rigid"})
    review = notch_review(params, stability.controllers(params)["continuous"], spinning_state_matrix)
    assert review["stable"] and review["actuation_mismatch"] < 1e-6
    assert len(review["notch_poles"]) == 4
    for pole in review["notch_poles"]:
        assert pole["frequency_hz"] == pytest.approx(1.0, rel=0.01)
        assert pole["real"] == pytest.approx(review["design_real"], rel=0.15)


@pytest.fixture(scope="module")
def scans():
    short = {"panel_model": "rigid", "scan_duration": 8.0, "scan_transient_duration": 6.0}
    return {case: run_case(case, "magnetic", **short) for case in ("scan", "scan_notch")}


def seen_fraction(result, start: float) -> float:
    """The 1x amplitude of what the lower radial controller sees (displacement less the notch's
    estimate) over that of the displacement, from `start` [s]."""
    notch = result.sensor_data["bearing_notch"]        # t, w of the four radial axes, their displacements
    window = notch[notch[:, 0] >= start]
    rate = result.metrics["scan_rate_reached_rad_s"]
    seen = planar_harmonics(window[:, 0], window[:, 5:7] - window[:, 1:3], rate)[0].amplitude
    return seen / planar_harmonics(window[:, 0], window[:, 5:7], rate)[0].amplitude


def force_ratio(off, on) -> tuple[float, float]:
    """(measured, rigid rotor's) 1x force on the bus with the notch over without."""
    predicted = rigid_rotor_prediction(on.parameters, True)[0] / rigid_rotor_prediction(on.parameters, False)[0]
    return on.metrics["bearing_force_1x_n"] / off.metrics["bearing_force_1x_n"], predicted


@pytest.mark.slow
def test_notch_removes_the_unbalance_from_the_controllers_input(scans):
    """In the window (from 6 s) the 1x part of what the radial controllers see is below the
    residual of the estimate's convergence, exp(-ε t/2) at the window's start."""
    result = scans["scan_notch"]
    assert seen_fraction(result, 6.0) < math.exp(-notch_settings(result.parameters)[1] / 2.0 * 6.0)


@pytest.mark.slow
def test_force_on_the_bus_is_the_rigid_rotors_with_and_without_the_notch(scans):
    """The stators' passive stiffness still carries the unbalance at 1 rev/s (far below the rotor's
    34 Hz mode on it): the 1x force with the notch over without is the rigid rotor's ratio (2 %),
    about 1.04, not a small fraction; the camera's error grows."""
    off, on = scans["scan"], scans["scan_notch"]
    measured, predicted = force_ratio(off, on)
    assert measured == pytest.approx(predicted, rel=0.02)
    assert on.metrics["camera_attitude_error_rms_deg"] > 1.3 * off.metrics["camera_attitude_error_rms_deg"]


@pytest.mark.slow
@pytest.mark.parametrize("setting, message", [
    ("mag_notch_bandwidth_hz=2", "narrower"),
    ("mag_notch_bandwidth_hz=-1", "mag_notch_bandwidth_hz"),
    ("mag_unbalance_rejection=maybe", "mag_unbalance_rejection"),
    ("mag_sign=physical", "multivariable"),
])
def test_bad_notch_settings_are_refused(tmp_path, setting, message):
    result = runs("scan_notch", "--out", str(tmp_path), "--set", setting)
    assert_refused(result, message)
    assert not any(tmp_path.iterdir())


@pytest.mark.slow
def test_digital_notch_removes_the_unbalance_from_the_controllers_input():
    """The same with the digital controller (the notch on the samples, before the PD): below the
    estimate's residual at the window's start, and the force ratio the rigid rotor's (2 %)."""
    short = {"panel_model": "rigid", "scan_duration": 8.0, "scan_transient_duration": 6.0, "mag_controller": "digital"}
    off, on = (run_case(case, "magnetic", **short) for case in ("scan", "scan_notch"))
    assert seen_fraction(on, 6.0) < math.exp(-notch_settings(on.parameters)[1] / 2.0 * 6.0)
    measured, predicted = force_ratio(off, on)
    assert measured == pytest.approx(predicted, rel=0.02)
