"""Exudyn adapters for what the cases impose on the bus: a prescribed attitude maneuver, the
flywheel's imbalance torque (pure profiles in models/maneuvers.py), and the scan motor with the
attitude controller (pure laws in models/scan.py). The first two run in every residual, as Python
functions or (drive_law = symbolic) as symbolic expressions recorded once; the controllers run
once per step in a pre-step hook. A drive returns an Attachment like a connection's
(models.attachment): what the model must keep while it exists (the symbolic functions), sensors,
metrics and step hooks. Exudyn is imported when a drive is added, not with the module: the cases
name their drives, and listing the cases must not load the solver."""
from __future__ import annotations

import math

from models.attachment import Attachment
from models import maneuvers, scan

AXES = {"x": 0, "y": 1}


def prescribe_maneuver(mbs, bodies, params, name: str | None) -> Attachment:
    """The bus follows θ(t) of maneuver `name` about its `maneuver_axis`, pivoting about the
    body frame origin (docs/interpretations.md, maneuver drive): a generic joint to ground, all axes constrained,
    whose rotation offset is θ(t) (and ω(t) at velocity level). Without a maneuver (None) the
    bus holds its initial attitude and position exactly."""
    import exudyn.itemInterface as items
    from exudyn.advancedUtilities import CreateSymbolicUserFunction

    axis = 3 + AXES[params["maneuver_axis"]]
    ground = mbs.AddObject(items.ObjectGround())
    ground_marker = mbs.AddMarker(items.MarkerBodyRigid(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
    pivot = mbs.AddMarker(items.MarkerBodyRigid(bodyNumber=bodies.bus, localPosition=list(-bodies.bus_origin)))
    if name is None:
        mbs.AddObject(items.ObjectJointGeneric(markerNumbers=[ground_marker, pivot], constrainedAxes=[1] * 6,
                                               visualization=items.VObjectJointGeneric(show=False)))
        return Attachment()
    if params["drive_law"] == "symbolic":
        kept = (CreateSymbolicUserFunction(mbs, _axis_offset(axis, 0, name, params), "offsetUserFunction",
                                           itemTypeName="ObjectJointGeneric"),
                CreateSymbolicUserFunction(mbs, _axis_offset(axis, 1, name, params), "offsetUserFunction_t",
                                           itemTypeName="ObjectJointGeneric"))
        offset, offset_t = kept
    else:
        profile = maneuvers.profile(name, params)

        def offset(mbs_, t, item, parameters, derivative=0):
            values = [0.0] * 6
            values[axis] = profile(t)[derivative]
            return values

        offset_t, kept = (lambda mbs_, t, item, parameters: offset(mbs_, t, item, parameters, 1)), ()
    mbs.AddObject(items.ObjectJointGeneric(
        markerNumbers=[ground_marker, pivot], constrainedAxes=[1] * 6,
        offsetUserFunction=offset, offsetUserFunction_t=offset_t,
        visualization=items.VObjectJointGeneric(show=False)))
    return Attachment(keep=kept)


def _axis_offset(axis, derivative, name, params):
    """The joint's offset function for a symbolic recording: θ (or ω, `derivative` 1) of the
    maneuver about `axis` (3, 4: rotation about x, y)."""
    import exudyn as exu

    # the recorder requires exactly these argument names and their number
    def offset(mbs, t, itemNumber, offsetUserFunctionParameters):
        values = [0.0] * 6
        values[axis] = maneuvers.profile_expression(name, params, exu.symbolic, t)[derivative]
        return values

    return offset


def add_flywheel_torque(mbs, bodies, params) -> Attachment:
    """The imbalance torque of Eq. (14) on the bus, in its body frame."""
    import exudyn as exu
    import exudyn.itemInterface as items
    from exudyn.advancedUtilities import CreateSymbolicUserFunction

    imbalance, speed = params["flywheel_imbalance"], params["flywheel_speed"]
    symbolic = params["drive_law"] == "symbolic"

    def torque(mbs, t, loadVector):     # the names the symbolic recorder requires
        return list(maneuvers.flywheel_torque(t, imbalance, speed, exu.symbolic if symbolic else math))

    if symbolic:
        torque = CreateSymbolicUserFunction(mbs, torque, "loadVectorUserFunction", itemTypeName="LoadTorqueVector")
    marker = mbs.AddMarker(items.MarkerNodeRigid(nodeNumber=bodies.bus_node))
    mbs.AddLoad(items.LoadTorqueVector(markerNumber=marker, bodyFixed=True, loadVectorUserFunction=torque))
    return Attachment(keep=(torque,) if symbolic else ())


class ScanDrive:
    """The scan motor and/or the attitude controller, sharing one pre-step hook (so that the
    controller knows the motor torque of the same step).

    Scan motor (`reference`, the commanded spin rate [rad/s], or None): the spin rate of the
    camera relative to the bus about the bus's bearing axis a, ω_s = a · (ω_camera - ω_bus),
    goes into the sampled PI loop (models.scan.SpeedLoop); its torque τ acts as +τ a on the
    camera and -τ a on the bus, the same global vector held over the step, so the pair creates
    no angular momentum. Attitude controller (`controlled`): models.scan.attitude_torque on the
    bus, body-fixed, tracking `maneuver` (or holding the initial attitude); its torque comes
    from outside the satellite (wheels or gyros, not modelled), so momentum is not conserved."""

    def __init__(self, mbs, bodies, params, reference, maneuver, controlled):
        import exudyn as exu
        import exudyn.itemInterface as items

        from models.satellite import rigid_system_inertia

        self.bus_node, self.camera_node = bodies.bus_node, bodies.camera_node
        self.reference = reference
        self.loop = (scan.SpeedLoop(params["scan_motor_kp"], params["scan_motor_ki"],
                                    params["scan_motor_torque_limit"]) if reference is not None else None)
        self.axial_inertia = params["camera_inertia"][2]
        self.control = None
        if controlled:
            self.control = {"inertia": rigid_system_inertia(params).tolist(), "limit": params["attitude_torque_limit"],
                            "gains": scan.pd_gains(params["attitude_bandwidth_hz"], params["attitude_damping_ratio"]),
                            "feedforward": params["attitude_feedforward_fraction"],
                            "axis": AXES[params["maneuver_axis"]],
                            "profile": maneuvers.profile(maneuver, params) if maneuver else None}
        self.motor_torque, self.control_torque = 0.0, [0.0, 0.0, 0.0]
        camera_marker = mbs.AddMarker(items.MarkerNodeRigid(nodeNumber=bodies.camera_node))
        bus_marker = mbs.AddMarker(items.MarkerNodeRigid(nodeNumber=bodies.bus_node))

        def load(marker, body_fixed):
            return mbs.AddLoad(items.LoadTorqueVector(markerNumber=marker, bodyFixed=body_fixed,
                                                      loadVector=[0.0, 0.0, 0.0]))

        self.motor_loads = (load(camera_marker, False), load(bus_marker, False)) if self.loop else ()
        self.control_load = load(bus_marker, True) if controlled else None
        self.motor_vector = [0.0, 0.0, 0.0]
        self.sampled = None     # start time of the step the torques were computed for
        out = exu.OutputVariableType
        self._start_of_step, self._rotation, self._omega = (exu.ConfigurationType.StartOfStep, out.RotationMatrix,
                                                            out.AngularVelocity)

    def commanded(self, t):
        """(R_c, ω_c, α_c) at time t, rates in the commanded frame; (None, None, None) to hold."""
        profile, axis = self.control["profile"], self.control["axis"]
        if profile is None:
            return None, None, None          # hold (models.scan.attitude_torque)
        theta, omega, alpha = profile(t)
        unit = [float(i == axis) for i in range(3)]
        return scan.axis_rotation(axis, theta), [omega * u for u in unit], [alpha * u for u in unit]

    def pre_step(self, mbs, t):
        t0 = mbs.systemData.GetTime(self._start_of_step)
        if t0 == self.sampled:      # a redone step: the same start state, the torques already held
            return True
        self.sampled = t0
        rotation = mbs.GetNodeOutput(self.bus_node, self._rotation)   # row-major, body to global
        omega_bus = mbs.GetNodeOutput(self.bus_node, self._omega).tolist()
        spin = 0.0
        if self.loop is not None:
            axis = rotation[2::3].tolist()        # the bus's bearing axis, global (plain floats: per step)
            omega_camera = mbs.GetNodeOutput(self.camera_node, self._omega).tolist()
            spin = (axis[0] * (omega_camera[0] - omega_bus[0]) + axis[1] * (omega_camera[1] - omega_bus[1])
                    + axis[2] * (omega_camera[2] - omega_bus[2]))
            torque = self.loop.torque(t0, self.reference - spin)
            vector = [torque * a for a in axis]
            if vector != self.motor_vector:
                mbs.SetLoadParameter(self.motor_loads[0], "loadVector", vector)
                mbs.SetLoadParameter(self.motor_loads[1], "loadVector", [-x for x in vector])
                self.motor_vector = vector
            self.motor_torque = torque
        if self.control is not None:
            c = self.control
            r = rotation.tolist()
            matrix = [r[0:3], r[3:6], r[6:9]]
            w = omega_bus
            omega_body = [r[0] * w[0] + r[3] * w[1] + r[6] * w[2], r[1] * w[0] + r[4] * w[1] + r[7] * w[2],
                          r[2] * w[0] + r[5] * w[1] + r[8] * w[2]]
            torque = scan.attitude_torque(c["inertia"], matrix, omega_body, self.commanded(t0), c["gains"],
                                          c["feedforward"], [0.0, 0.0, self.axial_inertia * spin],
                                          self.motor_torque, c["limit"])
            if torque != self.control_torque:
                mbs.SetLoadParameter(self.control_load, "loadVector", torque)
                self.control_torque = torque
        return True


def scan_drive(mbs, bodies, params, reference=None, maneuver=None, controlled=False, sensor_dir=None) -> Attachment:
    """The Attachment of a ScanDrive, with the sensors of the torques it holds: scan_motor_torque
    (N m, about the bus bearing axis, on the camera) and attitude_control_torque (N m, bus axes)."""
    from models.sensors import add_user_sensor

    drive = ScanDrive(mbs, bodies, params, reference, maneuver, controlled)
    sensors = {}
    if drive.loop is not None:
        sensors["scan_motor_torque"] = add_user_sensor(
            mbs, "scan_motor_torque", [], lambda mbs_, t, i, f, c: [drive.motor_torque], sensor_dir)
    if controlled:
        sensors["attitude_control_torque"] = add_user_sensor(
            mbs, "attitude_control_torque", [], lambda mbs_, t, i, f, c: list(drive.control_torque), sensor_dir)

    def summarize(sensor_data):
        if drive.loop is None:
            return {}
        return {"scan_motor_saturated_s": drive.loop.saturated_time}

    return Attachment(sensors, summarize, pre_step=(drive.pre_step,))
