"""Rotating-load harmonics (pure numpy): the components of a vector in the bearing plane at
whole multiples of the scan frequency, split into forward and backward whirl, by least squares
at the known frequencies.

A planar vector (x, y) is the complex z = x + i y = Σ_k c_k e^(i k Ω t) (k = ±1, ±2, ...): c_+k
turns with the scan (forward whirl), c_-k against it (backward). Over one cycle of k Ω the tip
of the vector traces an ellipse with semi-axes |c_+k| + |c_-k| and ||c_+k| - |c_-k||; the
"amplitude at k×" is the semi-major one, the largest magnitude over the cycle: U Ω² for a
rotating unbalance (c_+1 only), A for a vibration A cos(Ω t) along one axis (c_+1 = c_-1 = A/2)
(the full spectrum of rotordynamics, e.g. Muszynska, Rotordynamics, 2005, ch. 3.6).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Harmonic:
    order: int              # k: the multiple of the scan frequency
    forward: float          # |c_+k|
    backward: float         # |c_-k|

    @property
    def amplitude(self) -> float:
        """Semi-major axis of the vector's ellipse at this harmonic."""
        return self.forward + self.backward


def planar_harmonics(times, xy, rate, orders=(1, 2)) -> tuple[Harmonic, ...]:
    """Forward and backward components at k `rate` (rad/s, k in `orders`) of the planar vector
    `xy` (n x 2) sampled at `times`: a least-squares fit of a constant, a linear drift and
    e^(±i k rate t) for every k, so that harmonics and drift do not leak into each other."""
    times = np.asarray(times, dtype=float)
    z = np.asarray(xy, dtype=float) @ np.array([1.0, 1j])
    t = times - times[0]
    columns = [np.ones_like(t), t] + [np.exp(sign * 1j * k * rate * t) for k in orders for sign in (1, -1)]
    coefficients = np.linalg.lstsq(np.stack(columns, axis=1).astype(complex), z, rcond=None)[0]
    return tuple(Harmonic(k, float(abs(coefficients[2 + 2 * i])), float(abs(coefficients[3 + 2 * i])))
                 for i, k in enumerate(orders))
