"""The camera as a rigid rotor on its two magnetic radial bearings, fixed in space: what its
unbalance transmits at 1x, the reference the report sets the scan runs against."""
from __future__ import annotations

import dataclasses
import math

from joints.magnetic_law import radial_law
from models.geometry import radial_bearing_positions
from runs.analysis.campbell import unbalance_response


def rigid_rotor_prediction(params, notch: bool) -> tuple[float, float]:
    """(1x net bearing force [N], tilt [deg]) of the camera as a rigid rotor on its two radial
    bearings fixed in space (runs.analysis.campbell.unbalance_response), with the closed-loop
    stiffness and damping at 1x, or with an ideal notch only the stators' passive stiffness."""
    law = radial_law(params)
    if notch:
        law = dataclasses.replace(law, kp=0.0, kd=0.0)
    centroid = params["camera_centroid"][2]
    bearings = [(at[2] - centroid, law.stiffness, law.damping) for at in radial_bearing_positions(params)]
    force, tilt = unbalance_response(params["camera_mass"], params["camera_inertia"][0], params["camera_inertia"][2],
                                     bearings, abs(params["scan_rate"]), params["camera_static_unbalance"],
                                     params["camera_dynamic_unbalance"])
    return force, math.degrees(tilt)
