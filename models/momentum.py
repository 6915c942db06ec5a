"""Linear and angular momentum of the satellite from sampled states (pure numpy).

Arrays are time series: positions and velocities (nt, 3), rotation matrices (nt, 3, 3),
angular velocities (nt, 3) in the global frame. Angular momenta are about the global origin
unless said otherwise.
"""
from __future__ import annotations

import numpy as np


def rigid_body_momentum(mass, centroid_local, inertia_centroid, position, velocity, rotation, omega):
    """Momentum of a rigid body whose reference point (node) is at `position` and whose centroid
    sits at `centroid_local` in the body frame; `inertia_centroid` (3, 3) is about the centroid."""
    arm = np.einsum("tij,j->ti", rotation, np.asarray(centroid_local, dtype=float))
    centroid = position + arm
    centroid_velocity = velocity + np.cross(omega, arm)
    linear = mass * centroid_velocity
    inertia_global = np.einsum("tij,jk,tlk->til", rotation, np.asarray(inertia_centroid), rotation)
    spin = np.einsum("tij,tj->ti", inertia_global, omega)
    return linear, np.cross(centroid, linear) + spin


def momentum_drift(parts, mass_centre_0):
    """Largest change over the run of the total linear momentum and of the angular momentum
    about the system mass centre, each relative to a scale of the initial state (dimensionless),
    for `parts` = [(linear, angular about origin), ...]: the angular drift to |L_G(0)|, the
    linear drift to the sum of the parts' initial momentum magnitudes, which stays finite when
    the total P(0) is 0 (a co-moving start about the mass centre). None where that scale is 0
    (a satellite that starts at rest): there is nothing to be relative to.

    With internal forces only the mass centre moves as x_G(0) + P t / m, so
    L_G(t) = L_O(t) - x_G(t) × P = L_O(t) - x_G(0) × P(t)."""
    linear = sum(p for p, _ in parts)
    angular = sum(a for _, a in parts) - np.cross(np.asarray(mass_centre_0), linear)
    linear_scale = sum(np.linalg.norm(p[0]) for p, _ in parts)
    angular_scale = np.linalg.norm(angular[0])
    linear_drift = np.max(np.linalg.norm(linear - linear[0], axis=1))
    angular_drift = np.max(np.linalg.norm(angular - angular[0], axis=1))
    return (float(linear_drift / linear_scale) if linear_scale > 0 else None,
            float(angular_drift / angular_scale) if angular_scale > 0 else None)


def rigid_body_kinetic_energy(mass, centroid_local, inertia_centroid, velocity, rotation, omega):
    """Kinetic energy [J] of a rigid body (arguments as for rigid_body_momentum, no position)."""
    arm = np.einsum("tij,j->ti", rotation, np.asarray(centroid_local, dtype=float))
    centroid_velocity = velocity + np.cross(omega, arm)
    inertia_global = np.einsum("tij,jk,tlk->til", rotation, np.asarray(inertia_centroid), rotation)
    return 0.5 * mass * np.sum(centroid_velocity**2, axis=1) + 0.5 * np.einsum(
        "ti,tij,tj->t", omega, inertia_global, omega)
