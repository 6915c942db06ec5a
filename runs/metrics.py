"""Summary metrics of a run from its stored sensor data (pure numpy, no Exudyn calls)."""
from __future__ import annotations

import numpy as np

from models import momentum, panel as panel_module
from models.satellite import Bodies, system_mass_centre


def _series(data, name, columns=3):
    return data[name][:, 1:1 + columns]


def momentum_parts(data, bodies: Bodies):
    """(linear, angular about origin) of bus, camera and (flexible) panel over time."""
    parts = []
    for body, inertia in (("bus", bodies.bus_inertia), ("camera", bodies.camera_inertia)):
        parts.append(momentum.rigid_body_momentum(
            inertia.Mass(), inertia.COM(), inertia.InertiaCOM(),
            _series(data, f"{body}_position"), _series(data, f"{body}_velocity"),
            _series(data, f"{body}_rotation_matrix", 9).reshape(-1, 3, 3),
            _series(data, f"{body}_angular_velocity")))
    if bodies.panel is not None:
        modes = bodies.panel_model.mode_count
        parts.append(panel_module.panel_momentum(
            bodies.panel_model, _series(data, "bus_position"), _series(data, "bus_velocity"),
            _series(data, "bus_rotation_matrix", 9).reshape(-1, 3, 3),
            _series(data, "bus_angular_velocity"),
            _series(data, "panel_modal_coordinates", modes), _series(data, "panel_modal_velocities", modes)))
    return parts


def summary_metrics(data, bodies: Bodies, params) -> dict:
    linear_drift, angular_drift = momentum.momentum_drift(momentum_parts(data, bodies),
                                                          system_mass_centre(params))
    error = data["camera_attitude_error"]
    return {
        "camera_attitude_error_max_deg": float(np.max(error[:, 3])),
        "camera_attitude_error_final_deg": float(error[-1, 3]),
        "angular_momentum_drift": angular_drift,
        "linear_momentum_drift": linear_drift,
        "bus_angular_velocity_final_rad_s": [float(v) for v in data["bus_angular_velocity"][-1, 1:4]],
        "panel_first_frequency_hz": (bodies.panel_model.first_frequency_hz
                                     if bodies.panel_model is not None else None),
    }
