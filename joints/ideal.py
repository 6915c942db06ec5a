"""Ideal revolute joint about the bearing axis (the paper's connection (a))."""
from __future__ import annotations

from joints.attachment import Attachment
from models.geometry import BEARING_AXIS, bearing_center

# The joint imposes the bus motion on the camera, so the camera cannot start at rest
# (MODEL-NOTES §4.8): it starts co-moving with zero spin about the bearing axis.
REQUIRES_CO_MOVING_START = True


def attach(mbs, bodies, params, sensor_dir=None) -> Attachment:
    """Constrain the camera to rotate about the bus z axis through the bearing centre."""
    mbs.CreateRevoluteJoint(
        itemNumbers=[bodies.bus, bodies.camera],
        position=list(bearing_center(params)),
        axis=list(BEARING_AXIS),
        useGlobalFrame=True,
        show=False,
    )
    return Attachment()
