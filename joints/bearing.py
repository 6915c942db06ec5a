"""Exudyn adapter shared by the force-law bearings (magnetic, clearance).

Each bearing is one rigid-body spring-damper connector between the bus (housing, marker 0) and
the camera (rotor, marker 1) whose Python user function evaluates a pure force law of the
rotor's displacement and velocity in the housing frame. The non-intrinsic formulation is used:
the intrinsic one scales offsets by (φ/2)/sin(φ/2) under relative spin φ (MODEL-NOTES §5).

The connector applies the rotor force f at the rotor marker and its reaction -f at the housing
marker, u = (rotor - housing point) apart. A bearing's reaction on the housing acts through the
rotor's point (magnetic flux, or contact normal, passes through the journal centre), so the bus
also carries the moment -u x f. Without it the pair creates angular momentum of order u x f
(1e-5 of the free case's, MODEL-NOTES §5).
"""
from __future__ import annotations

import numpy as np


class BearingConnector:
    """A connector at body-frame `position` applying force(u, v) -> (fx, fy, fz), the force on
    the rotor in the housing frame. `index` is the Exudyn object, `offset_sensor` stores the
    rotor's displacement relative to the housing (m, housing frame), and `reaction` is -u x f
    of the latest force evaluation, for the bus moment (add_reaction_moment)."""

    def __init__(self, mbs, bodies, params, position, force):
        import exudyn as exu
        import exudyn.itemInterface as items

        self.force = force
        self.reaction = (0.0, 0.0, 0.0)
        position = np.asarray(position, dtype=float)
        self.index = mbs.CreateRigidBodySpringDamper(
            itemNumbers=[bodies.bus, bodies.camera],
            localPosition0=list(position - bodies.bus_origin),
            localPosition1=list(position - np.asarray(params["camera_centroid"])),
            useGlobalFrame=False, useIntrinsicFormulation=False,
            springForceTorqueUserFunction=self._spring_force, show=False)
        self.offset_sensor = mbs.AddSensor(items.SensorObject(
            objectNumber=self.index, storeInternal=True, writeToFile=False,
            outputVariableType=exu.OutputVariableType.DisplacementLocal))

    def _spring_force(self, mbs, t, item, u, rotation, v, angular_velocity, stiffness, damping,
                      rot0, rot1, offset):
        fx, fy, fz = self.force(u, v)
        self.reaction = (u[2] * fy - u[1] * fz, u[0] * fz - u[2] * fx, u[1] * fx - u[0] * fy)
        return [-fx, -fy, -fz, 0.0, 0.0, 0.0]  # the connector expects the restoring force


def add_reaction_moment(mbs, bus_node, connectors) -> None:
    """One body-fixed torque on the bus: the sum of the connectors' reaction moments.

    They are those of each connector's latest evaluation, which within a converged Newton
    iteration differ from the final state by less than the solver tolerance; recomputing them
    here would cost six output queries per residual, 40 % of a clearance run."""
    import exudyn.itemInterface as items

    def reaction_moment(mbs_, t, load):
        return [sum(c.reaction[0] for c in connectors), sum(c.reaction[1] for c in connectors),
                sum(c.reaction[2] for c in connectors)]

    marker = mbs.AddMarker(items.MarkerNodeRigid(nodeNumber=bus_node))
    mbs.AddLoad(items.LoadTorqueVector(markerNumber=marker, bodyFixed=True,
                                       loadVectorUserFunction=reaction_moment))
