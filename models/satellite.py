"""Assembly of the satellite in one Exudyn system: rigid bus, solar panel, camera, connection.

Frames: the body frame is the global frame at t = 0, origin at the satellite origin of
Table 1. The bus node carries both the bus rigid body and the panel (the FFRF reference frame,
or a rigid plate), so the panel root is clamped to the bus without a constraint (docs/model.md).
That node sits at the mass centre of bus and undeformed panel: with no translation-rotation
coupling in its mass matrix, generalized-alpha keeps linear momentum to round-off (with the node
at the body origin, 0.37 m from the centroid, it drifted by 3e-6 in the free case). The camera node sits at the
camera centroid. All rigid nodes use Euler parameters (docs/model.md: the only node type that
is right in every solver and keeps tiny rotations).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import exudyn as exu
import exudyn.itemInterface as items
import exudyn.utilities as eu

from models import graphics, panel as panel_module, scan
from models.geometry import BEARING_AXIS


@dataclass(frozen=True)
class Bodies:
    """Exudyn indices of the assembled bodies, plus what post-processing needs of them."""
    bus: int
    bus_node: int
    bus_origin: np.ndarray                  # body-frame position of the bus node
    bus_inertia: eu.RigidBodyInertia        # about the bus node (panel included if rigid)
    camera: int
    camera_node: int
    camera_inertia: eu.RigidBodyInertia     # about the camera node (its centroid)
    panel: dict | None                      # FFRF items ('node', 'modal_node', 'object'), or None if rigid
    panel_model: object | None


def bus_inertia(params) -> eu.RigidBodyInertia:
    """Table 1 bus about the body origin (its inertia is given about its own centroid)."""
    return eu.RigidBodyInertia(params["bus_mass"], np.diag(params["bus_inertia"]),
                               com=params["bus_centroid"], inertiaTensorAtCOM=True)


def camera_inertia(params, unbalanced: bool = False) -> eu.RigidBodyInertia:
    """About the camera node on the bearing axis: the Table 1 camera, centred on the axis, or,
    `unbalanced` (the scan cases), with its static and dynamic unbalance (models.scan)."""
    if not unbalanced:
        return eu.RigidBodyInertia(params["camera_mass"], np.diag(params["camera_inertia"]),
                                   com=[0.0, 0.0, 0.0], inertiaTensorAtCOM=True)
    offset, inertia = scan.unbalanced_mass_distribution(params)
    return eu.RigidBodyInertia(params["camera_mass"], inertia, com=list(offset), inertiaTensorAtCOM=True)


def rigid_panel_inertia(params) -> eu.RigidBodyInertia:
    mass, centroid, inertia = panel_module.rigid_panel_inertia(params)
    return eu.RigidBodyInertia(mass, inertia, com=centroid, inertiaTensorAtCOM=True)


def bus_node_position(params) -> np.ndarray:
    """Mass centre of bus and undeformed panel (body frame): where the bus node sits."""
    return (bus_inertia(params) + rigid_panel_inertia(params)).COM()


def rigid_system_inertia(params) -> np.ndarray:
    """Inertia tensor of the undeformed satellite, camera included as if fixed, about its mass
    centre in body axes (kg m²): what the attitude controller assumes."""
    body = (bus_inertia(params) + rigid_panel_inertia(params)
            + camera_inertia(params).Translated(params["camera_centroid"]))
    return np.asarray(body.InertiaCOM())


def system_mass_centre(params) -> np.ndarray:
    """Mass centre of the undeformed satellite (body frame)."""
    masses = (params["bus_mass"], params["panel_mass"], params["camera_mass"])
    centroids = (params["bus_centroid"], rigid_panel_inertia(params).COM(), params["camera_centroid"])
    return sum(m * np.asarray(c) for m, c in zip(masses, centroids, strict=True)) / sum(masses)


def initial_motion(params, co_moving: bool, spinning: bool = True, camera_spin: float = 0.0):
    """Initial velocities (Sec. 4.2, docs/interpretations.md, 8).

    Bus and panel turn at `bus_initial_angular_velocity` about the satellite's mass centre.
    The camera is either at rest, or co-moving: carried along by the bus with zero spin about
    the bearing axis (what an ideal revolute joint imposes). Without `spinning` all is at rest
    (the maneuver and flywheel cases). Either way the camera then turns about the bearing axis
    at `camera_initial_spin_rate` more (0 in the paper; the ensembles perturb it), and at
    `camera_spin` [rad/s] more again (a scan already under way; the bus does not spin then).
    Returns
    (bus node velocity, bus angular velocity, camera velocity, camera angular velocity)."""
    omega = np.asarray(params["bus_initial_angular_velocity"] if spinning else (0.0, 0.0, 0.0), dtype=float)
    centre = system_mass_centre(params)
    bus_velocity = np.cross(omega, bus_node_position(params) - centre)
    axis = np.asarray(BEARING_AXIS)
    spin = (params["camera_initial_spin_rate"] + camera_spin) * axis
    if not co_moving:
        return bus_velocity, omega, np.zeros(3), spin
    camera_velocity = np.cross(omega, np.asarray(params["camera_centroid"]) - centre)
    return bus_velocity, omega, camera_velocity, omega - omega.dot(axis) * axis + spin


def build(mbs, params, connection, sensor_dir=None, spinning=True, co_moving=False, scanning=False,
          camera_spin=0.0):
    """Add bus, panel, camera and `connection` (a joints.connection.Connection) to `mbs`;
    returns the bodies and the connection's Attachment (its sensors, hooks and metrics; its
    sensor files go to `sensor_dir`). `spinning`: start with the free case's spin
    (initial_motion); `co_moving`: the camera starts co-moving whatever camera_initial_state
    says; `scanning`: the camera has its unbalance (camera_inertia), and starts spinning at
    `camera_spin` about the bearing axis, every body then translating so that the satellite's
    linear momentum is zero (the unbalanced centroid circles). Does not assemble."""
    co_moving = co_moving or params["camera_initial_state"] == "co_moving" or connection.co_moving_start
    bus_velocity, bus_omega, camera_velocity, camera_omega = initial_motion(params, co_moving, spinning,
                                                                            camera_spin)
    camera_body = camera_inertia(params, unbalanced=scanning)
    centroid_velocity = np.cross(camera_omega, camera_body.COM())   # body frame = global frame at t = 0
    if np.any(centroid_velocity):
        total = params["bus_mass"] + params["panel_mass"] + params["camera_mass"]
        drift = params["camera_mass"] * centroid_velocity / total
        bus_velocity, camera_velocity = bus_velocity - drift, camera_velocity - drift
    bus_origin = bus_node_position(params)
    bus_body = bus_inertia(params).Translated(-bus_origin)

    panel_items = panel_model = None
    if params["panel_model"] == "ffrf":
        panel_model = panel_module.reduced_panel(params, reference_origin=bus_origin)
        panel_items = panel_module.add_panel(mbs, panel_model, position=bus_origin,
                                             velocity=bus_velocity, angular_velocity=bus_omega,
                                             params=params)
        graphics.style_panel(mbs, panel_items["object"])
        bus_node = panel_items["node"]
        bus = mbs.AddObject(items.ObjectRigidBody(
            mass=bus_body.Mass(), inertia=bus_body.GetInertia6D(),
            centerOfMass=bus_body.COM(), nodeNumber=bus_node, name="bus",
            visualization=items.VObjectRigidBody(graphicsData=graphics.bus(params, bus_origin, False))))
    else:
        bus_body = bus_body + rigid_panel_inertia(params).Translated(-bus_origin)
        bus = mbs.CreateRigidBody(name="bus", referencePosition=list(bus_origin), inertia=bus_body,
                                  initialVelocity=list(bus_velocity),
                                  initialAngularVelocity=list(bus_omega),
                                  nodeType=exu.NodeType.RotationEulerParameters,
                                  graphicsDataList=graphics.bus(params, bus_origin, True))
        bus_node = mbs.GetObject(bus)["nodeNumber"]

    camera = mbs.CreateRigidBody(name="camera", referencePosition=list(params["camera_centroid"]),
                                 inertia=camera_body, initialVelocity=list(camera_velocity),
                                 initialAngularVelocity=list(camera_omega),
                                 nodeType=exu.NodeType.RotationEulerParameters,
                                 graphicsDataList=graphics.camera(params))
    bodies = Bodies(bus=bus, bus_node=bus_node, bus_origin=bus_origin, bus_inertia=bus_body, camera=camera,
                    camera_node=mbs.GetObject(camera)["nodeNumber"], camera_inertia=camera_body,
                    panel=panel_items, panel_model=panel_model)
    return bodies, connection.attach(mbs, bodies, params, sensor_dir)
