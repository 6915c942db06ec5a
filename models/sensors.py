"""Sensors of the assembled satellite: Exudyn node sensors (stored in memory, and written as
Exudyn's CSV files where a folder is given), and the attitude sensors derived from their stored
data after the solve.

The bus attitude and the camera attitude error are functions of the stored rotation matrices
at the output times. Computed once over all of them after the solve (derived_sensors) they cost
milliseconds, where Python sensors called by the solver at every output time cost a tenth of a
maneuver run; they are written in the same CSV form (write_sensor)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import exudyn as exu
import exudyn.itemInterface as items

from models.geometry import BEARING_AXIS, axis_tilt_deg

DERIVED = ("bus_attitude", "camera_attitude_error", "camera_spin_rate")   # written like the node sensors


def camera_tilt_deg(rotation_bus, rotation_camera) -> np.ndarray:
    """Camera attitude error: tilt of the camera's bearing axis relative to the bus, about the
    bus x and y axes, and its magnitude; spin about the axis excluded [deg]. Rotation matrices
    (..., 3, 3), results stacked last."""
    relative = np.swapaxes(np.asarray(rotation_bus), -1, -2) @ np.asarray(rotation_camera)
    return axis_tilt_deg(relative @ np.asarray(BEARING_AXIS))


def rotation_xyz_deg(rotation) -> np.ndarray:
    """Tait-Bryan angles x, y, z [deg] of rotation matrices (..., 3, 3), A = Ax Ay Az, stacked
    last: exudyn.utilities.RotationMatrix2RotXYZ for many at once (at the gimbal lock, x = 0)."""
    R = np.asarray(rotation, dtype=float)
    c1 = np.sqrt(R[..., 1, 2] ** 2 + R[..., 2, 2] ** 2)
    regular = c1 > 1e-14
    x = np.where(regular, np.arctan2(-R[..., 1, 2], R[..., 2, 2]), 0.0)
    z = np.where(regular, np.arctan2(-R[..., 0, 1], R[..., 0, 0]), np.arctan2(R[..., 1, 0], R[..., 1, 1]))
    return np.degrees(np.stack([x, np.arctan2(R[..., 0, 2], c1), z], axis=-1))


def add_user_sensor(mbs, name, inputs, function, sensor_dir=None):
    """A sensor computed in Python at output times from other sensors (`inputs`), stored in
    memory and written to `sensor_dir`/<name>.txt if a folder is given."""
    file_name = f"{sensor_dir}/{name}.txt" if sensor_dir else ""
    return mbs.AddSensor(items.SensorUserFunction(
        name=name, sensorNumbers=inputs, sensorUserFunction=function, storeInternal=True,
        writeToFile=bool(file_name), fileName=file_name))


def camera_spin_rate(rotation_bus, omega_bus, omega_camera) -> np.ndarray:
    """Spin rate of the camera relative to the bus about the bus's bearing axis [rad/s]:
    rotations body to global (..., 3, 3), angular velocities global (..., 3)."""
    axis = np.asarray(rotation_bus) @ np.asarray(BEARING_AXIS)
    return np.sum(axis * (np.asarray(omega_camera) - np.asarray(omega_bus)), axis=-1)


class IntervalMean:
    """The mean of a load over each output interval, for sensors that record it instead of its
    value at the output time: a load with content above the output rate's Nyquist frequency
    (the digital bearing controller's sensor noise through its PD, contact impacts) would alias
    into the recorded band, and a harmonic fit over the run would read the aliased noise as a
    line. `post_newton` (a post-Newton step hook, last, returning no error) takes
    `load(mbs)` -> (force, moment) in every step's converged end state, the value the sensor
    read at an output time, and integrates it over the step (rectangle rule; a step solved
    again from the same start, redone or iterated, replaces its value). `value(mbs, t)` at an
    output time is the integral's growth since the last output over the time between. Without
    step hooks (the bench's speed floor) it is the value at t."""

    def __init__(self, load):
        self.load = load
        self.step = None                        # (start, end, load at the end) of the latest step solved
        self.integral = [0.0] * 6               # of the load up to that step's start
        self.output = None                      # (time, integral to it) of the last output
        self.recorded = (None, None)            # (time, value) of the last output, for its second sensor
        self._start_of_step = exu.ConfigurationType.StartOfStep

    # Plain floats, not numpy vectors: the same arithmetic to the bit at a fraction of the cost
    # of numpy's small-array calls (post_newton runs every step).
    def _measure(self, mbs) -> list:
        force, moment = self.load(mbs)
        return [float(x) for x in force] + [float(x) for x in moment]

    def post_newton(self, mbs, t) -> tuple[float, float]:
        start = mbs.systemData.GetTime(self._start_of_step)
        step = self.step
        if step is not None and start != step[0]:    # the step before was accepted
            length = step[1] - step[0]
            self.integral = [total + load * length for total, load in zip(self.integral, step[2], strict=True)]
        self.step = (start, t, self._measure(mbs))
        return 0.0, -1.0

    def value(self, mbs, t) -> list:
        if self.recorded[0] == t:
            return self.recorded[1]
        if self.step is None:       # no step solved yet, or no step hooks: the value at t
            value, integral = self._measure(mbs), [0.0] * 6
        else:
            start, _, load = self.step
            integral = [total + x * (t - start) for total, x in zip(self.integral, load, strict=True)]
            first = self.output is None or t <= self.output[0]
            value = load if first else [(now - then) / (t - self.output[0])
                                        for now, then in zip(integral, self.output[1], strict=True)]
        self.output = (t, integral)
        self.recorded = (t, value)
        return value


def averages_load(connection: str, params) -> bool:
    """Whether the load sensors record interval means (bearing_load_mean; 'auto': the digital
    magnetic controller only, the one load with broadband content the output rate aliases)."""
    choice = params["bearing_load_mean"]
    if choice == "auto":
        return connection == "magnetic" and params["mag_controller"] == "digital"
    return choice == "on"


def add_sensors(mbs, bodies, sensor_dir=None, bearing_load=None, hooks=None) -> dict:
    """Node sensors of the satellite. Those with a file name go to `sensor_dir` (Exudyn's CSV
    files); the rest are stored in memory only, for momentum, metrics and derived_sensors.
    `bearing_load(mbs)`, the connection's (models.attachment.Attachment), gives the Python
    sensors bearing_force (N) and bearing_moment (N m, about the bearing centre): the bearing's
    load on the bus, bus axes: with `hooks` (models.hooks.StepHooks, before they are installed)
    its mean over each output interval (IntervalMean, whose step hook goes last into them),
    without them its value at the output time."""
    out = exu.OutputVariableType

    def node_sensor(name, node, variable, to_file=False):
        file_name = f"{sensor_dir}/{name}.txt" if (to_file and sensor_dir) else ""
        return mbs.AddSensor(items.SensorNode(name=name, nodeNumber=node, outputVariableType=variable,
                                              storeInternal=True, writeToFile=bool(file_name),
                                              fileName=file_name))

    sensors = {
        "bus_angular_velocity": node_sensor("bus_angular_velocity", bodies.bus_node, out.AngularVelocity, True),
        "camera_angular_velocity": node_sensor("camera_angular_velocity", bodies.camera_node,
                                               out.AngularVelocity, True),
    }
    for body, node in (("bus", bodies.bus_node), ("camera", bodies.camera_node)):
        sensors[f"{body}_position"] = node_sensor(f"{body}_position", node, out.Position)
        sensors[f"{body}_velocity"] = node_sensor(f"{body}_velocity", node, out.Velocity)
        sensors[f"{body}_rotation_matrix"] = node_sensor(f"{body}_rotation_matrix", node, out.RotationMatrix)
    if bodies.panel is not None:
        sensors["panel_modal_coordinates"] = node_sensor("panel_modal_coordinates",
                                                         bodies.panel["modal_node"], out.Coordinates)
        sensors["panel_modal_velocities"] = node_sensor("panel_modal_velocities",
                                                        bodies.panel["modal_node"], out.Coordinates_t)
    if bearing_load is not None:
        mean = IntervalMean(bearing_load)      # without its step hook: the value at the output time
        if hooks is not None:
            hooks.post_newton.append(mean.post_newton)
        sensors["bearing_force"] = add_user_sensor(mbs, "bearing_force", [],
                                                   lambda mbs_, t, i, f, c: list(mean.value(mbs_, t)[:3]), sensor_dir)
        sensors["bearing_moment"] = add_user_sensor(mbs, "bearing_moment", [],
                                                    lambda mbs_, t, i, f, c: list(mean.value(mbs_, t)[3:]), sensor_dir)
    return sensors


def derived_sensors(data) -> dict:
    """The DERIVED sensors from the stored data (name -> array, time in column 0): the bus
    attitude angles [deg], the camera attitude error (camera_tilt_deg) and the camera's spin
    rate relative to the bus (camera_spin_rate, rad/s)."""
    times = data["bus_rotation_matrix"][:, :1]
    bus, camera = (data[f"{body}_rotation_matrix"][:, 1:10].reshape(-1, 3, 3) for body in ("bus", "camera"))
    spin = camera_spin_rate(bus, data["bus_angular_velocity"][:, 1:4], data["camera_angular_velocity"][:, 1:4])
    return {"bus_attitude": np.hstack([times, rotation_xyz_deg(bus)]),
            "camera_attitude_error": np.hstack([times, camera_tilt_deg(bus, camera)]),
            "camera_spin_rate": np.hstack([times, spin[:, None]])}


def write_sensor(sensor_dir, name: str, values: np.ndarray, precision: int) -> Path:
    """`values` as a sensor file like Exudyn's: '#' header lines, then time and values per row,
    comma separated, `precision` significant digits."""
    path = Path(sensor_dir) / f"{name}.txt"
    header = (f"sensor {name}, computed from the stored rotation matrices after the solve "
              "(models/sensors.py)\ncolumns contain: time, comma separated sensor values")
    np.savetxt(path, values, fmt=f"%.{precision}g", delimiter=",", header=header, comments="#")
    return path
