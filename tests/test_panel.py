"""Checks of the flexible panel: Table 1 data, plate frequency, cache, momentum, Exudyn coupling."""

import numpy as np
import pytest
import exudyn as exu
import exudyn.itemInterface as eii
from numpy.polynomial import legendre
from scipy.linalg import eigh
from scipy.spatial.transform import Rotation

from models import panel, parameters
from exudyn.FEM import FEMinterface

PARAMS = parameters.resolve()


@pytest.fixture(scope="module")
def model():
    return panel.reduced_panel(PARAMS)


def kirchhoff_plate_first_frequency_hz(params, order=12):
    """Ritz solution of the clamped-free Kirchhoff plate: w = x^2 P_i(x) P_j(y), Legendre P.

    The converged reference the FE model must approach (the beam formula ignores the
    anticlastic curvature the free edges allow).
    """
    length, width, t = params["panel_length"], params["panel_width"], panel.panel_thickness(params)
    nu = params["panel_poisson_ratio"]
    stiffness = params["panel_youngs_modulus"] * t**3 / (12 * (1 - nu**2))
    nodes, weights = legendre.leggauss(2 * order + 4)
    x, wx = 0.5 * length * (nodes + 1), 0.5 * length * weights
    sx, sy = 2 / length, 2 / width
    eye = np.eye(order)
    p = [legendre.legval(nodes, legendre.legder(eye, d)) for d in range(3)]  # P_i^(d) at the nodes
    fx = [x**2 * p[0], 2 * x * p[0] + x**2 * sx * p[1], 2 * p[0] + 4 * x * sx * p[1] + x**2 * sx**2 * p[2]]
    fy = [p[0], sy * p[1], sy**2 * p[2]]

    def gram(f, g, w):
        return (f * w) @ g.T

    ax = {(a, b): gram(fx[a], fx[b], wx) for a in range(3) for b in range(3)}
    ay = {(a, b): gram(fy[a], fy[b], 0.5 * width * weights) for a in range(3) for b in range(3)}

    def tensor(a, b):
        return np.einsum("ik,jl->ijkl", ax[a], ay[b]).reshape(order**2, order**2)

    k = stiffness * (tensor((2, 2), (0, 0)) + tensor((0, 0), (2, 2))
                     + nu * (tensor((2, 0), (0, 2)) + tensor((0, 2), (2, 0))) + 2 * (1 - nu) * tensor((1, 1), (1, 1)))
    m = params["panel_density"] * t * tensor((0, 0), (0, 0))
    return np.sqrt(eigh(k, m, eigvals_only=True, subset_by_index=(0, 0))[0]) / (2 * np.pi)


def test_thickness_and_rigid_plate_match_table_1():
    assert panel.panel_thickness(PARAMS) == pytest.approx(3.4e-3, rel=0.01)
    mass, centroid, inertia = panel.rigid_panel_inertia(PARAMS)
    about_origin = inertia + mass * (centroid @ centroid * np.eye(3) - np.outer(centroid, centroid))
    assert mass == PARAMS["panel_mass"]
    np.testing.assert_allclose(centroid, PARAMS["panel_centroid_check"], atol=1e-12)
    np.testing.assert_allclose(np.diag(about_origin), PARAMS["panel_inertia_check"], rtol=1e-3)


def test_mass_and_centroid(model):
    assert model.mass == pytest.approx(PARAMS["panel_mass"], rel=1e-9)
    np.testing.assert_allclose(model.centroid, PARAMS["panel_centroid_check"], atol=1e-9)


def test_inertia_about_origin(model):
    # Table 1 rounds to 2 decimals, and its Ixx = 7.77 is 0.096 % above the uniform plate's 7.7625.
    np.testing.assert_allclose(np.diag(model.inertia_about_origin), PARAMS["panel_inertia_check"], rtol=1e-3)
    # P2 tets interpolate x exactly and integrate x^2 exactly: the FE inertia is the plate's.
    mass, centroid, inertia = panel.rigid_panel_inertia(PARAMS)
    exact = inertia + mass * (centroid @ centroid * np.eye(3) - np.outer(centroid, centroid))
    np.testing.assert_allclose(model.inertia_about_origin, exact, rtol=1e-9, atol=1e-9 * exact.max())
    np.testing.assert_allclose(model.inertia_about_origin, model.cms.inertiaLocal, atol=1e-9 * exact.max())


def test_first_bending_frequency(model):
    """Against the beam formula with D, 3 %: the real plate is 2.7 % below it (anticlastic
    curvature at the free edges) and the tet mesh is stiff by about 1 %, so the FE value sits
    about 1.6 % below. Against the converged Kirchhoff plate (Ritz): the mesh converges from
    above and is within 2 % of it at panel_mesh_size."""
    beam = panel.plate_first_bending_frequency_hz(PARAMS)
    plate = kirchhoff_plate_first_frequency_hz(PARAMS)
    assert plate / beam == pytest.approx(0.973, abs=0.003)
    assert model.first_frequency_hz == pytest.approx(beam, rel=0.03)
    assert plate < model.first_frequency_hz < 1.02 * plate
    assert 0.3 < model.first_frequency_hz < 2.0  # docs/interpretations.md, 5: realistic range of such panels
    # The modes are the Ritz vectors of their span: M-orthonormal, and the reduced stiffness is
    # the diagonal of the Ritz values, which are the model's frequencies.
    np.testing.assert_allclose(model.cms.massMatrixReduced, np.eye(model.mode_count), atol=1e-12)
    np.testing.assert_allclose(model.cms.stiffnessMatrixReduced, np.diag((2 * np.pi * model.frequencies_hz)**2),
                               rtol=1e-15, atol=0)


def test_projection_is_exact_where_float64_cancels():
    """A chain of 1e12 springs (a thin plate's stiff directions) grounded by unit springs, and
    nearly rigid vectors: x^T K x cancels terms of 1e12 down to about 1e3, where float64 loses
    about 7 digits, in an order that depends on the BLAS kernel. The double-double projection
    is the exact rational value rounded, to 2 ulp."""
    from fractions import Fraction
    import scipy.sparse

    n = 400
    rng = np.random.default_rng(4)
    difference = scipy.sparse.diags([np.ones(n - 1), -np.ones(n - 1)], [0, 1], shape=(n - 1, n))
    stiffness = (1e12 * difference.T @ difference + scipy.sparse.identity(n)).tocsr()
    basis = 1.0 + 1e-6 * rng.normal(size=(n, 2))
    exact = np.array([[float(sum(Fraction(float(basis[i, a])) * Fraction(float(k)) * Fraction(float(basis[j, b]))
                                 for i, j, k in zip(*scipy.sparse.find(stiffness), strict=True)))
                       for b in range(2)] for a in range(2)])
    accurate = panel._accurate_projection(basis, stiffness)
    np.testing.assert_allclose(accurate, exact, rtol=4.5e-16, atol=0)
    plain = basis.T @ (stiffness @ basis)
    assert np.abs(plain - exact).max() > 1e-9 * np.abs(exact).max()   # float64 alone does lose them


@pytest.mark.slow
def test_cache_hit_loads_the_identical_model(tmp_path, monkeypatch):
    """A fresh build is stored as one entry, and the next call loads it instead of building
    again, the same model (how much faster it loads is for benchmarks, not tests)."""
    built = panel.reduced_panel(PARAMS, cache_dir=tmp_path)
    monkeypatch.setattr(panel, "_build_fem", lambda params: pytest.fail("built again despite the cache entry"))
    loaded = panel.reduced_panel(PARAMS, cache_dir=tmp_path)

    assert [f.name for f in tmp_path.iterdir()] == [f.name for f in tmp_path.glob("panel-*.npz")]
    assert len(list(tmp_path.iterdir())) == 1
    np.testing.assert_array_equal(loaded.fem.GetNodePositionsAsArray(), built.fem.GetNodePositionsAsArray())
    np.testing.assert_array_equal(loaded.cms.modeBasis, built.cms.modeBasis)
    assert (loaded.fem.GetMassMatrix() != built.fem.GetMassMatrix()).nnz == 0
    assert (loaded.fem.GetStiffnessMatrix() != built.fem.GetStiffnessMatrix()).nnz == 0
    np.testing.assert_array_equal(loaded.frequencies_hz, built.frequencies_hz)
    np.testing.assert_array_equal(loaded.second_moments, built.second_moments)


@pytest.mark.slow
def test_interrupted_cache_write_leaves_no_entry(tmp_path, monkeypatch):
    coarse = parameters.resolve({"panel_mesh_size": 0.5, "panel_mode_count": 2})
    original_save = FEMinterface.SaveToFile

    def save_then_die(fem, file_name, *args, **kwargs):
        original_save(fem, file_name, *args, **kwargs)
        with open(file_name, "r+b") as f:
            f.truncate(100)
        raise KeyboardInterrupt

    monkeypatch.setattr(FEMinterface, "SaveToFile", save_then_die)
    with pytest.raises(KeyboardInterrupt):
        panel.reduced_panel(coarse, cache_dir=tmp_path)
    assert list(tmp_path.iterdir()) == []
    monkeypatch.setattr(FEMinterface, "SaveToFile", original_save)
    assert panel.reduced_panel(coarse, cache_dir=tmp_path).mass == pytest.approx(PARAMS["panel_mass"], rel=1e-9)


@pytest.mark.slow
def test_cache_folder_follows_environment(tmp_path, monkeypatch):
    monkeypatch.setenv("SATELLITE_CACHE_DIR", str(tmp_path))
    panel.reduced_panel(parameters.resolve({"panel_mesh_size": 0.5, "panel_mode_count": 2}))
    assert len(list((tmp_path / "panel").glob("panel-*.npz"))) == 1


def _random_rigid_states(nt, seed):
    rng = np.random.default_rng(seed)
    return (rng.normal(size=(nt, 3)), rng.normal(size=(nt, 3)),
            Rotation.random(nt, random_state=seed).as_matrix(), rng.normal(size=(nt, 3)))


def test_momentum_of_rigid_motion(model):
    p, v, A, omega = _random_rigid_states(5, seed=1)
    zeros = np.zeros((5, PARAMS["panel_mode_count"]))
    linear, angular = panel.panel_momentum(model, p, v, A, omega, zeros, zeros)

    mass, centroid, inertia = panel.rigid_panel_inertia(PARAMS)
    arm = np.einsum("tij,j->ti", A, centroid)
    v_centroid = v + np.cross(omega, arm)
    spin = np.einsum("tij,jk,tlk,tl->ti", A, inertia, A, omega)
    np.testing.assert_allclose(linear, mass * v_centroid, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(angular, mass * np.cross(p + arm, v_centroid) + spin, rtol=1e-10, atol=1e-9)


def test_momentum_of_deformed_motion_equals_nodal_sum(model):
    p, v, A, omega = _random_rigid_states(2, seed=2)
    rng = np.random.default_rng(3)
    q, q_t = rng.normal(size=(2, 2, PARAMS["panel_mode_count"]))
    linear, angular = panel.panel_momentum(model, p, v, A, omega, q, q_t)

    mass_matrix = model.fem.GetMassMatrix()
    x0, psi = model.fem.GetNodePositionsAsArray(), model.cms.modeBasis
    for k in range(2):
        u = x0 + (psi @ q[k]).reshape(-1, 3)
        w = np.cross(A[k].T @ omega[k], u) + (psi @ q_t[k]).reshape(-1, 3)
        r, r_t = p[k] + u @ A[k].T, v[k] + w @ A[k].T
        momenta = (mass_matrix @ r_t.ravel()).reshape(-1, 3)
        np.testing.assert_allclose(linear[k], momenta.sum(axis=0), rtol=1e-9)
        np.testing.assert_allclose(angular[k], np.cross(r, momenta).sum(axis=0), rtol=1e-9)


def test_bus_on_panel_node_conserves_angular_momentum(model):
    """The bus on the panel's reference node, no constraint: the root is clamped to the bus."""
    bus_mass, bus_inertia = 2000.0, np.diag([1000.0, 800.0, 600.0])
    system = exu.SystemContainer()
    mbs = system.AddSystem()
    ids = panel.add_panel(mbs, model, position=[0.0, 0.0, 0.0], velocity=[0.0, 0.0, 0.0],
                          angular_velocity=PARAMS["bus_initial_angular_velocity"], params=PARAMS)
    assert mbs.GetNode(ids["node"])["nodeType"] == "RigidBodyEP"
    mbs.AddObject(eii.ObjectRigidBody(nodeNumber=ids["node"], mass=bus_mass,
                                      inertia=list(np.diag(bus_inertia)) + [0, 0, 0]))
    outputs = {"p": (ids["node"], exu.OutputVariableType.Position),
               "v": (ids["node"], exu.OutputVariableType.Velocity),
               "A": (ids["node"], exu.OutputVariableType.RotationMatrix),
               "omega": (ids["node"], exu.OutputVariableType.AngularVelocity),
               "q": (ids["modal_node"], exu.OutputVariableType.Coordinates),
               "q_t": (ids["modal_node"], exu.OutputVariableType.Coordinates_t)}
    sensors = {key: mbs.AddSensor(eii.SensorNode(nodeNumber=node, outputVariableType=kind, storeInternal=True))
               for key, (node, kind) in outputs.items()}
    mbs.Assemble()

    settings = exu.SimulationSettings()
    settings.timeIntegration.endTime = 2.0
    settings.timeIntegration.numberOfSteps = round(2.0 / PARAMS["step_size"])
    settings.timeIntegration.generalizedAlpha.spectralRadius = PARAMS["spectral_radius"]
    settings.timeIntegration.newton.relativeTolerance = PARAMS["newton_relative_tolerance"]
    settings.timeIntegration.newton.absoluteTolerance = PARAMS["newton_absolute_tolerance"]
    settings.solution.file.write = False
    settings.solution.sensors.writePeriod = PARAMS["output_period"]
    assert exu.SolveDynamic(mbs, settings, solverType=exu.DynamicSolverType.GeneralizedAlpha)

    s = {key: mbs.GetSensorStoredData(number)[:, 1:] for key, number in sensors.items()}
    A = s["A"].reshape(-1, 3, 3)
    linear, angular = panel.panel_momentum(model, s["p"], s["v"], A, s["omega"], s["q"], s["q_t"])
    linear = linear + bus_mass * s["v"]
    angular = (angular + bus_mass * np.cross(s["p"], s["v"])
               + np.einsum("tij,jk,tlk,tl->ti", A, bus_inertia, A, s["omega"]))

    assert np.abs(s["q"]).max() > 1e-3  # the spin does deform the panel
    def drift(series):
        return np.linalg.norm(series - series[0], axis=1).max() / np.linalg.norm(series[0])

    assert drift(angular) <= 1e-8, drift(angular)
    assert drift(linear) <= 1e-7, drift(linear)  # the node starts at rest, the system centre moves

    # Exudyn's own nodal positions and velocities at the end give the same panel momentum,
    # so q maps to nodal displacements as Psi q (no mode scaling) and omega is global.
    kinds = exu.OutputVariableType.Position, exu.OutputVariableType.Velocity
    r, r_t = (np.array([mbs.GetObjectOutputSuperElement(ids["object"], kind, i) for i in range(model.node_count)])
              for kind in kinds)
    momenta = (model.fem.GetMassMatrix() @ r_t.ravel()).reshape(-1, 3)
    end_linear, end_angular = panel.panel_momentum(model, *(s[k][-1:] for k in ("p", "v")), A[-1:],
                                                   *(s[k][-1:] for k in ("omega", "q", "q_t")))
    np.testing.assert_allclose(end_linear[0], momenta.sum(axis=0), rtol=1e-9)
    np.testing.assert_allclose(end_angular[0], np.cross(r, momenta).sum(axis=0), rtol=1e-9)
