"""Ideal revolute joint about the bearing axis (the paper's connection (a))."""
from __future__ import annotations

import numpy as np

from models.attachment import Attachment
from joints.connection import Connection
from joints.loads import joint_load_from_motion
from models.geometry import BEARING_AXIS, bearing_center


def attach(mbs, bodies, params, sensor_dir=None) -> Attachment:
    """Constrain the camera to rotate about the bus z axis through the bearing centre. Its load
    on the bus: the joint's force (Exudyn's ForceLocal, the force on the camera in bus axes)
    and the moment from the camera's motion (joints.loads.joint_load_from_motion: the joint's
    own TorqueLocal is a set of multipliers in a frame that turns with the camera)."""
    import exudyn as exu

    centre = bearing_center(params)
    joint = mbs.CreateRevoluteJoint(
        itemNumbers=[bodies.bus, bodies.camera],
        position=list(centre),
        axis=list(BEARING_AXIS),
        useGlobalFrame=True,
        show=False,
    )
    out = exu.OutputVariableType
    inertia = bodies.camera_inertia
    mass, centroid_local, inertia_local = inertia.Mass(), np.asarray(inertia.COM()), np.asarray(inertia.InertiaCOM())

    def bearing_load(mbs_):
        bus_rotation = mbs_.GetNodeOutput(bodies.bus_node, out.RotationMatrix).reshape(3, 3)
        rotation = mbs_.GetNodeOutput(bodies.camera_node, out.RotationMatrix).reshape(3, 3)
        node = mbs_.GetNodeOutput(bodies.camera_node, out.Position)
        bus_point = (mbs_.GetNodeOutput(bodies.bus_node, out.Position)
                     + bus_rotation @ (centre - bodies.bus_origin))
        _, moment = joint_load_from_motion(
            mass, rotation @ centroid_local, rotation @ inertia_local @ rotation.T,
            mbs_.GetNodeOutput(bodies.camera_node, out.Acceleration),
            mbs_.GetNodeOutput(bodies.camera_node, out.AngularVelocity),
            mbs_.GetNodeOutput(bodies.camera_node, out.AngularAcceleration), node, bus_point,
            bus_rotation @ np.asarray(BEARING_AXIS))
        return -mbs_.GetObjectOutput(joint, out.ForceLocal), -(bus_rotation.T @ moment)

    return Attachment(bearing_load=bearing_load)


# The joint imposes the bus motion on the camera, so the camera cannot start at rest: it starts
# co-moving with zero spin about the bearing axis (docs/interpretations.md, initial state).
CONNECTION = Connection(name="ideal", summary="ideal revolute joint about the bearing axis", attach=attach,
                        co_moving_start=True, style={"color": "k", "lw": 1.6})
