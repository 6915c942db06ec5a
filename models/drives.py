"""Exudyn adapters for what the cases impose on the bus: a prescribed attitude maneuver and the
flywheel's imbalance torque (pure profiles in models/maneuvers.py)."""
from __future__ import annotations

import exudyn.itemInterface as items

from models import maneuvers

AXES = {"x": 0, "y": 1}


def prescribe_maneuver(mbs, bodies, params, name: str) -> None:
    """The bus follows θ(t) of maneuver `name` about its `maneuver_axis`, pivoting about the
    body frame origin (MODEL-NOTES §4.7): a generic joint to ground, all axes constrained,
    whose rotation offset is θ(t) (and ω(t) at velocity level)."""
    profile = maneuvers.profile(name, params)
    axis = 3 + AXES[params["maneuver_axis"]]
    ground = mbs.AddObject(items.ObjectGround())
    ground_marker = mbs.AddMarker(items.MarkerBodyRigid(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
    pivot = mbs.AddMarker(items.MarkerBodyRigid(bodyNumber=bodies.bus, localPosition=list(-bodies.bus_origin)))

    def offset(mbs_, t, item, parameters, derivative=0):
        values = [0.0] * 6
        values[axis] = profile(t)[derivative]
        return values

    mbs.AddObject(items.ObjectJointGeneric(
        markerNumbers=[ground_marker, pivot], constrainedAxes=[1] * 6,
        offsetUserFunction=offset,
        offsetUserFunction_t=lambda mbs_, t, item, parameters: offset(mbs_, t, item, parameters, 1),
        visualization=items.VObjectJointGeneric(show=False)))


def add_flywheel_torque(mbs, bodies, params) -> None:
    """The imbalance torque of Eq. (14) on the bus, in its body frame."""
    imbalance, speed = params["flywheel_imbalance"], params["flywheel_speed"]

    def torque(mbs_, t, load):
        return list(maneuvers.flywheel_torque(t, imbalance, speed))

    marker = mbs.AddMarker(items.MarkerNodeRigid(nodeNumber=bodies.bus_node))
    mbs.AddLoad(items.LoadTorqueVector(markerNumber=marker, bodyFixed=True, loadVectorUserFunction=torque))
