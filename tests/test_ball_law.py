"""The ball-bearing pair's law (joints/ball_law.py) against closed forms: the preloaded pair's
stiffness, Palmgren's deflection, the separation of the off-loaded bearing, the spring preload,
the unpreloaded bearing with play, and the kinematic frequencies."""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from joints.ball_law import BallPair, kinematic_frequencies, pair_stiffness
from models.parameters import resolve

NOMINAL = {"ball_waviness_amplitude": 0.0, "ball_diameter_variation": 0.0}


def _axial(pair, side, uz):
    return pair.state(side, [0.0, 0.0, uz, 0.0, 0.0]).force[2]


def test_preloaded_pair_stiffness_matches_the_closed_forms():
    """Q = F_p / (Z sin α0), k_n = 1.5 K^(2/3) Q^(1/3): K_a = 2 Z k_n sin²α0, K_r = Z k_n cos²α0 (1 %)."""
    params = resolve()
    pair = BallPair(params)
    b = pair.balls
    q = params["ball_preload"] / (b.count * math.sin(b.angle))
    k_n = 1.5 * b.stiffness ** (2.0 / 3.0) * q ** (1.0 / 3.0)
    stiffness = pair_stiffness(pair, params["bearing_span"])
    assert stiffness[2, 2] == pytest.approx(2 * b.count * k_n * math.sin(b.angle) ** 2, rel=0.01)
    assert stiffness[0, 0] == pytest.approx(b.count * k_n * math.cos(b.angle) ** 2, rel=0.01)
    assert stiffness[0, 0] / stiffness[2, 2] == pytest.approx(1.0 / (2.0 * math.tan(b.angle) ** 2), rel=0.01)
    # back to back: the pressure centres lie outside the span, so the tilt stiffness exceeds K_r (L/2)²
    assert stiffness[3, 3] > stiffness[0, 0] * (0.5 * params["bearing_span"]) ** 2 * 1.1


@pytest.mark.parametrize("load", [50.0, 500.0, 2000.0])
def test_axial_deflection_of_one_bearing_matches_palmgren(load):
    """Palmgren (Harris & Kotzalas 2007): δ_a = 0.00044 / sin α0 (Q² / D)^(1/3) mm, Q = F_a / (Z sin α0)
    [N], D [mm], for one unpreloaded bearing under the axial load F_a: within 3 %."""
    params = resolve({**NOMINAL, "ball_preload": 0.0})
    pair = BallPair(params)
    b = pair.balls
    deflection = brentq(lambda uz: -_axial(pair, 0, uz) - load, 0.0, 1e-3, xtol=1e-15)
    q = load / (b.count * math.sin(b.angle))
    palmgren = 0.00044 / math.sin(b.angle) * (q * q / (b.ball * 1e3)) ** (1.0 / 3.0) * 1e-3
    assert deflection == pytest.approx(palmgren, rel=0.03)


def test_rigid_preload_unloads_the_other_bearing_at_two_to_the_one_and_a_half_preloads():
    """Under an external axial load F on the journal the off-loaded bearing separates at
    F = 2^1.5 F_p (its balls' deflection reaches zero as the other one's doubles): within 2 %."""
    params = resolve(NOMINAL)
    pair = BallPair(params)
    separation = 2.0 ** 1.5 * params["ball_preload"]

    def upper_load(external):
        uz = brentq(lambda u: _axial(pair, 0, u) + _axial(pair, 1, u) + external, -1e-3, 1e-3, xtol=1e-15)
        return pair.state(1, [0.0, 0.0, uz, 0.0, 0.0]).axial_load

    assert upper_load(0.0) == pytest.approx(params["ball_preload"], rel=1e-9)
    assert upper_load(0.98 * separation) > 0.0
    assert upper_load(1.02 * separation) == 0.0


def test_spring_preload_puts_the_spring_in_series_with_the_floating_bearing():
    """With the upper outer ring on a spring k_s the axial stiffness is the fixed bearing's
    Z k_n sin²α0 plus the floating one's in series with the spring; at rest both carry F_p."""
    params = resolve({**NOMINAL, "ball_preload_mode": "spring"})
    pair = BallPair(params)
    b = pair.balls
    single = pair_stiffness(BallPair(resolve(NOMINAL)), params["bearing_span"])[2, 2] / 2.0
    spring = params["ball_preload_spring_stiffness"]
    axial = pair_stiffness(pair, params["bearing_span"])[2, 2]
    assert axial == pytest.approx(single + single * spring / (single + spring), rel=1e-6)
    assert pair.state(1, np.zeros(5)).axial_load == pytest.approx(params["ball_preload"], rel=1e-9)
    # a 10 µm axial offset changes the floating bearing's load by about k_s times it, not K_a times it
    loaded = pair.state(1, [0.0, 0.0, -10e-6, 0.0, 0.0]).axial_load - params["ball_preload"]
    assert loaded == pytest.approx(spring * 10e-6, rel=0.05)
    assert b.count == params["ball_count"]


def test_without_preload_only_the_balls_that_close_the_play_carry():
    """Preload 0 and radial play c: a radial offset below c loads no ball; beyond it only the
    balls facing the offset carry (within ±acos(c/u) of it), and the force is zero at rest."""
    play = 5e-6
    params = resolve({**NOMINAL, "ball_preload": 0.0, "ball_radial_clearance": play})
    pair = BallPair(params)
    assert not pair.state(0, np.zeros(5)).loads.any()
    assert not pair.state(0, [0.9 * play, 0.0, 0.0, 0.0, 0.0]).loads.any()
    state = pair.state(0, [2.0 * play, 0.0, 0.0, 0.0, 0.0])
    psi = pair.azimuths(0.0)
    loaded = state.loads > 0.0
    assert np.all(np.abs(np.angle(np.exp(1j * psi[loaded]))) < math.acos(0.5) + 1e-9)
    assert loaded.sum() == np.sum(np.cos(psi) > 0.5)
    assert state.force[0] < 0.0 and abs(state.force[1]) < 1e-9 * abs(state.force[0])


def test_kinematic_frequencies_of_the_default_bearing():
    """r = D cos α0 / d_m; BPFO + BPFI = Z f_r and FTF = BPFO / Z (Harris & Kotzalas 2007)."""
    pair = BallPair(resolve())
    f = kinematic_frequencies(1.0, pair.balls)
    assert f["bpfo"] + f["bpfi"] == pytest.approx(pair.balls.count)
    assert f["ftf"] == pytest.approx(f["bpfo"] / pair.balls.count)
    assert f["bsf"] == pytest.approx(65e-3 / (2 * 7.938e-3) * (1 - (7.938 / 65 * math.cos(math.radians(15))) ** 2))


def test_the_force_is_the_gradient_of_the_hertz_energy():
    """The law's force and tangent are consistent: -∂force/∂x by central differences equals the
    tangent (5 x 5) at an offset and tilt that unload part of the balls."""
    pair = BallPair(resolve())
    x = np.array([3e-6, -1e-6, 2e-6, 1e-5, -2e-5])
    numeric = np.empty((5, 5))
    for i in range(5):
        step = np.zeros(5)
        step[i] = 1e-9
        numeric[:, i] = -(pair.state(0, x + step, 0.3).force - pair.state(0, x - step, 0.3).force) / 2e-9
    assert numeric == pytest.approx(pair.state(0, x, 0.3).tangent, rel=1e-5, abs=1e-3 * np.abs(numeric).max())


def test_the_step_hooks_placement_of_balls_and_waviness_is_the_direct_one():
    """The law's one-product placement of the balls and form errors (its step-hook cost) equals
    the balls' azimuths and form_error computed directly, at several spin angles."""
    pair = BallPair(resolve())
    for angle in (0.0, 0.7, 123.4):
        basis, products, errors = pair._placed(angle, True)
        psi = pair.azimuths(angle)
        assert basis[1] == pytest.approx(np.cos(psi), abs=1e-12)
        assert products[4] == pytest.approx(np.cos(psi) * np.sin(psi), abs=1e-12)
        assert errors == pytest.approx(pair.offset + pair.form_error(angle), abs=1e-18)


def test_line_amplitudes_recover_a_known_signal():
    """runs.analysis.ball_pass: the least-squares line amplitudes of a sum of sinusoids at
    non-harmonic frequencies, with an offset and a drift, are each one's amplitude."""
    from runs.analysis.ball_pass import line_amplitudes

    t = np.arange(0.0, 8.0, 0.004)
    signal = 0.3 + 0.01 * t + 2.0 * np.cos(2 * np.pi * 9.26 * t + 0.4) + 0.5 * np.sin(2 * np.pi * 11.74 * t)
    assert line_amplitudes(t, signal, (9.26, 11.74)) == pytest.approx([2.0, 0.5], rel=1e-9)
