"""Figures from the sensor files of finished runs (matplotlib, no display needed)."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (backend first: runs on machines with no display)

from runs.outputs import load_sensor  # noqa: E402

_STYLE = {"ideal": dict(color="k", lw=1.6), "clearance": dict(color="tab:red", lw=0.8),
          "magnetic": dict(color="tab:blue", lw=0.8)}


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
        ax.semilogy(error[:, 0], error[:, 3], label=connection, **_STYLE.get(connection, {}))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("camera attitude error [deg]")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    ax.set_title(title)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path
