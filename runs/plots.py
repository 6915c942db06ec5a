"""Figures from the sensor files of finished runs (matplotlib, no display needed)."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (backend first: runs on machines with no display)

from runs.outputs import load_sensor  # noqa: E402

ERROR_FLOOR_DEG = 1e-9   # lower limit of the log plots of attitude error (3.6 µarcsec)
_STYLE = {"ideal": dict(color="k", lw=1.6), "clearance": dict(color="tab:red", lw=0.8),
          "magnetic": dict(color="tab:blue", lw=0.8)}


def _save_log_plot(fig, ax, path: Path, title: str, xlabel: str, ylabel: str) -> Path:
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3, which="both")
    if ax.get_legend_handles_labels()[0]:
        ax.legend()
    ax.set_title(title)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def spacecraft_attitude(run_folders: dict, path: Path, title: str) -> Path:
    """Fig. 6 layout: bus attitude angles (left) and angular velocities (right), x/y/z rows,
    one curve per connection in `run_folders` (connection -> folder)."""
    fig, axes = plt.subplots(3, 2, figsize=(10, 8), sharex=True, constrained_layout=True)
    for connection, folder in run_folders.items():
        attitude = load_sensor(folder, "bus_attitude")
        omega = load_sensor(folder, "bus_angular_velocity")
        for row in range(3):
            style = _STYLE.get(connection, {})
            axes[row, 0].plot(attitude[:, 0], attitude[:, 1 + row], label=connection, **style)
            axes[row, 1].plot(omega[:, 0], omega[:, 1 + row], label=connection, **style)
    for row, axis_name in enumerate("xyz"):
        axes[row, 0].set_ylabel(f"attitude about {axis_name} [deg]")
        axes[row, 1].set_ylabel(f"ω_{axis_name} [rad/s]")
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    axes[-1, 1].set_xlabel("time [s]")
    axes[0, 1].legend()
    fig.suptitle(title)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def camera_attitude_error(run_folders: dict, path: Path, title: str) -> Path:
    """Tilt of the camera relative to the bus (magnitude), log scale: connections differ by
    orders of magnitude."""
    fig, ax = plt.subplots(figsize=(8, 4), constrained_layout=True)
    for connection, folder in run_folders.items():
        error = load_sensor(folder, "camera_attitude_error")
        moving = error[:, 3] > 0          # the ideal joint's error is exactly zero in maneuvers
        if moving.any():
            ax.semilogy(error[moving, 0], error[moving, 3], label=connection, **_STYLE.get(connection, {}))
    if ax.get_ylim()[0] < ERROR_FLOOR_DEG:   # below it: the ideal joint's round-off, not physics
        ax.set_ylim(bottom=ERROR_FLOOR_DEG)
    return _save_log_plot(fig, ax, path, title, "time [s]", "camera attitude error [deg]")


def maneuver_profiles(params, path: Path) -> Path:
    """Figs. 7 and 9: θ, ω, α of the sinusoidal and quintic maneuvers."""
    import numpy as np

    from models.maneuvers import profile

    t = np.linspace(0.0, 40.0, 2001)
    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True, constrained_layout=True)
    for name, style in (("sinusoidal", dict(color="tab:blue")), ("polynomial", dict(color="tab:orange", ls="--"))):
        for ax, values in zip(axes, profile(name, params, vectorized=True)(t)):
            ax.plot(t, np.degrees(values), label=name, **style)
    for ax, label in zip(axes, ("θ [deg]", "ω [deg/s]", "α [deg/s²]")):
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend()
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Maneuver profiles (Figs. 7 and 9)")
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def tilt_spectrum(run_folders: dict, path: Path, title: str, start: float) -> Path:
    """Amplitude spectrum of the camera tilt (about x and y, after `start`), log scale."""
    import numpy as np

    fig, ax = plt.subplots(figsize=(8, 4), constrained_layout=True)
    for connection, folder in run_folders.items():
        error = load_sensor(folder, "camera_attitude_error")
        quiet = error[error[:, 0] >= start]
        if len(quiet) < 8:
            continue                   # a run shorter than the window has no spectrum
        tilt = quiet[:, 1:3] - quiet[:, 1:3].mean(axis=0)
        amplitude = 2 * np.abs(np.fft.rfft(tilt, axis=0)) / len(tilt)
        frequency = np.fft.rfftfreq(len(tilt), d=float(np.mean(np.diff(quiet[:, 0]))))
        ax.semilogy(frequency[1:], np.hypot(amplitude[1:, 0], amplitude[1:, 1]), label=connection,
                    **_STYLE.get(connection, {}))
    return _save_log_plot(fig, ax, path, title, "frequency [Hz]", "tilt amplitude [deg]")
