"""Attitude maneuver profiles of Sec. 4.3 (MODEL-NOTES §1 restores the garbled equations) and
the flywheel disturbance of Sec. 4.4.

Plain-float functions of time returning (θ [rad], ω [rad/s], α [rad/s²]) of the rotation the
spacecraft body follows (they run inside the solver's residual, where numpy's call overhead
would dominate); `profile(..., vectorized=True)` evaluates them on arrays. After the maneuver
the body holds its final attitude.
"""
from __future__ import annotations

import math

import numpy as np


def sinusoidal(t, a1, a2, t1, t2, t3):
    """Sinusoidal angular acceleration (Eq. 12): α = a1 sin(π t/T1) for T1, coast for T2,
    α = -a2 sin(π τ/T3) for T3 (τ = t - T1 - T2); ω_max = 2 T1 a1 / π. Rest to rest if
    a1 T1 = a2 T3 (the paper's values)."""
    omega_max = 2.0 * t1 * a1 / math.pi
    if t < t1:
        phase = math.pi * t / t1
        return (t1 * a1 / math.pi * (t - t1 / math.pi * math.sin(phase)),
                t1 * a1 / math.pi * (1.0 - math.cos(phase)), a1 * math.sin(phase))
    theta_coast = t1 * omega_max / 2.0 + omega_max * (min(t, t1 + t2) - t1)
    if t < t1 + t2:
        return theta_coast, omega_max, 0.0
    tau = min(t - t1 - t2, t3)
    phase = math.pi * tau / t3
    theta = theta_coast + omega_max * tau - t3 * a2 / math.pi * (tau - t3 / math.pi * math.sin(phase))
    if t >= t1 + t2 + t3:
        return theta, 0.0, 0.0
    return theta, omega_max - t3 * a2 / math.pi * (1.0 - math.cos(phase)), -a2 * math.sin(phase)


def quintic(t, a3, a4, a5, duration):
    """Quintic polynomial rest-to-rest maneuver (Eq. 13): θ = a3 t³ + a4 t⁴ + a5 t⁵ up to
    `duration`, then held."""
    s = min(max(t, 0.0), duration)
    theta = s**3 * (a3 + s * (a4 + s * a5))
    if t >= duration:
        return theta, 0.0, 0.0
    return theta, s**2 * (3 * a3 + s * (4 * a4 + 5 * a5 * s)), s * (6 * a3 + s * (12 * a4 + 20 * a5 * s))


def maneuver_duration(name: str, params) -> float:
    if name == "sinusoidal":
        return params["sin_t1"] + params["sin_t2"] + params["sin_t3"]
    return params["quintic_duration"]


def profile(name: str, params, vectorized: bool = False):
    """t -> (θ, ω, α) of maneuver `name` ('sinusoidal' or 'polynomial') with `params`; with
    `vectorized`, t may be an array and so are the results."""
    if name == "sinusoidal":
        function, keys = sinusoidal, ("sin_a1", "sin_a2", "sin_t1", "sin_t2", "sin_t3")
    elif name == "polynomial":
        function, keys = quintic, ("quintic_a3", "quintic_a4", "quintic_a5", "quintic_duration")
    else:
        raise ValueError(f"unknown maneuver '{name}'")
    args = [params[k] for k in keys]

    def scalar(t):
        return function(float(t), *args)

    if vectorized:
        return lambda t: tuple(np.asarray(x) for x in np.vectorize(scalar, otypes=[float] * 3)(t))
    return scalar


def flywheel_torque(t, imbalance, speed):
    """Imbalance torque of a flywheel spinning at `speed` about the body z axis (Eq. 14), in the
    body frame [N m]: μ Ω² (cos Ωt, sin Ωt, 0)."""
    amplitude = imbalance * speed**2
    return amplitude * math.cos(speed * t), amplitude * math.sin(speed * t), 0.0
