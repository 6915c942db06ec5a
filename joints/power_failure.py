"""The magnetic bearing's loss of power (amb_failure_axes at amb_failure_time) and what the
dropped rotor does on its touchdown bearing: when it lands, and how it whirls. Pure: importable
without Exudyn."""
from __future__ import annotations

import math

import numpy as np

from joints import amb
from joints.magnetic_law import solver_step


class PowerFailure:
    """The power failure: which loops fail and when (`failures_due`, once), no step across the
    failure time (`crossing`; with the digital controller, whose steps keep to the sample grid,
    the power goes at the first step that starts at or after it, which is the failure time
    itself when that is a multiple of the sample period), and what the drop does (`track`, at
    each step start: the first touchdown contact after the failure and, from then on, the whirl of
    the journal centres on the touchdown bearing: their orbit angle about the bearing axis,
    unwrapped, while they are out by more than half the touchdown gap)."""

    def __init__(self, params, failing):
        self.loops = [amb.LOOPS.index(loop) for loop in failing]
        self.time = params["amb_failure_time"]
        self.tolerance = 1e-3 * solver_step(params)     # reached within it (DigitalController.tolerance)
        self.done = not self.loops
        self.orbit_radius = 0.5 * params["mag_touchdown_gap"]
        self.touchdown_time = None
        self.angles = [None, None]           # last orbit angle per radial plane
        self.turned = [0.0, 0.0]             # unwrapped angle [rad] while orbiting
        self.orbiting = [0.0, 0.0]           # time spent orbiting [s]
        self.last = None

    def failures_due(self, t_start) -> list:
        if self.done or t_start < self.time - self.tolerance:
            return []
        self.done = True
        return self.loops

    def crossing(self, t_start, t_end):
        """The step length that ends at the failure time if [t_start, t_end] would cross it."""
        if self.done or t_start >= self.time - self.tolerance or t_end <= self.time + self.tolerance:
            return None
        return self.time - t_start

    def track(self, t_start, states, contact) -> None:
        if not self.loops or not self.done:
            return
        if self.touchdown_time is None and contact is not None and any(p > 0.0 for p, _ in contact.gaps):
            self.touchdown_time = t_start
        if self.touchdown_time is None:
            return                           # the drop is not a whirl
        for plane in (0, 1):
            u = states[plane][0]
            if math.hypot(u[0], u[1]) < self.orbit_radius:
                self.angles[plane] = None
                continue
            angle = math.atan2(u[1], u[0])
            if self.angles[plane] is not None:
                self.turned[plane] += math.remainder(angle - self.angles[plane], 2.0 * math.pi)
                self.orbiting[plane] += t_start - self.last
            self.angles[plane] = angle
        self.last = t_start

    def summary(self, sensor_data) -> dict:
        """The failure's metrics; the camera's error before and after it and the rotor's spin
        where the satellite's sensors are in `sensor_data`."""
        orbiting = sum(self.orbiting)
        rate = sum(self.turned) / orbiting / (2.0 * math.pi) if orbiting > 0.0 else 0.0
        metrics = {"amb_failure_time_s": self.time, "amb_failure_loops": [amb.LOOPS[i] for i in self.loops],
                   "touchdown_time_s": self.touchdown_time,
                   "drop_duration_s": None if self.touchdown_time is None else self.touchdown_time - self.time,
                   "whirl_rate_hz": rate, "whirl_orbit_time_s": orbiting}
        if "camera_attitude_error" not in sensor_data:
            return metrics
        error = sensor_data["camera_attitude_error"]
        before, after = error[:, 0] < self.time, error[:, 0] >= self.time
        spin = _relative_spin(sensor_data, after)
        if orbiting == 0.0:
            direction = "none (no orbit on the touchdown bearing)"
        elif abs(spin) < 1e-3:
            direction = "none (the rotor does not spin)"
        else:
            direction = "forward" if rate * spin > 0.0 else "backward"
        return {**metrics,
                "camera_attitude_error_max_before_failure_deg": float(error[before, 3].max()) if before.any() else None,
                "camera_attitude_error_max_after_failure_deg": float(error[after, 3].max()) if after.any() else None,
                "rotor_spin_rad_s": spin, "whirl_direction": direction,
                # whirl over spin: +1 synchronous (the unbalance's), -R_J / gap rolling backward (dry whip)
                "whirl_ratio": 2.0 * math.pi * rate / spin if abs(spin) >= 1e-3 else None}


def _relative_spin(sensor_data, rows) -> float:
    """Mean spin of the camera relative to the bus about the bearing axis (the bus's z) over
    `rows` [rad/s]."""
    if not rows.any():
        return 0.0
    rotation = sensor_data["bus_rotation_matrix"][rows, 1:10].reshape(-1, 3, 3)
    relative = sensor_data["camera_angular_velocity"][rows, 1:4] - sensor_data["bus_angular_velocity"][rows, 1:4]
    return float(np.mean(np.einsum("ti,ti->t", relative, rotation[:, :, 2])))
