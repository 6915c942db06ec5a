"""The rotating scan as pure functions of numbers (docs/scan.md): the camera's unbalanced mass
distribution, the scan motor's sampled PI speed loop, and the attitude controller's law.

Sampling: both controllers run in the solver's pre-step hook, once per step (a redone step
gets the same output), on the state at the start of the step, and their torques are held over
the step: digital controllers at the step rate with a zero-order hold, i.e. a delay of half a
step on average (docs/scan.md, "Sampled controllers").
"""
from __future__ import annotations

import math

import numpy as np


def unbalanced_mass_distribution(params) -> tuple[np.ndarray, np.ndarray]:
    """The scanning camera's centroid offset from its node on the bearing axis (camera frame,
    m) and its inertia tensor about that centroid (kg m²): the Table 1 camera with the static
    unbalance U_s as a centroid offset e = U_s / m at `camera_static_unbalance_phase` from
    camera x, and the dynamic unbalance U_d as the products of inertia of a couple whose plane
    is at `camera_dynamic_unbalance_phase`: ∫ x z dm = U_d cos φ_d, ∫ y z dm = U_d sin φ_d, so
    the tensor's entries are -U_d cos φ_d and -U_d sin φ_d. Spinning at Ω about z, they need
    the bearing reaction U_s Ω² and the moment U_d Ω² (ISO 21940-1 terms: static and couple
    unbalance)."""
    mass = params["camera_mass"]
    offset = params["camera_static_unbalance"] / mass
    phase, couple_phase = params["camera_static_unbalance_phase"], params["camera_dynamic_unbalance_phase"]
    couple = params["camera_dynamic_unbalance"]
    inertia = np.diag(np.asarray(params["camera_inertia"], dtype=float))
    inertia[0, 2] = inertia[2, 0] = -couple * math.cos(couple_phase)
    inertia[1, 2] = inertia[2, 1] = -couple * math.sin(couple_phase)
    return np.array([offset * math.cos(phase), offset * math.sin(phase), 0.0]), inertia


def unbalance_problems(params) -> list[str]:
    """Why the unbalanced camera is not a body: its inertia tensor must be positive definite
    and its principal moments must satisfy the triangle inequality."""
    _, inertia = unbalanced_mass_distribution(params)
    moments = np.linalg.eigvalsh(inertia)
    if moments[0] <= 0.0 or moments[2] > moments[0] + moments[1] + 1e-12 * moments[2]:
        return [f"camera_dynamic_unbalance = {params['camera_dynamic_unbalance']:g} kg m^2: with camera_inertia "
                f"= {tuple(params['camera_inertia'])} kg m^2 the principal moments would be "
                f"{', '.join(f'{m:.4g}' for m in moments)} kg m^2, which no body has; choose a smaller unbalance"]
    return []


def sampled_loop_problems(params) -> list[str]:
    """Gains and rates the per-step controllers cannot run at `step_size` h (a sampled loop
    with gain k h / J >= 2 diverges; the limits below keep it a tenth of that and more):
    the speed loop needs kp h / J_a <= 0.2 and ki h² / J_a <= 0.01, the scan at most 0.1 rad
    per step (60 steps a revolution), the attitude loop ω_n h <= 0.01."""
    h, axial = params["step_size"], params["camera_inertia"][2]
    problems = []
    if params["scan_motor_kp"] * h / axial > 0.2:
        problems.append(f"scan_motor_kp = {params['scan_motor_kp']:g} N m s/rad: sampled once per step_size = "
                        f"{h:g} s the speed loop needs scan_motor_kp <= 0.2 J_a / step_size = {0.2 * axial / h:.4g}")
    if params["scan_motor_ki"] * h * h / axial > 0.01:
        problems.append(f"scan_motor_ki = {params['scan_motor_ki']:g} N m/rad: sampled once per step_size = "
                        f"{h:g} s the speed loop needs scan_motor_ki <= 0.01 J_a / step_size^2 = "
                        f"{0.01 * axial / h**2:.4g}")
    if abs(params["scan_rate"]) * h > 0.1:
        problems.append(f"scan_rate = {params['scan_rate']:g} rad/s: step_size = {h:g} s resolves at most "
                        f"{0.1 / h:.4g} rad/s (0.1 rad a step); lower step_size or scan_rate")
    omega = 2.0 * math.pi * params["attitude_bandwidth_hz"]
    if omega * h > 0.01:
        problems.append(f"attitude_bandwidth_hz = {params['attitude_bandwidth_hz']:g} Hz: sampled once per "
                        f"step_size = {h:g} s it must be <= {0.01 / (2 * math.pi * h):.4g} Hz")
    return problems


class SpeedLoop:
    """Sampled PI speed loop with a torque limit and anti-windup by conditional integration
    (Åström & Hägglund, Advanced PID Control, ISA, 2006): the integral is frozen while the
    output is saturated and the error would drive it further into the limit.

    `torque(t0, error)` is called before every step with the start time t0 of the step and the
    speed error there; a new t0 means that the step from the last t0 was accepted, and the
    integral then takes that step's error (forward Euler, as the torque was held over it). A
    redone step (same t0) gets the same torque."""

    def __init__(self, kp: float, ki: float, limit: float):
        self.kp, self.ki, self.limit = kp, ki, limit
        self.integral = 0.0
        self.start: float | None = None    # start time of the step the output belongs to
        self.error = 0.0
        self.demand = 0.0                  # the unlimited output
        self.output = 0.0
        self.saturated_time = 0.0          # accepted time at the limit [s]

    def torque(self, t0: float, error: float) -> float:
        if t0 != self.start:
            if self.start is not None:
                step = t0 - self.start
                saturated = abs(self.demand) > self.limit
                if saturated:
                    self.saturated_time += step
                if not (saturated and self.error * self.demand > 0.0):
                    self.integral += self.error * step
            self.start, self.error = t0, error
            self.demand = self.kp * error + self.ki * self.integral
            self.output = min(max(self.demand, -self.limit), self.limit)
        return self.output


def pd_gains(bandwidth_hz: float, damping_ratio: float) -> tuple[float, float]:
    """(K_P [1/s²], K_D [1/s]) of the attitude loop e'' + K_D e' + K_P e = 0 with natural
    frequency 2π `bandwidth_hz` and the damping ratio (ζ = 0.7: the -3 dB bandwidth is close
    to the natural frequency)."""
    omega = 2.0 * math.pi * bandwidth_hz
    return omega * omega, 2.0 * damping_ratio * omega


def rotation_vector(rotation) -> list[float]:
    """φ with exp([φ]x) = `rotation` (3x3 nested sequence, angle below π): the attitude error
    as a vector. Plain floats, as everything the per-step controller calls (numpy's call
    overhead would be most of its cost)."""
    r = rotation
    skew = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]]
    sine = 0.5 * math.sqrt(skew[0] ** 2 + skew[1] ** 2 + skew[2] ** 2)
    cosine = 0.5 * (r[0][0] + r[1][1] + r[2][2] - 1.0)
    scale = 0.5 * (math.atan2(sine, cosine) / sine if sine > 1e-12 else 1.0)
    return [scale * x for x in skew]


def axis_rotation(axis: int, angle: float) -> list[list[float]]:
    """Rotation matrix about body axis `axis` (0, 1, 2) by `angle`."""
    c, s = math.cos(angle), math.sin(angle)
    i, j = (axis + 1) % 3, (axis + 2) % 3
    rotation = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    rotation[i][i] = rotation[j][j] = c
    rotation[j][i], rotation[i][j] = s, -s
    return rotation


def _mul(a, v):
    return [a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2], a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
            a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2]]


def _mul_t(a, v):
    """a^T v: a 3x3 nested list, v a 3-vector."""
    return [a[0][0] * v[0] + a[1][0] * v[1] + a[2][0] * v[2], a[0][1] * v[0] + a[1][1] * v[1] + a[2][1] * v[2],
            a[0][2] * v[0] + a[1][2] * v[1] + a[2][2] * v[2]]


def _mul_transposed(a, b):
    """a^T b of 3x3 nested lists."""
    return [[a[0][i] * b[0][j] + a[1][i] * b[1][j] + a[2][i] * b[2][j] for j in range(3)] for i in range(3)]


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def attitude_torque(inertia, rotation, omega_body, commanded, gains, feedforward, spin_momentum, motor_torque,
                    limit) -> list[float]:
    """Body-frame torque of the attitude controller: PD on the attitude error plus the
    feed-forward a rigid spacecraft with a spinning payload needs,

        T = J (f α_c' - K_D (ω - ω_c') - K_P φ) + f (ω × (J ω + h) + τ_m e_z),

    each axis limited to ±`limit` (a wheel or gyro per axis). φ: the rotation vector from the
    commanded attitude R_c to the body's R (`rotation`, body to global), so R = R_c exp([φ]x);
    ω_c', α_c': the commanded rate and acceleration in body axes; h = J_a ω_spin e_z, the
    camera's spin momentum relative to the bus (`spin_momentum`, body axes); τ_m, the scan
    motor's torque on the camera (the bus feels -τ_m e_z, which the last term cancels);
    f = `feedforward` in [0, 1]; `commanded` = (R_c, ω_c, α_c) with the rates in the commanded
    frame, or (None, ...) to hold the initial attitude; `gains` = (K_P, K_D). 3x3 arguments are
    nested sequences. With f = 1 a rigid
    spacecraft tracks exactly; with f = 0 each axis's error obeys e'' + K_D e' + K_P e = -α_c
    (docs/scan.md)."""
    target, omega_c, alpha_c = commanded
    kp, kd = gains
    if target is None:              # hold the initial attitude: R_c = I, no rates
        error, rate_c, accel_c = rotation, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    else:
        error = _mul_transposed(target, rotation)   # R_c^T R: the body relative to the command
        rate_c, accel_c = _mul_t(error, omega_c), _mul_t(error, alpha_c)
    phi = rotation_vector(error)
    w = omega_body
    acceleration = [feedforward * accel_c[i] - kd * (w[i] - rate_c[i]) - kp * phi[i] for i in range(3)]
    demand = _mul(inertia, acceleration)
    if feedforward:
        momentum = _mul(inertia, w)
        gyroscopic = _cross(w, [momentum[0] + spin_momentum[0], momentum[1] + spin_momentum[1],
                                momentum[2] + spin_momentum[2]])
        demand = [demand[0] + feedforward * gyroscopic[0], demand[1] + feedforward * gyroscopic[1],
                  demand[2] + feedforward * (gyroscopic[2] + motor_torque)]
    return [min(max(x, -limit), limit) for x in demand]
