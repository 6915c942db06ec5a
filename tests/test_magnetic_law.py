"""Magnetic bearing force law (Eqs. 7-9 with PD control), against hand computations."""
import math

import pytest

from joints.magnetic_law import AxisLaw, axial_law, bearing_force, radial_law
from models.parameters import resolve


def test_force_by_hand_paper_sign():
    law = AxisLaw(ks=2.0, ki=3.0, kp=5.0, kd=7.0, sign="paper")
    # Δi = 5*0.1 + 7*0.2 = 1.9 A; F = -2*3*1.9 - 2*2*0.1 = -11.8 N
    assert law.current(0.1, 0.2) == pytest.approx(1.9)
    assert law.force(0.1, 0.2) == pytest.approx(-11.8)


def test_force_by_hand_physical_sign():
    law = AxisLaw(ks=2.0, ki=3.0, kp=5.0, kd=7.0, sign="physical")
    # F = -2*3*1.9 + 2*2*0.1 = -11.0 N: the gap-closing force pulls the rotor further out
    assert law.force(0.1, 0.2) == pytest.approx(-11.0)


@pytest.mark.parametrize("sign", ["paper", "physical"])
def test_closed_loop_gains_are_the_slope_of_the_law(sign):
    law = AxisLaw(ks=339.44e3, ki=456.57, kp=750.0, kd=0.33, sign=sign)
    x, v = 1e-5, 1e-3
    assert -(law.force(x, 0.0) - law.force(0.0, 0.0)) / x == pytest.approx(law.stiffness)
    assert -(law.force(0.0, v) - law.force(0.0, 0.0)) / v == pytest.approx(law.damping)


def test_paper_gains_per_axis():
    """docs/interpretations.md, 1-2: per radial bearing k = 1.364e6 N/m, d = 301 N s/m; axial
    k = 1.096e6 N/m, d = 592 N s/m; physical sign: radial net 5975 N/m, still stable."""
    params = resolve()
    radial, axial = radial_law(params), axial_law(params)
    assert radial.stiffness == pytest.approx(1.364e6, rel=1e-3)
    assert radial.damping == pytest.approx(301.0, rel=2e-3)
    assert axial.stiffness == pytest.approx(1.096e6, rel=1e-3)
    assert axial.damping == pytest.approx(592.0, rel=2e-3)
    physical = radial_law(resolve({"mag_sign": "physical"}))
    assert physical.stiffness == pytest.approx(5975.0, rel=1e-3)
    assert physical.damping == radial.damping


def test_bearing_force_acts_only_on_controlled_axes():
    params = resolve()
    radial, axial = radial_law(params), axial_law(params)
    u, v = (1e-4, -2e-4, 3e-4), (0.01, 0.02, -0.03)
    fx, fy, fz = bearing_force(radial, None, u, v)
    assert (fx, fy, fz) == (radial.force(u[0], v[0]), radial.force(u[1], v[1]), 0.0)
    assert bearing_force(None, axial, u, v) == (0.0, 0.0, axial.force(u[2], v[2]))
    assert math.copysign(1.0, fx) == -1.0   # restoring against +x offset and +x velocity
