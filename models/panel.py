"""Flexible solar panel: a uniform aluminium plate as a reduced FFRF body (docs/interpretations.md, 5; docs/model.md).

The plate spans x in [0, L] from its root on the body frame's y-z plane, y in [-w/2, w/2],
z in [-t/2, t/2]. Its FE model (netgen, second-order tets) is reduced to Hurty-Craig-Bampton
modes of the clamped root. With the root as the only boundary and its rigid-body motion
excluded, those are exactly the clamped eigenmodes, mass-normalised (Psi^T M Psi = I), and
Exudyn's ObjectFFRFreducedOrder maps its modal coordinates q to local nodal displacements
Psi q without any further scaling. The root face moves rigidly with the object's reference
node, so a rigid body put on the same node clamps the panel to it.

Exudyn and SciPy are imported where a panel is built or loaded, not with the module: the
parameter checks use its plain arithmetic (panel_thickness, estimated_element_count), and
`python -m runs params` must not load the solver for them.
"""
from __future__ import annotations

import contextlib
import functools
import hashlib
import importlib.metadata
import json
import math
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from exudyn.FEM import FEMinterface, ObjectFFRFreducedOrderInterface

# First root of cos(l) cosh(l) = -1: the clamped-free beam's first bending mode.
_CANTILEVER_LAMBDA1 = 1.8751040687119611

# Inputs of the FE build; any change in them (or in the versions below) is a new cache entry.
_FEM_PARAMETERS = ("panel_length", "panel_width", "panel_mass", "panel_density",
                   "panel_youngs_modulus", "panel_poisson_ratio", "panel_mesh_size",
                   "panel_mode_count")
# Names how the mesh is made; change it whenever _build_fem changes what it produces.
_BUILD_RECIPE = ("occ-box, closesurfaces prisms split to tets, order 2, HCB RBE2 root clamped, eigsh v0 = 1, "
                 "Rayleigh-Ritz in double-double")


def panel_thickness(params) -> float:
    """Thickness that gives the plate Table 1's mass (about 3.4 mm of aluminium)."""
    return params["panel_mass"] / (params["panel_density"] * params["panel_length"] * params["panel_width"])


def plate_first_bending_frequency_hz(params) -> float:
    """First bending frequency of the clamped-free plate in cylindrical bending (Hz).

    Euler-Bernoulli beam with the plate's bending stiffness D = E t^3 / (12 (1 - nu^2)) per
    unit width. It ignores the anticlastic curvature the free edges allow, so it is an upper
    bound: a Kirchhoff plate of this aspect ratio is about 2.7 % lower.
    """
    t = panel_thickness(params)
    nu = params["panel_poisson_ratio"]
    bending_stiffness = params["panel_youngs_modulus"] * t**3 / (12.0 * (1.0 - nu**2))
    mass_per_area = params["panel_density"] * t
    omega = (_CANTILEVER_LAMBDA1 / params["panel_length"])**2 * np.sqrt(bending_stiffness / mass_per_area)
    return float(omega / (2.0 * np.pi))


def rigid_panel_inertia(params):
    """(mass, centroid (3,), inertia (3, 3) about the centroid) of the undeformed uniform plate."""
    mass = params["panel_mass"]
    length, width, t = params["panel_length"], params["panel_width"], panel_thickness(params)
    centroid = np.array([0.5 * length, 0.0, 0.0])
    inertia = mass / 12.0 * np.diag([width**2 + t**2, length**2 + t**2, length**2 + width**2])
    return mass, centroid, inertia


@dataclass(frozen=True, eq=False)
class PanelModel:
    """The reduced panel and the mass data its momentum needs.

    `first_moments[a]` = sum_ij M_ij z_a,j and `second_moments[a, :, b, :]` =
    sum_ij M_ij z_a,i z_b,j^T (3x3) for the local nodal fields z_0 = x0 (reference positions)
    and z_k = Psi_k (mode k), M the scalar FE consistent mass matrix. They make the momentum of
    the discretised panel exact at a cost independent of the node count.
    """
    fem: FEMinterface
    cms: ObjectFFRFreducedOrderInterface
    mass: float
    centroid: np.ndarray
    inertia_about_origin: np.ndarray
    frequencies_hz: np.ndarray
    first_moments: np.ndarray
    second_moments: np.ndarray

    @property
    def mode_count(self) -> int:
        return len(self.frequencies_hz)

    @property
    def first_frequency_hz(self) -> float:
        return float(self.frequencies_hz[0])

    @property
    def node_count(self) -> int:
        return self.fem.NumberOfNodes()

    @property
    def element_count(self) -> int:
        return len(self.fem.elements[0]["Tet4"])


def _fem_inputs(params) -> dict:
    import exudyn as exu

    inputs = {name: params[name] for name in _FEM_PARAMETERS}
    # the ngsolve version without importing it: a cache hit needs no netgen at all
    inputs.update(exudyn=exu.__version__, ngsolve=importlib.metadata.version("ngsolve"), recipe=_BUILD_RECIPE)
    return inputs


def _cache_file(inputs: dict, cache_dir) -> Path:
    if cache_dir is None:
        cache_dir = Path(os.environ.get("SATELLITE_CACHE_DIR", "~/.cache/satellite-bearings")) / "panel"
    key = hashlib.sha256(json.dumps(inputs, sort_keys=True).encode()).hexdigest()[:20]
    return Path(cache_dir).expanduser() / f"panel-{key}.npz"


def _build_fem(params) -> FEMinterface:
    """Mesh the plate and compute the clamped-root Craig-Bampton modes.

    A free netgen tet mesh of a plate 30x thinner than the element size locks badly and
    erratically (first frequency +1 % to +27 %, not monotone in maxh). Identifying the two
    faces as close surfaces makes netgen fill the thickness with one layer of prisms, split
    here into tets: the first frequency then converges monotonically from above.
    """
    import ngsolve
    from exudyn.FEM import FEMinterface, HCBstaticModeSelection
    from netgen.occ import Box, IdentificationType, OCCGeometry, Pnt, X, Z

    length, width, t = params["panel_length"], params["panel_width"], panel_thickness(params)
    plate = Box(Pnt(0.0, -0.5 * width, -0.5 * t), Pnt(length, 0.5 * width, 0.5 * t))
    plate.faces.Min(X).name = "root"
    plate.faces.Min(Z).Identify(plate.faces.Max(Z), "thickness", IdentificationType.CLOSESURFACES)
    ngmesh = OCCGeometry(plate).GenerateMesh(maxh=params["panel_mesh_size"])
    ngmesh.Split2Tets()

    fem = FEMinterface()
    fem.ImportMeshFromNGsolve(ngsolve.Mesh(ngmesh), density=params["panel_density"],
                              youngsModulus=params["panel_youngs_modulus"],
                              poissonsRatio=params["panel_poisson_ratio"], meshOrder=2)
    root = next(s["NodeNumbers"] for s in fem.nodeSets if s["Name"] == "root")
    with _repeatable_eigensolver():
        fem.ComputeHurtyCraigBamptonModes(boundaryNodesList=[root], nEigenModes=params["panel_mode_count"],
                                          useSparseSolver=True, computationMode=HCBstaticModeSelection.RBE2,
                                          excludeRigidBodyMotion=True)
    _rayleigh_ritz(fem)
    return fem


def _rayleigh_ritz(fem: FEMinterface) -> None:
    """Replace the eigensolver's modes and eigenvalues by the Ritz pairs of their span, with the
    projections Psi^T K Psi and Psi^T M Psi summed in double-double.

    The thin plate's K cancels entries up to 1e12 down to omega^2 ~ 4: in plain float64 that
    projection carries a rounding of ~1e-4 whose value depends on the BLAS kernel's summation
    order (OPENBLAS_CORETYPE=Haswell, Prescott, Sandybridge gave first frequencies 0.32470826,
    0.32470361, 0.32471279 Hz from the same mesh and matrices), and ARPACK's vectors mix within
    their span differently on each path (1e-5). The exact projections make the frequencies agree
    to 4e-12 and the modes to 4e-7 (3e-6 for the last one) on those paths; the residual is the
    eigensolver's subspace, not the arithmetic.
    """
    import scipy.linalg

    modes = np.asarray(fem.modeBasis["matrix"], dtype=float)
    stiffness = _accurate_projection(modes, fem.GetStiffnessMatrix(sparse=True))
    mass = _accurate_projection(modes, fem.GetMassMatrix(sparse=True))
    # the assembled K and M are symmetric to their own rounding only
    eigenvalues, rotation = scipy.linalg.eigh(0.5 * (stiffness + stiffness.T), 0.5 * (mass + mass.T))
    ritz = modes @ rotation
    # eigh's signs are the library's choice: make each mode's largest entry positive
    largest = np.argmax(np.abs(ritz), axis=0)
    ritz *= np.sign(ritz[largest, np.arange(ritz.shape[1])])
    fem.modeBasis["matrix"] = ritz
    fem.eigenValues = eigenvalues


_DEKKER_SPLIT = 2.0**27 + 1.0


def _two_product(a, b):
    """Dekker: a * b == p + e exactly (elementwise, no FMA needed)."""
    p = a * b
    a_split, b_split = _DEKKER_SPLIT * a, _DEKKER_SPLIT * b
    a_hi, b_hi = a_split - (a_split - a), b_split - (b_split - b)
    a_lo, b_lo = a - a_hi, b - b_hi
    return p, ((a_hi * b_hi - p) + a_hi * b_lo + a_lo * b_hi) + a_lo * b_lo


def _two_sum(a, b):
    """Knuth: a + b == s + e exactly."""
    s = a + b
    b_virtual = s - a
    return s, (a - (s - b_virtual)) + (b - b_virtual)


def _accurate_projection(basis, matrix) -> np.ndarray:
    """basis^T @ matrix @ basis as if computed in twice float64's precision, then rounded once.

    Every operation is an IEEE-754 add or multiply in a fixed order (rows of the CSR matrix
    accumulated in double-double, the final dot products summed exactly by math.fsum), so the
    result is the same bits on every machine, whatever SIMD path its libraries take.
    """
    import scipy.sparse

    matrix = scipy.sparse.csr_matrix(matrix)
    matrix.sort_indices()
    row_lengths = np.diff(matrix.indptr)
    high = np.zeros((matrix.shape[0], basis.shape[1]))
    low = np.zeros_like(high)
    for k in range(row_lengths.max(initial=0)):
        rows = np.nonzero(row_lengths > k)[0]
        entries = matrix.indptr[rows] + k
        product, product_error = _two_product(matrix.data[entries][:, None], basis[matrix.indices[entries]])
        high[rows], sum_error = _two_sum(high[rows], product)
        low[rows] += sum_error + product_error
    count = basis.shape[1]
    projection = np.empty((count, count))
    for a in range(count):
        for b in range(count):
            product, product_error = _two_product(basis[:, a], high[:, b])
            projection[a, b] = math.fsum(np.concatenate([product, product_error, basis[:, a] * low[:, b]]))
    return projection


@contextlib.contextmanager
def _repeatable_eigensolver():
    """Exudyn's sparse Craig-Bampton modes come from scipy's eigsh, which starts ARPACK from a
    random vector: two builds of the same panel differed by 6e-5 in frequency. A fixed start
    vector makes every build on one machine the same (eigsh is imported inside the Exudyn
    function, so replacing it in scipy for the duration of the build is enough)."""
    import scipy.sparse.linalg as sparse_linalg

    eigsh = sparse_linalg.eigsh

    def seeded(A, *args, **kwargs):
        kwargs.setdefault("v0", np.ones(A.shape[0]))
        return eigsh(A, *args, **kwargs)

    sparse_linalg.eigsh = seeded
    try:
        yield
    finally:
        sparse_linalg.eigsh = eigsh


def _save_atomically(fem: FEMinterface, path: Path) -> None:
    """Write to a temporary file in the same folder, then rename: a reader sees all or nothing."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".npz")
    os.close(fd)
    try:
        fem.SaveToFile(tmp)
        os.chmod(tmp, 0o644)  # mkstemp makes it private; the cache is an ordinary file
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def _scalar_mass_matrix(fem: FEMinterface):
    """The FE mass matrix is M_s (x) I3 (interleaved xyz); return M_s, checking that structure."""
    import scipy.sparse

    full = fem.GetMassMatrix(sparse=True).tocsr()
    scalar = full[0::3, 0::3]
    if abs(full - scipy.sparse.kron(scalar, scipy.sparse.identity(3))).max() > 1e-14 * abs(scalar).max():
        raise ValueError("panel FE mass matrix is not M_scalar (x) I3; panel_momentum would be wrong")
    return scalar


def _panel_model(fem: FEMinterface, reference_origin) -> PanelModel:
    import exudyn as exu
    from exudyn.FEM import ObjectFFRFreducedOrderInterface

    # The FFRF reference frame sits at `reference_origin` of the body frame: the mesh is
    # expressed relative to it (modes, mass and stiffness do not change under translation).
    fem.nodes["Position"] = fem.nodes["Position"] - np.asarray(reference_origin, dtype=float)
    cms = ObjectFFRFreducedOrderInterface(fem, rigidBodyNodeType=exu.NodeType.RotationEulerParameters)
    # The modes are Ritz vectors (_rayleigh_ritz): their exact reduced stiffness is diagonal.
    # Exudyn's float64 Psi^T K Psi would carry a machine-dependent, asymmetric rounding of ~1e-4.
    cms.stiffnessMatrixReduced = np.diag(fem.eigenValues)
    scalar_mass = _scalar_mass_matrix(fem)
    n_nodes = scalar_mass.shape[0]
    # local fields z_a (n, 3): reference positions, then the modes
    fields = np.concatenate([fem.GetNodePositionsAsArray()[None], cms.modeBasis.T.reshape(-1, n_nodes, 3)])
    columns = fields.transpose(1, 0, 2).reshape(n_nodes, -1)
    second = (columns.T @ (scalar_mass @ columns)).reshape(len(fields), 3, len(fields), 3)
    first = np.einsum("j,ajd->ad", np.asarray(scalar_mass.sum(axis=0)).ravel(), fields)
    mass = float(scalar_mass.sum())
    outer0 = second[0, :, 0, :]
    return PanelModel(fem=fem, cms=cms, mass=mass, centroid=first[0] / mass,
                      inertia_about_origin=np.trace(outer0) * np.eye(3) - outer0,
                      frequencies_hz=np.asarray(fem.GetEigenFrequenciesHz()),
                      first_moments=first, second_moments=second)


def reduced_panel(params, cache_dir=None, reference_origin=(0.0, 0.0, 0.0)) -> PanelModel:
    """The reduced FFRF panel, its FE model loaded from the on-disk cache or built and cached,
    with its reference frame at `reference_origin` of the body frame (positions, centroid and
    inertia of the returned model are relative to it).

    The cache folder is `cache_dir`, else $SATELLITE_CACHE_DIR/panel, else
    ~/.cache/satellite-bearings/panel; entries are keyed by the build inputs and versions. A
    process keeps what it loaded (0.4 s a load; a sweep or the paper job builds a model per run):
    models only read a PanelModel, and add_panel copies its matrices into each system.
    """
    inputs = _fem_inputs(params)
    path = _cache_file(inputs, cache_dir)
    if not path.exists():
        fem = _build_fem(params)
        fem.metaData["build_inputs"] = inputs
        _save_atomically(fem, path)
        return _panel_model(fem, reference_origin)
    return _loaded_panel(str(path), path.stat().st_mtime_ns, tuple(float(x) for x in reference_origin))


@functools.lru_cache(maxsize=8)
def _loaded_panel(path: str, modified_ns: int, reference_origin: tuple) -> PanelModel:
    from exudyn.FEM import FEMinterface

    fem = FEMinterface()
    fem.LoadFromFile(path)
    return _panel_model(fem, reference_origin)


def add_panel(mbs, panel_model: PanelModel, position, velocity, angular_velocity, params,
              rotation_matrix=None) -> dict:
    """Add the panel to `mbs` with its reference node at `position` (the model's reference
    origin), body axes.

    The node uses Euler parameters (Tait-Bryan nodes give wrong results in
    ObjectFFRFreducedOrder, docs/model.md). Velocities are global; modal coordinates start at zero.
    The caller puts the bus ObjectRigidBody on the returned 'node' to clamp the root to it.
    """
    added = panel_model.cms.AddObjectFFRFreducedOrder(
        mbs, positionRef=list(position), initialVelocity=list(velocity),
        rotationMatrixRef=np.eye(3) if rotation_matrix is None else np.asarray(rotation_matrix),
        initialAngularVelocity=list(angular_velocity),
        stiffnessProportionalDamping=params["panel_stiffness_damping"], name="panel")
    return {"node": added["nRigidBody"], "modal_node": added["nGenericODE2"],
            "object": added["oFFRFreducedOrder"]}


def _axial(matrix):
    """Vector of the antisymmetric part: for a b^T it is a x b."""
    return np.stack([matrix[..., 1, 2] - matrix[..., 2, 1], matrix[..., 2, 0] - matrix[..., 0, 2],
                     matrix[..., 0, 1] - matrix[..., 1, 0]], axis=-1)


def panel_momentum(panel_model: PanelModel, p, v, A, omega, q, q_t):
    """Linear momentum and angular momentum about the global origin of the discretised panel.

    Exactly sum_ij M_ij r_i x (r_j)_t with r_i = p + A u_i, u = x0 + Psi q and local nodal
    velocities w = omega_local x u + Psi q_t, written through the mass moments of PanelModel.
    Arrays are time series: p, v, omega (nt, 3) global; A (nt, 3, 3) local to global; q, q_t
    (nt, m) the coordinates of the object's NodeGenericODE2.
    """
    p, v, A, omega = (np.asarray(x, dtype=float) for x in (p, v, A, omega))
    ones = np.ones((len(p), 1))
    zeta = np.hstack([ones, np.asarray(q, dtype=float)])            # u = sum_a zeta_a z_a
    zeta_t = np.hstack([0.0 * ones, np.asarray(q_t, dtype=float)])  # Psi q_t = sum_a zeta_t_a z_a
    omega_local = np.einsum("tji,tj->ti", A, omega)

    first = zeta @ panel_model.first_moments                       # sum_i m_i u_i
    first_t = zeta_t @ panel_model.first_moments
    outer = np.einsum("ta,tb,aibj->tij", zeta, zeta, panel_model.second_moments)   # sum M_ij u_i u_j^T
    outer_t = np.einsum("ta,tb,aibj->tij", zeta, zeta_t, panel_model.second_moments)
    inertia = np.trace(outer, axis1=1, axis2=2)[:, None, None] * np.eye(3) - outer
    spin_local = np.einsum("tij,tj->ti", inertia, omega_local) + _axial(outer_t)

    linear = panel_model.mass * v + np.einsum("tij,tj->ti", A, np.cross(omega_local, first) + first_t)
    angular = (np.cross(p, linear) + np.cross(np.einsum("tij,tj->ti", A, first), v)
               + np.einsum("tij,tj->ti", A, spin_local))
    return linear, angular


# The most tetrahedra a panel mesh may have (parameters.validate refuses a finer panel_mesh_size).
# The FE build and its Craig-Bampton modes (_build_fem) measured on 2 cores: 3108 tets (0.1 m,
# the default) 6 s and 0.5 GB, 12 576 tets (0.05 m) 46 s and 1.8 GB, about 25 000 tets (0.035 m)
# 139 s and 3.9 GB: about 0.15 MB per tet and a time growing as count^1.5. 50 000 then needs
# about 8 GB and 6-7 min (extrapolated), what a 16 GB machine can still build; the mesh study's
# finest mesh (0.07 m) has 6 400. A typo (0.001 m: 31 million) would run out of memory instead.
MAX_ELEMENTS = 50_000
# Tetrahedra per unit of panel area / panel_mesh_size² in _build_fem's mesh: netgen's surface
# triangles of side about maxh (area √3/4 maxh²), each one prism through the thickness split
# into 3 tets, give 4√3 = 6.93; calibrated on the default 3 m x 1.5 m panel at 0.1 m (3108 tets).
_TETS_PER_CELL = 6.907


def estimated_element_count(params) -> int:
    """About how many tetrahedra _build_fem's mesh of the panel has, without meshing: within
    15 % for maxh from 0.05 m to 0.5 m and side ratios 1 to 3 (against netgen 6.2)."""
    area = params["panel_length"] * params["panel_width"]
    return round(_TETS_PER_CELL * area / params["panel_mesh_size"] ** 2)
