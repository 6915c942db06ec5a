"""Active magnetic bearings (the paper's connection (c)): one axial, two radial, PD current control.

Force law per controlled axis (Sec. 3.2-3.3, MODEL-NOTES §1): the controller sets the offset
current from the measured rotor displacement, Δi = K_P Δx + K_D Δẋ, and the stator pair gives
    paper sign    F = -2 k_i Δi - 2 k_s Δx      (Eq. 8/9 as printed: k_s restoring)
    physical sign F = -2 k_i Δi + 2 k_s Δx      (force grows as the gap closes: k_s destabilising)
so the closed loop is a spring-damper with k = 2 k_i K_P ± 2 k_s and d = 2 k_i K_D.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from models.geometry import bearing_center, radial_bearing_positions

_KS_SIGN = {"paper": -1.0, "physical": +1.0}


@dataclass(frozen=True)
class AxisLaw:
    """Coefficients of one controlled axis (SI: N/m, N/A, A/m, A s/m)."""
    ks: float
    ki: float
    kp: float
    kd: float
    sign: str

    def current(self, displacement, velocity):
        """Offset current Δi [A] commanded by the PD controller."""
        return self.kp * displacement + self.kd * velocity

    def force(self, displacement, velocity):
        """Magnetic force on the rotor [N] along this axis (arrays broadcast)."""
        return (-2.0 * self.ki * self.current(displacement, velocity)
                + _KS_SIGN[self.sign] * 2.0 * self.ks * displacement)

    @property
    def stiffness(self) -> float:
        """Closed-loop stiffness [N/m]; negative means the bearing is unstable."""
        return 2.0 * self.ki * self.kp - _KS_SIGN[self.sign] * 2.0 * self.ks

    @property
    def damping(self) -> float:
        """Closed-loop damping [N s/m]."""
        return 2.0 * self.ki * self.kd


def radial_law(params) -> AxisLaw:
    return AxisLaw(params["mag_ks_radial"], params["mag_ki_radial"], params["mag_kp_radial"],
                   params["mag_kd_radial"], params["mag_sign"])


def axial_law(params) -> AxisLaw:
    return AxisLaw(params["mag_ks_axial"], params["mag_ki_axial"], params["mag_kp_axial"],
                   params["mag_kd_axial"], params["mag_sign"])


def bearing_force(radial: AxisLaw | None, axial: AxisLaw | None, displacement, velocity) -> tuple:
    """Force on the rotor [N] in the housing frame of a bearing that controls x, y (radial)
    and/or z (axial); `displacement`, `velocity` are the rotor's relative to the housing.
    Plain floats: this runs inside the solver's residual, where numpy's call overhead dominates."""
    fx = fy = fz = 0.0
    if radial is not None:
        fx = radial.force(displacement[0], velocity[0])
        fy = radial.force(displacement[1], velocity[1])
    if axial is not None:
        fz = axial.force(displacement[2], velocity[2])
    return fx, fy, fz


def _bearings(params):
    """(name, position in the body frame, radial law or None, axial law or None)."""
    lower, upper = radial_bearing_positions(params)
    radial, axial = radial_law(params), axial_law(params)
    return (("radial_lower", lower, radial, None),
            ("radial_upper", upper, radial, None),
            ("axial", bearing_center(params), None, axial))


def attach(mbs, bodies, params) -> dict:
    """One rigid-body spring-damper connector per bearing, markers at the bearing point on the
    bus (housing, marker 0) and on the camera (rotor); the Python user function evaluates the
    force law. Returns a displacement sensor per bearing (rotor offset in the housing frame, m)."""
    import exudyn as exu
    import exudyn.itemInterface as items

    sensors, connectors = {}, []
    camera_position = np.asarray(params["camera_centroid"])
    for name, position, radial, axial in _bearings(params):
        def spring_force(mbs_, t, item, displacement, rotation, velocity, angular_velocity,
                         stiffness, damping, rot0, rot1, offset, radial=radial, axial=axial):
            # The connector expects the spring-like (restoring) force, i.e. minus the force on
            # the rotor; displacement and velocity are in the housing (marker-0) frame.
            fx, fy, fz = bearing_force(radial, axial, displacement, velocity)
            return [-fx, -fy, -fz, 0.0, 0.0, 0.0]

        connector = mbs.CreateRigidBodySpringDamper(
            itemNumbers=[bodies.bus, bodies.camera],
            localPosition0=list(position - bodies.bus_origin),
            localPosition1=list(position - camera_position),
            useGlobalFrame=False,
            useIntrinsicFormulation=False,  # MODEL-NOTES §5: intrinsic scales offsets under spin
            springForceTorqueUserFunction=spring_force,
            show=False,
        )
        sensors[f"bearing_{name}_offset"] = mbs.AddSensor(items.SensorObject(
            objectNumber=connector, storeInternal=True, writeToFile=False,
            outputVariableType=exu.OutputVariableType.DisplacementLocal))
        connectors.append((connector, radial, axial))

    displacement_local = exu.OutputVariableType.DisplacementLocal
    velocity_local = exu.OutputVariableType.VelocityLocal

    def reaction_moment(mbs_, t, load):
        # The connector applies the rotor force f at the rotor point and its reaction at the
        # housing point, u apart. The stator's reaction really acts through the rotor point (the
        # flux closes there), so the bus also gets the moment -u x f; without it the pair would
        # create angular momentum (MODEL-NOTES §5). Bus frame = connector frame.
        mx = my = mz = 0.0
        for connector, radial, axial in connectors:
            u = mbs_.GetObjectOutput(connector, displacement_local)
            f = bearing_force(radial, axial, u, mbs_.GetObjectOutput(connector, velocity_local))
            mx -= u[1] * f[2] - u[2] * f[1]
            my -= u[2] * f[0] - u[0] * f[2]
            mz -= u[0] * f[1] - u[1] * f[0]
        return [mx, my, mz]

    bus_marker = mbs.AddMarker(items.MarkerNodeRigid(nodeNumber=bodies.bus_node))
    mbs.AddLoad(items.LoadTorqueVector(markerNumber=bus_marker, bodyFixed=True,
                                       loadVectorUserFunction=reaction_moment))
    return sensors


def summarize(sensor_data, params) -> dict:
    """Largest rotor excursion over all bearings (radial: in-plane, axial: along z)."""
    excursions = {}
    for name, _, radial, _ in _bearings(params):
        offset = sensor_data[f"bearing_{name}_offset"][:, 1:4]
        excursions[name] = float(np.max(np.hypot(offset[:, 0], offset[:, 1]) if radial
                                        else np.abs(offset[:, 2])))
    largest = max(excursions.values())
    if largest > params["mag_air_gap"]:
        warnings.warn(f"magnetic rotor excursion {largest * 1e3:.3f} mm exceeds the air gap "
                      f"mag_air_gap = {params['mag_air_gap'] * 1e3:.3f} mm; a real rotor would "
                      "touch the protection bearing (MODEL-NOTES §4.10)", stacklevel=2)
    return {"bearing_excursion_max_m": largest,
            **{f"bearing_excursion_{name}_m": value for name, value in excursions.items()},
            "bearing_excursion_exceeds_air_gap": largest > params["mag_air_gap"]}
