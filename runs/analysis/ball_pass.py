"""The ball-bearing pair's lines in a steady scan (pure numpy, docs/ball-bearing.md): the
amplitudes of the force on the bus and of the journal's offset at the bearing's kinematic
frequencies, by least squares at the known frequencies (runs.analysis.harmonics)."""
from __future__ import annotations

import math

import numpy as np

from joints.ball_law import BallSet, kinematic_frequencies
from runs.analysis.harmonics import planar_harmonics


def line_amplitudes(times, signal, frequencies_hz) -> list[float]:
    """Amplitudes of the sinusoids at `frequencies_hz` in a scalar `signal` sampled at `times`:
    one least-squares fit of a constant, a linear drift and a cosine and a sine per frequency, so
    that the lines and the drift do not leak into each other."""
    t = np.asarray(times, dtype=float) - times[0]
    columns = [np.ones_like(t), t]
    for frequency in frequencies_hz:
        columns += [np.cos(2.0 * math.pi * frequency * t), np.sin(2.0 * math.pi * frequency * t)]
    c = np.linalg.lstsq(np.stack(columns, axis=1), np.asarray(signal, dtype=float), rcond=None)[0]
    return [float(math.hypot(c[2 + 2 * i], c[3 + 2 * i])) for i in range(len(frequencies_hz))]


def ball_pass_lines(force, tilt, spin_hz, params) -> dict:
    """The lines of a steady scan at spin `spin_hz` (the camera's relative to the bus): the
    kinematic frequencies [Hz] (ftf, bpfo, bpfi, bsf), the axial force on the bus at BPFO and
    BPFI and the in-plane force at BPFO [N] (`force`: bearing_force samples t, x, y, z), and the
    camera's tilt at FTF (`tilt`: camera_attitude_error samples t, about x, about y, in its
    units): the cage line is a displacement, not a force (docs/ball-bearing.md)."""
    lines = kinematic_frequencies(spin_hz, BallSet.from_params(params))
    t = force[:, 0]
    axial_bpfo, axial_bpfi = line_amplitudes(t, force[:, 3], (lines["bpfo"], lines["bpfi"]))
    return {"frequencies_hz": lines, "axial_bpfo_n": axial_bpfo, "axial_bpfi_n": axial_bpfi,
            "radial_bpfo_n": planar_harmonics(t, force[:, 1:3], 2.0 * math.pi * lines["bpfo"], (1,))[0].amplitude,
            "tilt_ftf": planar_harmonics(tilt[:, 0], tilt[:, 1:3], 2.0 * math.pi * lines["ftf"], (1,))[0].amplitude}
