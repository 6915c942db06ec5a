"""The magnetic bearing beyond the paper in time-domain runs: a drop onto the touchdown bearing
against the clearance bearing's impact, a saturated bearing against the energy balance of its
force limit, the digital controller converging to the continuous one, its stability limit in
time, the pair law against the linear law, the sensed rate against the connector's velocity
in a turning housing, and the amb_failure case."""
import math
import warnings
from types import SimpleNamespace

import exudyn as exu
import exudyn.itemInterface as items
import exudyn.utilities as eu
import numpy as np
import pytest
from scipy.optimize import brentq
from conftest import assert_refused, journal_model, runs

from joints import amb, clearance, magnetic
from joints.bearing import BearingConnector
from joints.contact import contact_law, hertz_impact
from models.geometry import bearing_center
from models.parameters import resolve
from runs.core.cases import CASES
from runs.core.simulate import run, solver_settings

# a fast, ideal digital controller: no noise, limit or amplifier lag
IDEAL_DIGITAL = {"mag_controller": "digital", "mag_sensor_noise": 0.0, "mag_current_limit": 1e6,
                 "mag_amplifier_bandwidth_hz": 1e9}


def simulate(model, params, duration):
    system, mbs, attachment, speed = model
    settings = solver_settings({**params, **attachment.solver}, duration)
    assert exu.MainSolverImplicitSecondOrder().SolveSystem(mbs, settings)
    data = {name: mbs.GetSensorStoredData(index) for name, index in attachment.sensors.items()}
    return attachment.summarize(data), data, mbs.GetSensorStoredData(speed)


@pytest.mark.parametrize("restitution", [1.0, 0.9])
def test_a_drop_onto_the_touchdown_bearing_is_the_clearance_bearings_impact(restitution):
    """Power lost from the start and the touchdown gap equal to the clearance, no friction: the
    journal's impact at 0.1 m/s gives the clearance bearing's numbers (same contact law, impact
    memory and step control), and with e = 1 Hertz's peak penetration (two planes: m/2 on K)."""
    params = resolve({"restitution": restitution, "output_period": 2e-6, "bearing_friction": "off"})
    touchdown = {**params, "mag_touchdown": "on", "mag_touchdown_gap": params["clearance_radial"],
                 "amb_failure_axes": "all", "amb_failure_time": 0.0}
    reference, _, reference_speed = simulate(journal_model(clearance.attach, params, (0.1, 0.0, 0.0)), params, 0.002)
    result, _, speed = simulate(journal_model(magnetic.attach, touchdown, (0.1, 0.0, 0.0)), touchdown, 0.002)
    assert result["touchdown_contact_events"] == reference["contact_events"]
    assert reference["contact_events"]["radial_lower"] == 1
    for name in ("penetration_max_m", "contact_force_max_n", "first_impact_velocity_m_s"):
        assert result[f"touchdown_{name}"] == pytest.approx(reference[name], rel=1e-9), name
    assert -speed[-1, 1] == pytest.approx(-reference_speed[-1, 1], rel=1e-9)        # rebound velocity
    if restitution == 1.0:
        peak, _ = hertz_impact(params["camera_mass"] / 2, contact_law(params).stiffness, 0.1)
        assert result["touchdown_penetration_max_m"] == pytest.approx(peak, rel=0.01)


def _energy_run(attach, params, spin, duration):
    """The journal of journal_model thrown at 0.1 m/s while spinning at `spin`: (summary,
    kinetic energy at the start and the end [J])."""
    system, mbs, attachment, speed = journal_model(attach, params, (0.1, 0.0, 0.0), spin=spin)
    node = mbs.GetObject(1)["nodeNumber"]                # the journal's
    rate = mbs.AddSensor(items.SensorNode(nodeNumber=node, storeInternal=True, writeToFile=False,
                                          outputVariableType=exu.OutputVariableType.AngularVelocity))
    mbs.Assemble()
    summary, _, velocity = simulate((system, mbs, attachment, speed), params, duration)
    omega = mbs.GetSensorStoredData(rate)
    inertia = eu.InertiaSphere(params["camera_mass"], 0.05)
    energy = (0.5 * inertia.Mass() * np.sum(velocity[:, 1:4] ** 2, axis=1)
              + 0.5 * np.einsum("ti,ij,tj->t", omega[:, 1:4], inertia.Inertia(), omega[:, 1:4]))
    return summary, energy[[0, -1]]


def test_touchdown_friction_work_equals_the_energy_lost():
    """A powerless rotor spinning at 20 rad/s thrown at the touchdown bearing (gap = the
    clearance, e = 1, so friction is the only loss): the kinetic energy it loses in the episode
    is the touchdown bearing's friction work (1e-3), and the clearance bearing, the same law,
    counts the same work and contacts (1e-9)."""
    params = resolve({"restitution": 1.0, "bearing_friction": "on", "friction_coefficient": 0.1,
                      "contact_steps_per_impact": 40, "output_period": 1e-5})
    touchdown = {**params, "mag_touchdown": "on", "mag_touchdown_gap": params["clearance_radial"],
                 "amb_failure_axes": "all", "amb_failure_time": 0.0}
    result, energy = _energy_run(magnetic.attach, touchdown, 20.0, 0.002)
    reference, _ = _energy_run(clearance.attach, params, 20.0, 0.002)
    assert result["touchdown_contact_events"] == reference["contact_events"]
    assert result["touchdown_contact_events"]["radial_lower"] == 1
    lost = energy[0] - energy[1]
    assert lost > 0.01 * energy[0]
    assert result["touchdown_friction_work_j"] == pytest.approx(lost, rel=1e-3)
    assert result["touchdown_friction_work_j"] == pytest.approx(reference["friction_work_j"], rel=1e-9)


def test_a_saturated_bearing_gives_its_force_limit():
    """Axial journal thrown at v0 = 0.5 m/s into the digital bearing (paper sign, limit i0): the
    current saturates at once, so the rotor is stopped by the limit force F = 2 k_i i_lim and the
    stators' 2 k_s x alone: ½ m v0² = F x + k_s x² gives the largest excursion (the one-sample
    delay and the amplifier leave the first 0.1 mm without force: < 0.3 % of the work)."""
    params = resolve({**IDEAL_DIGITAL, "mag_current_limit": 1.0, "output_period": 1e-4})
    v0, m = 0.5, params["camera_mass"]
    ks, ki = params["mag_ks_axial"], params["mag_ki_axial"]
    limit = amb.pair_law(ks, ki, params["mag_air_gap"]).i0
    force = 2 * ki * limit
    expected = (-force + math.sqrt(force**2 + 4 * ks * 0.5 * m * v0**2)) / (2 * ks)
    result, data, _ = simulate(journal_model(magnetic.attach, params, (0.0, 0.0, v0)), params, 0.02)
    excursion = np.abs(data["bearing_axial_offset"][:, 3]).max()
    assert excursion == pytest.approx(expected, rel=0.01)
    assert np.abs(data["bearing_currents"][:, 5]).max() == pytest.approx(limit, rel=1e-9)
    assert result["current_saturated_fraction"] > 0.1
    unlimited = resolve({**IDEAL_DIGITAL, "output_period": 1e-4})
    _, free, _ = simulate(journal_model(magnetic.attach, unlimited, (0.0, 0.0, v0)), unlimited, 0.02)
    assert np.abs(free["bearing_axial_offset"][:, 3]).max() < 0.7 * expected     # unlimited, the PD stops it sooner


def _offsets(data):
    return np.hstack([data[f"bearing_{name}_offset"][:, 1:4] for name in amb.LOOPS])


@pytest.mark.slow
def test_digital_converges_to_continuous():
    """No noise, delay, limit or amplifier lag: as the sample rate grows 4x, the digital run's
    largest offset difference from the continuous PD falls about 4x (first order in the sample
    period: the hold and the difference quotient lag by T/2 each), to below 1 % at 160 kHz."""
    velocity = (0.01, 0.005, 0.01)
    reference_params = resolve({"step_size": 1e-6, "output_period": 1e-4})
    _, reference, _ = simulate(journal_model(magnetic.attach, reference_params, velocity), reference_params, 0.05)
    scale = np.abs(_offsets(reference)).max()
    errors = []
    for rate in (10e3, 40e3, 160e3):
        params = resolve({**IDEAL_DIGITAL, "mag_delay_samples": 0, "mag_sample_rate": rate, "output_period": 1e-4})
        _, data, _ = simulate(journal_model(magnetic.attach, params, velocity), params, 0.05)
        errors.append(np.abs(_offsets(data) - _offsets(reference)).max() / scale)
    assert errors[2] < 0.01
    for coarse, fine in zip(errors, errors[1:], strict=False):
        assert 3.0 < coarse / fine < 5.0


@pytest.mark.slow
def test_digital_samples_stay_on_their_instants_through_contact():
    """The free case's violent start on the touchdown bearing: contact shortens the steps, yet
    every sample is taken at its instant k T (within 1e-3 T) and none is skipped or repeated."""
    params = resolve({"mag_controller": "digital", "mag_touchdown": "on", "free_duration": 0.2,
                      "panel_model": "rigid"})
    metrics = run(CASES["free"], "magnetic", params).metrics
    assert metrics["touchdown_contact_events_total"] > 5
    assert metrics["controller_samples"] == round(0.2 * params["mag_sample_rate"])
    assert metrics["sample_timing_error_max_s"] <= 1e-3 / params["mag_sample_rate"]


@pytest.mark.slow
@pytest.mark.parametrize("factor, grows", [(0.9, False), (1.1, True)])
def test_digital_loop_goes_unstable_at_the_closed_form_gain(factor, grows):
    """Axial gains times `factor` x the discrete closed form's critical gain (10 kHz, one sample
    of delay, the journal's mass m): below it the oscillation decays, above it it grows."""
    params = resolve({**IDEAL_DIGITAL, "output_period": 1e-4, "step_size": 1.25e-5})
    critical = amb.digital_critical_gain(params["camera_mass"], params["mag_ks_axial"], params["mag_ki_axial"],
                                         params["mag_kp_axial"], params["mag_kd_axial"], 1e-4, 1, -1)
    params = resolve({**params, "mag_kp_axial": factor * critical * params["mag_kp_axial"],
                      "mag_kd_axial": factor * critical * params["mag_kd_axial"]})
    _, data, _ = simulate(journal_model(magnetic.attach, params, (0.0, 0.0, 1e-6)), params, 0.04)
    axial = data["bearing_axial_offset"]
    early = np.abs(axial[(axial[:, 0] > 0.002) & (axial[:, 0] < 0.01), 3]).max()
    late = np.abs(axial[axial[:, 0] > 0.03, 3]).max()
    assert (late > 10 * early) if grows else (late < 0.1 * early)


@pytest.mark.slow
def test_pair_law_equals_the_linear_law_at_small_amplitude():
    """Physical sign. The flywheel case moves the rotor by 1e-8 m: the pair law's run equals
    the linear one to 1e-4; the free case's co-moving start sags it by 0.4 mm (the net radial
    stiffness is 5975 N/m), where the pair law differs by more than 1 %."""
    base = {"mag_sign": "physical", "panel_model": "rigid", "flywheel_duration": 1.0, "free_duration": 1.0,
            "camera_initial_state": "co_moving"}
    names = ("camera_attitude_error_max_deg", "camera_attitude_error_final_deg", "bearing_excursion_max_m")
    linear = run(CASES["flywheel"], "magnetic", resolve(base)).metrics
    pair = run(CASES["flywheel"], "magnetic", resolve({**base, "mag_model": "nonlinear"})).metrics
    for name in names:
        assert pair[name] == pytest.approx(linear[name], rel=1e-4), name
    assert linear["bearing_excursion_max_m"] < 1e-7
    linear = run(CASES["free"], "magnetic", resolve(base)).metrics
    pair = run(CASES["free"], "magnetic", resolve({**base, "mag_model": "nonlinear"})).metrics
    assert abs(pair["bearing_excursion_max_m"] / linear["bearing_excursion_max_m"] - 1) > 0.01


def test_sensed_rate_is_not_the_connectors_relative_velocity():
    """A journal offset by u and held to its housing (a fixed joint) turning at ω: the sensor on
    the housing sees a constant displacement (rate zero), while the connector's relative
    velocity, which the paper's continuous PD uses, is ω x u (in the housing frame)."""
    params = resolve()
    omega, u = np.array([0.0, 0.0, 0.2]), np.array([2e-4, -1e-4, 5e-5])
    system = exu.SystemContainer()
    mbs = system.AddSystem()
    housing = mbs.CreateRigidBody(referencePosition=[0.0, 0.0, 0.0], initialAngularVelocity=list(omega),
                                  inertia=eu.InertiaSphere(1e3, 1.0), nodeType=exu.NodeType.RotationEulerParameters)
    centre = bearing_center(params)
    journal = mbs.CreateRigidBody(referencePosition=list(centre + u), initialVelocity=list(np.cross(omega, centre + u)),
                                  initialAngularVelocity=list(omega), inertia=eu.InertiaSphere(1.0, 0.1),
                                  nodeType=exu.NodeType.RotationEulerParameters)
    bodies = SimpleNamespace(bus=housing, bus_origin=np.zeros(3), camera=journal)
    connector = BearingConnector(mbs, bodies, {**params, "camera_centroid": tuple(centre), "force_law": "python"},
                                 centre, lambda u_, v_: (0.0, 0.0, 0.0))
    mbs.CreateGenericJoint(itemNumbers=[housing, journal], position=list(centre + u), constrainedAxes=[1] * 6,
                           useGlobalFrame=True, show=False)
    rate = mbs.AddSensor(items.SensorObject(objectNumber=connector.index, storeInternal=True, writeToFile=False,
                                            outputVariableType=exu.OutputVariableType.VelocityLocal))
    mbs.Assemble()
    velocity = mbs.GetObjectOutput(connector.index, exu.OutputVariableType.VelocityLocal)
    np.testing.assert_allclose(mbs.GetObjectOutput(connector.index, exu.OutputVariableType.DisplacementLocal), u,
                               rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(velocity, np.cross(omega, u), rtol=1e-9, atol=1e-15)
    settings = solver_settings({**params, "output_period": 1e-3}, 0.5)
    assert exu.MainSolverImplicitSecondOrder().SolveSystem(mbs, settings)
    offset = mbs.GetSensorStoredData(connector.offset_sensor)[:, 1:4]
    assert np.abs(offset - u).max() < 1e-12         # what a sensor on the housing measures: no motion
    np.testing.assert_allclose(mbs.GetSensorStoredData(rate)[:, 1:4], np.tile(np.cross(omega, u), (len(offset), 1)),
                               rtol=1e-6, atol=1e-6 * np.linalg.norm(np.cross(omega, u)))


def _unbalance_drop_time(params):
    """Time [s] for a powerless journal to reach the touchdown gap g from the centre when its only
    load was the unbalance's centripetal force: the centroid, e = U_s / m off the axis, flies on
    straight at e Ω, so the axis point is at e |1 + iΩt - e^(iΩt)| (relative to a bus that holds
    still; the couple U_d set to zero, which would tilt the rotor)."""
    e, rate = params["camera_static_unbalance"] / params["camera_mass"], params["scan_rate"]
    ratio = params["mag_touchdown_gap"] / e
    x = brentq(lambda x: (1 - math.cos(x)) ** 2 + (x - math.sin(x)) ** 2 - ratio**2, 1e-9, math.pi)
    return x / abs(rate)


FAILURE = {"panel_model": "rigid", "output_period": 1e-3, "amb_failure_time": 0.1}


def test_failure_drops_the_scanning_rotor_onto_the_touchdown_bearing():
    """Power lost at 0.1 s while scanning at 1 rev/s, the bus holding attitude: the rotor, no
    longer held against its unbalance, reaches the touchdown bearing in the time the unbalance's
    kinematics give (3 %; 0.182 s here, measured 1 % off), radially; the camera barely moved
    before; momentum is kept."""
    params = resolve({**FAILURE, "camera_dynamic_unbalance": 0.0, "amb_failure_duration": 0.4, "pointing_window": 0.1})
    m = run(CASES["amb_failure"], "magnetic", params).metrics
    assert m["amb_failure_time_s"] == params["amb_failure_time"] and m["touchdown_contact_events_total"] > 0
    assert m["drop_duration_s"] == pytest.approx(_unbalance_drop_time(params), rel=0.03)
    assert m["touchdown_contact_events"]["axial_upper"] == m["touchdown_contact_events"]["axial_lower"] == 0
    assert m["camera_attitude_error_max_before_failure_deg"] < 0.01
    assert m["rotor_spin_rad_s"] == pytest.approx(params["scan_rate"], rel=1e-3)


@pytest.mark.slow
@pytest.mark.parametrize("friction", [0.0, 0.1, 0.42])
def test_the_dropped_rotor_whirls_as_its_friction_says(friction):
    """The scanning rotor on its touchdown bearing. Without friction the unbalance drives it round
    forward, synchronously (whirl ratio 1, 2 %); friction drags the whirl back (μ = 0.1,
    lubricated: still forward, slower); dry steel (μ = 0.42) throws it into backward whirl,
    the dry whip of Black (1968) and of rotor-drop studies, which ends the run as a result.
    The camera's tilt stays within the touchdown bearing's geometric limit atan(2 (g + δ) / L)."""
    params = resolve({**FAILURE, "bearing_friction": "on", "friction_coefficient": friction,
                      "amb_failure_duration": 1.5})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")          # the dry whip's 'the run ended at ...'
        m = run(CASES["amb_failure"], "magnetic", params).metrics
    limit = math.degrees(math.atan(2 * (params["mag_touchdown_gap"] + m["touchdown_penetration_max_m"])
                                   / params["bearing_span"]))
    assert m["camera_attitude_error_max_after_failure_deg"] <= limit
    if friction == 0.0:
        assert m["whirl_direction"] == "forward" and m["whirl_ratio"] == pytest.approx(1.0, abs=0.02)
        assert "touchdown_friction_work_j" not in m and 0.9 * limit < m["camera_attitude_error_max_after_failure_deg"]
    elif friction == 0.1:
        assert m["whirl_direction"] == "forward" and 0.0 < m["whirl_ratio"] < 0.95
        assert m["touchdown_friction_work_j"] > 0.0 and m.get("ended_because") is None
    else:
        assert m["whirl_direction"] == "backward" and m["whirl_ratio"] < 0.0
        assert "dry whip" in m["ended_because"]


@pytest.mark.slow
@pytest.mark.parametrize("arguments, message", [
    (["amb_failure", "--connection", "clearance"], "runs with magnetic only"),
    (["free", "--connection", "magnetic", "--set", "mag_touchdown_gap=0.5e-3"], "must be < mag_air_gap"),
    (["free", "--connection", "magnetic", "--set", "mag_model=nonlinear"], "mag_sign = physical"),
    (["free", "--connection", "magnetic", "--set", "mag_current_limit=-1"], "mag_current_limit"),
    (["free", "--connection", "magnetic", "--set", "mag_controller=digital", "--set", "mag_sample_rate=80"],
     "below twice"),
])
def test_bad_input_is_one_line(tmp_path, arguments, message):
    result = runs(*arguments, "--out", str(tmp_path))
    assert_refused(result, message)
    assert not list(tmp_path.iterdir())
