"""Small-amplitude modes of the camera on its magnetic bearings in the assembled model.

The bus is made quasi-rigid-ground (huge mass and inertia) so the modes are those of the
30 kg camera on two radial bearings L apart and one axial bearing; the analytic values follow
from the closed-loop stiffnesses of the force law and Table 1's camera mass and inertia."""
import numpy as np
import pytest

from conftest import HEAVY_BUS
from joints.magnetic_law import axial_law, radial_law
from models.geometry import radial_bearing_positions
from models.parameters import resolve
from runs.core.cases import CASES
from runs.core.simulate import assemble


def analytic_frequencies_hz(params):
    """Axial: k_a/m. Radial, per plane: translation x and tilt about y coupled through the
    bearings' lever arms d_i = z_i - z_camera: K = k [[2, Σd], [Σd, Σd²]], M = diag(m, I)."""
    m, inertia = params["camera_mass"], params["camera_inertia"][1]
    k = radial_law(params).stiffness
    arms = [z[2] - params["camera_centroid"][2] for z in radial_bearing_positions(params)]
    stiffness = k * np.array([[2.0, sum(arms)], [sum(arms), sum(a * a for a in arms)]])
    radial = np.sqrt(np.linalg.eigvals(np.linalg.solve(np.diag([m, inertia]), stiffness)).real)
    axial = np.sqrt(axial_law(params).stiffness / m)
    return np.sort([axial, *radial, *radial]) / (2 * np.pi)


@pytest.mark.parametrize("sign", ["paper", "physical"])
def test_bearing_eigenfrequencies(sign):
    params = resolve({**HEAVY_BUS, "mag_sign": sign})
    model = assemble(CASES["free"], "magnetic", params)
    frequencies, _ = model.mbs.ComputeODE2Eigenvalues(convert2Frequencies=True)
    elastic = sorted(f for f in frequencies if f > 0.05)
    expected = analytic_frequencies_hz(params)
    assert len(elastic) == len(expected)
    assert np.allclose(elastic, expected, rtol=1e-5)


def test_axial_mode_damping_ratio():
    """The PD derivative gain gives the axial mode ζ = d / (2 sqrt(k m))."""
    params = resolve(HEAVY_BUS)
    model = assemble(CASES["free"], "magnetic", params)
    eigenvalues, _ = model.mbs.ComputeODE2Eigenvalues(computeComplexEigenvalues=True,
                                                     useAbsoluteValues=False)
    law, m = axial_law(params), params["camera_mass"]
    omega_n = np.sqrt(law.stiffness / m)
    damped = [e for e in eigenvalues if abs(abs(e) - omega_n) < 0.01 * omega_n]
    assert damped, "axial mode not found"
    zeta = -damped[0].real / abs(damped[0])
    assert zeta == pytest.approx(law.damping / (2 * np.sqrt(law.stiffness * m)), rel=1e-4)
