"""The load a bearing puts on the bus (housing), for the bearing_force and bearing_moment sensors:
pure functions of numbers, bus axes, moments about the bearing centre."""
from __future__ import annotations

import numpy as np


def connector_load(pairs, arms) -> tuple[list, list]:
    """(force, moment) on the housing of force-law connectors (joints.bearing): per connector
    `pairs` hold (u, load) with u the rotor's offset from the housing point and load the
    rotor's (fx, fy, fz[, mx, my, mz]), housing frame; `arms` the housing points relative to
    the bearing centre. The housing carries -f at its point, the collinear reaction -u x f
    (joints.bearing.ReactionMoment) and the reaction -m of a torque m on the rotor. Plain
    floats, numpy's arithmetic to the bit without its overhead (IntervalMean calls it every step)."""
    force, moment = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    for (u, load), arm in zip(pairs, arms, strict=True):
        f = [float(load[0]), float(load[1]), float(load[2])]
        arm_u = [float(arm[0]) + u[0], float(arm[1]) + u[1], float(arm[2]) + u[2]]
        reaction = _cross(arm_u, f)
        for i in range(3):
            force[i] -= f[i]
            moment[i] -= reaction[i]
        if len(load) > 3:
            for i in range(3):
                moment[i] -= float(load[3 + i])
    return force, moment


def _cross(a, b) -> list:
    """a x b of two 3-vectors as lists, np.cross's arithmetic without its overhead (a tenth of
    the cost: the load sensors call it at every output)."""
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def joint_load_from_motion(mass, centroid, inertia, acceleration, omega, alpha, node, centre, axis):
    """(force, moment about `centre`) that a revolute joint about `axis` (unit, global) through
    `centre` applies to a rigid body that no other load acts on except torques about `axis`
    (the scan motor), from its motion: the body's node at `node`, centroid offset `centroid`
    and inertia tensor `inertia` about the centroid (global), node acceleration, angular
    velocity and acceleration (global). Newton-Euler: F = m a_G, M_G = I α + ω × I ω; the
    joint's moment has no component about its axis (all global)."""
    a_g = (np.asarray(acceleration) + np.cross(alpha, centroid) + np.cross(omega, np.cross(omega, centroid)))
    force = mass * a_g
    moment = (np.asarray(inertia) @ alpha + np.cross(omega, np.asarray(inertia) @ omega)
              + np.cross(np.asarray(node) + centroid - np.asarray(centre), force))
    return force, moment - (moment @ axis) * np.asarray(axis)
