"""Mechanical bearing with clearance: the Lankarani-Nikravesh law, single impacts against Hertz
theory, a steady load, the geometric tilt limit, and conservation in the free case."""
import json
import math
from pathlib import Path

import exudyn as exu
import exudyn.itemInterface as items
import exudyn.utilities as eu
import numpy as np
import pytest

from conftest import journal_model

from joints import clearance, contact, journal
from joints.contact import contact_law, hertz_impact, hertz_stiffness, ln_force, material_compliance
from models import momentum
from models.parameters import resolve
from models.satellite import bus_inertia, bus_node_position, camera_inertia, rigid_panel_inertia
from runs.core.cases import CASES
from runs.core.simulate import run, solver_settings

STEEL = dict(E=207e9, nu=0.3)


def test_hertz_stiffness_by_hand():
    """Eqs. (2)-(3) for steel, R_J = 25 mm, c = 0.1 mm:
    σ = 0.91 / (π 207e9) = 1.39933e-12 1/Pa, sqrt(R_B R_J / c) = sqrt(6.275 m) = 2.50500 m^0.5,
    K = 4 / (3π · 2σ) · 2.50500 = 3.7988e11 N/m^1.5."""
    sigma = material_compliance(STEEL["E"], STEEL["nu"])
    assert sigma == pytest.approx(1.39933e-12, rel=1e-5)
    assert hertz_stiffness(0.0251, 0.025, sigma, sigma) == pytest.approx(3.7988e11, rel=1e-4)
    assert contact_law(resolve()).stiffness == pytest.approx(3.7988e11, rel=1e-4)


def test_no_force_without_penetration_and_never_pulling():
    assert ln_force(0.0, 1.0, 0.1, 1e11, 0.9) == 0.0
    assert ln_force(-1e-6, 1.0, 0.1, 1e11, 0.9) == 0.0
    assert ln_force(1e-6, 0.0, 0.1, 1e11, 0.9) == pytest.approx(1e11 * 1e-9)
    # fast separation: the hysteresis term alone would pull
    assert ln_force(1e-6, -10.0, 0.1, 1e11, 0.5) == 0.0


def test_a_contact_event_needs_the_contact_to_open_by_the_separation_gap():
    """ImpactMemory by hand, gap 10 µm: a closure after the contact opened 1 nm (the rattle of
    one lasting contact) is no new event, one after 20 µm is; a closure at the other plane while the
    first touches is an event but no new episode of the journal; every closure still has its
    own onset and δ̇⁻ (the rate of the last free step)."""
    memory = journal.ImpactMemory(separation_gap=1e-5)
    states = [(0.0, -1e-5, 0.2), (0.1, 1e-6, 0.1), (0.2, -1e-9, -0.01), (0.3, 1e-7, 0.05),
              (0.4, -2e-5, -0.1), (0.5, 2e-6, 0.02)]
    for t, penetration, rate in states:
        memory.update(0, penetration, rate, 1.0 if penetration > 0 else 0.0, t)
    assert memory.events[0] == 2 and memory.episode_onsets == [0.1, 0.5]
    assert memory.onset[0] == 0.5 and memory.approach[0] == -0.1
    memory.update(1, 1e-7, 0.01, 1.0, 0.6)      # the upper plane closes while the lower one touches
    assert memory.events[:2] == [2, 1] and memory.episode_onsets == [0.1, 0.5]
    assert memory.first_impact == [0.2, 1e-6, 1.0]    # of the first closure only
    everything = journal.ImpactMemory()           # gap 0: every closure counts
    for t, penetration, rate in states:
        everything.update(0, penetration, rate, 0.0, t)
    assert everything.events[0] == 3


def test_hysteresis_loop_dissipates_the_ln_energy():
    """Loading at +v and unloading at -v through the same depths: unloading is weaker, and the
    loop's area is 2 · 3(1-e²)/4 · K δ^2.5 / 2.5 for v = v⁻ (the hysteresis term's work)."""
    k, e, v = 1e11, 0.8, 0.05
    depths = np.linspace(0.0, 2e-5, 20001)
    loading = np.array([ln_force(d, v, v, k, e) for d in depths])
    unloading = np.array([ln_force(d, -v, v, k, e) for d in depths])
    assert np.all(loading[1:] > unloading[1:])
    dissipated = np.trapezoid(loading - unloading, depths)
    assert dissipated == pytest.approx(2 * 0.75 * (1 - e**2) * k * depths[-1]**2.5 / 2.5, rel=1e-6)


def _journal_model(params, velocity=(0.0, 0.0, 0.0), load=None, spin=0.0):
    """The journal in its housing on the clearance bearing: both support planes touch together
    (stiffness 2K)."""
    return journal_model(clearance.attach, params, velocity, load, spin)


def _simulate(mbs, attachment, params, duration):
    settings = solver_settings({**params, **attachment.solver}, duration)
    assert exu.MainSolverImplicitSecondOrder().SolveSystem(mbs, settings)
    return attachment.summarize({})


def touching_time(t, penetration):
    """Time between the first and the last zero crossing of `penetration`, interpolated."""
    inside = np.flatnonzero(penetration > 0)
    first, last = inside[0], inside[-1]
    onset = np.interp(0.0, penetration[first - 1:first + 1], t[first - 1:first + 1])
    end = np.interp(0.0, penetration[last + 1:last - 1:-1], t[last + 1:last - 1:-1])
    return end - onset


def ln_rebound_ratio(mass, stiffness, restitution, v0, exponent=1.5):
    """Exact rebound/approach ratio of the LN law, m δ'' = -F(δ, δ'), integrated with scipy."""
    from scipy.integrate import solve_ivp

    def rates(t, y):
        return [y[1], -ln_force(y[0], y[1], v0, stiffness, restitution, exponent) / mass]

    def separated(t, y):
        return y[0] + 1e-15 if t > 0 else 1.0
    separated.terminal, separated.direction = True, -1
    solution = solve_ivp(rates, (0.0, 1.0), [0.0, v0], events=separated, rtol=1e-11, atol=1e-16)
    return -solution.y_events[0][0][1] / v0


@pytest.mark.parametrize("restitution, tolerance", [(1.0, 0.002), (0.95, 0.01), (0.9, 0.02), (0.8, 0.06)])
def test_single_impact_against_restitution_and_hertz(restitution, tolerance):
    """Rebound/approach velocity ratio: against the exact solution of the LN law (to 0.5 %:
    this checks the integration and the impact memory), and against e within the accuracy LN
    is known to have. LN derive their damping for small dissipation (e near 1); the model
    restitutes more than e as e falls (Flores et al. 2011: +1.5 % at e = 0.9, +6 % at 0.8),
    so the tolerance widens with 1 - e and e < 0.8 is not tested.
    Peak penetration and contact duration against Hertz's elastic impact (e = 1), with the
    journal's mass on two contacts in parallel (K -> 2K, i.e. m -> m/2)."""
    v0 = 0.1
    params = resolve({"restitution": restitution, "output_period": 2e-6})
    system, mbs, attachment, velocity = _journal_model(params, velocity=(v0, 0.0, 0.0))
    summary = _simulate(mbs, attachment, params, 0.002)   # one crossing of the clearance and back
    rebound = -mbs.GetSensorStoredData(velocity)[-1, 1]
    assert summary["contact_events"]["radial_lower"] == summary["contact_events"]["radial_upper"] == 1
    law = contact_law(params)
    exact = ln_rebound_ratio(params["camera_mass"] / 2, law.stiffness, restitution, v0)
    assert rebound / v0 == pytest.approx(exact, rel=0.005)
    assert rebound / v0 == pytest.approx(restitution, abs=tolerance)
    if restitution == 1.0:
        peak, duration = hertz_impact(params["camera_mass"] / 2, law.stiffness, v0)
        assert summary["penetration_max_m"] == pytest.approx(peak, rel=0.01)
        offset = mbs.GetSensorStoredData(attachment.sensors["journal_offset"])   # at step ends
        assert touching_time(offset[:, 0], offset[:, 1] - params["clearance_radial"]) == pytest.approx(
            duration, rel=0.02)


def test_steady_load_penetration():
    """A steady radial load F shared by the two planes: δ = (F / (2K))^(2/3)."""
    force = 2000.0
    params = resolve({"restitution": 0.5})
    system, mbs, attachment, _ = _journal_model(params, load=(force, 0.0, 0.0))
    _simulate(mbs, attachment, params, 0.05)
    offset = mbs.GetSensorStoredData(attachment.sensors["journal_offset"])
    stiffness = contact_law(params).stiffness
    expected = (force / (2 * stiffness)) ** (2 / 3)
    assert offset[-1, 1] - params["clearance_radial"] == pytest.approx(expected, rel=1e-3)
    assert offset[-1, 2] - params["clearance_radial"] == pytest.approx(expected, rel=1e-3)


@pytest.fixture(scope="module")
def free_clearance():
    """The free case's violent first second (rigid panel, so kinetic energy is that of rigid
    bodies), sampled finely."""
    params = resolve({"free_duration": 1.0, "panel_model": "rigid", "output_period": 1e-4})
    return params, run(CASES["free"], "clearance", params)


@pytest.mark.slow
def test_tilt_within_geometric_limit(free_clearance):
    """Contact at two planes L apart: tilt ≤ atan((2c + 2δ_max) / L)."""
    params, result = free_clearance
    limit = math.degrees(math.atan((2 * params["clearance_radial"] + 2 * result.metrics["penetration_max_m"])
                                   / params["bearing_span"]))
    assert result.metrics["camera_attitude_error_max_deg"] <= limit
    assert result.metrics["camera_attitude_error_max_deg"] >= 0.85 * math.degrees(
        2 * params["clearance_radial"] / params["bearing_span"])   # and it is nearly reached


@pytest.mark.slow
def test_free_case_conserves_momentum(free_clearance):
    _, result = free_clearance
    assert result.metrics["contact_events_total"] > 10
    assert result.metrics["angular_momentum_drift"] <= 1e-5
    assert result.metrics["linear_momentum_drift"] <= 1e-5


@pytest.mark.slow
def test_kinetic_energy_never_rises_across_an_impact(free_clearance):
    """Sampled only when no contact is active: then there is no contact energy, and between
    two such samples the energy can only have been dissipated by impacts. The integrator's
    energy error across an impact is allowed up to 1e-5 of the energy (measured at 20 steps per
    impact: 1.7e-6 with the free case's step fraction 0.9, 3.6e-7 with Exudyn's adaptive step; 4e-9
    at 80), against 9 % dissipated by the impacts of this second (the same to 1e-5 at both)."""
    params, result = free_clearance
    data = result.sensor_data

    def energy(body, inertia):
        return momentum.rigid_body_kinetic_energy(
            inertia.Mass(), inertia.COM(), inertia.InertiaCOM(), data[f"{body}_velocity"][:, 1:4],
            data[f"{body}_rotation_matrix"][:, 1:10].reshape(-1, 3, 3), data[f"{body}_angular_velocity"][:, 1:4])

    origin = bus_node_position(params)
    total = (energy("bus", (bus_inertia(params) + rigid_panel_inertia(params)).Translated(-origin))
             + energy("camera", camera_inertia(params)))
    offset = data["journal_offset"]
    free = ((offset[:, 1] < params["clearance_radial"]) & (offset[:, 2] < params["clearance_radial"])
            & (np.abs(offset[:, 3]) < params["clearance_axial"]))
    free_energy = total[free]
    assert free.sum() > 100
    assert np.all(np.diff(free_energy) <= 1e-5 * free_energy[0])
    assert free_energy[-1] < 0.95 * free_energy[0]    # impacts did dissipate


# --- Friction: Ambrósio's modified Coulomb law at the contacts (docs/scan.md)

def test_friction_law_by_hand():
    """c_d is 0 up to v0, 1/2 halfway, 1 from v1; the force opposes the slip with μ F_n at
    full slip; a thrust face's torque opposes the spin, μ F_n R_J; a radial contact's moment
    about the journal centre is R_J n × F_t."""
    assert [contact.friction_factor(s, 1e-4, 1e-2) for s in (0.0, 1e-4, 5.05e-3, 1e-2, 1.0)] == pytest.approx(
        [0.0, 0.0, 0.5, 1.0, 1.0])
    law = contact.FrictionLaw(0.1, 1e-4, 1e-2, 0.025)
    assert law.ratio(0.3**2 + 0.4**2) * 100.0 * np.array([0.3, -0.4]) == pytest.approx([-6.0, 8.0])
    assert law.ratio(1e-10) == 0.0
    assert law.thrust(100.0, 50.0) == pytest.approx(-0.1 * 100.0 * 0.025)
    # contact on +x (u = c e_x), the journal spinning: its surface moves along +y there
    load = law.radial(100.0, (1e-4, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 50.0), 1e-4)
    assert load == pytest.approx((-100.0, -10.0, 0.0, 0.0, 0.0, -10.0 * 0.025))



@pytest.mark.parametrize("friction", ["off", "on"])
def test_symbolic_loads_and_reactions_equal_the_python_law(friction):
    """The symbolic loads, written as few factors times vectors (contact.radial_load_expression),
    give the Python law's load and -u x f of its force, radial and axial, touching or not, at
    the exact start u = 0 (where the normal is undefined and nothing may be 0/0)."""
    from joints.bearing import reaction_of

    params = resolve({"bearing_friction": friction, "friction_coefficient": 0.3})
    bearing = journal.ClearanceBearing(params)
    bearing.memory.approach = [0.26, 1e-6, 0.05, 0.26]
    impact = [exu.symbolic.Real(f"impact_{name}", value)
              for name, value in zip(contact.CONTACTS, bearing.memory.approach, strict=True)]
    u, v, w = (exu.symbolic.Vector(name, [0.0] * 3) for name in ("u", "v", "w"))
    expressions = bearing.load_expressions(exu.symbolic, impact, friction=friction == "on")
    loads = [(bearing.radial_load, 0), (bearing.radial_load, 1), (bearing.axial_load, None)]
    c, ca = params["clearance_radial"], params["clearance_axial"]
    rng = np.random.default_rng(2)
    states = [np.zeros((3, 3))] + [np.array([[*(c + depth) * np.array([math.cos(a), math.sin(a)]), ca * z],
                                             rng.normal(size=3) * 0.05, rng.normal(size=3) * 5.0])
                                   for depth, a, z in zip(rng.uniform(-3e-6, 3e-5, 40), rng.uniform(0, 6.3, 40),
                                                          rng.uniform(-1.3, 1.3, 40), strict=True)]
    touching = 0
    for state in states:
        for variable, value in zip((u, v, w), state, strict=True):
            variable.SetVector(list(value))
        for expression, (law, plane) in zip(expressions, loads, strict=True):
            if friction == "on":
                expected = law(plane, *state) if plane is not None else law(*state)
            else:
                force = (bearing.radial_force(plane, *state[:2]) if plane is not None
                         else bearing.axial_force(*state[:2]))
                expected = (*force, 0.0, 0.0, 0.0)
            symbolic = expression(u, v, w)
            np.testing.assert_allclose(symbolic.load.Evaluate(), expected, rtol=1e-10, atol=1e-9)
            np.testing.assert_allclose(symbolic.reaction.Evaluate(), reaction_of(state[0], expected[:3]),
                                       rtol=1e-10, atol=1e-13)
            touching += any(expected)
    assert touching > 40


def test_without_friction_the_bearing_is_the_frictionless_one():
    """bearing_friction = on with friction_coefficient = 0 builds the frictionless connectors: the
    free case's first 0.05 s gives the numbers of the code without friction
    (tests/data/clearance_frictionless.json, made by that code at its last change, main 77e0d6c;
    equal bit for bit on the machine that recorded them). Round-off moves them, measured with
    both laws against another floating-point path (exudynCPPfast, EXUDYN_MODULE=fast) and against
    initial rates scaled by 1 ± 1e-15: final error 5.9e-9, largest error 1.9e-11, final ω 4.6e-12,
    penetration and forces 2.1e-12, the event count not at all, the momentum drift (itself
    round-off, 7.8e-10) 5.1e-4. Each tolerance is the power of ten at least 100x its change."""
    stored = json.loads((Path(__file__).parent / "data" / "clearance_frictionless.json").read_text())
    tolerance = {"camera_attitude_error_max_deg": 1e-9, "camera_attitude_error_final_deg": 1e-6,
                 "bus_angular_velocity_final_rad_s": 1e-9, "contact_events_total": 0, "penetration_max_m": 1e-9,
                 "contact_force_max_n": 1e-9, "first_impact_force_n": 1e-9, "angular_momentum_drift": 0.1}
    for force_law, expected in stored.items():
        params = resolve({"free_duration": 0.05, "panel_model": "rigid", "force_law": force_law,
                          "bearing_friction": "on", "friction_coefficient": 0.0,
                          "paper_contact_step_fraction": 0.0})    # the step control they were made with
        metrics = run(CASES["free"], "clearance", params).metrics
        assert "friction_work_j" not in metrics
        assert set(expected) == set(tolerance)
        for name, value in expected.items():
            assert metrics[name] == pytest.approx(value, rel=tolerance[name], abs=0), (force_law, name)


def _spinning_journal(params, velocity, spin, duration):
    """The journal of _journal_model, spinning at `spin` about the axis and moving at
    `velocity`, simulated for `duration`: (kinetic energy at the start and the end [J], the
    summary, the journal offset sensor)."""
    _, mbs, attachment, speed = _journal_model(params, velocity, spin=spin)
    rate = mbs.AddSensor(items.SensorNode(nodeNumber=mbs.GetObject(1)["nodeNumber"], storeInternal=True,
                                          writeToFile=False, outputVariableType=exu.OutputVariableType.AngularVelocity))
    mbs.Assemble()
    summary = _simulate(mbs, attachment, params, duration)
    v, w = (mbs.GetSensorStoredData(s)[:, 1:4] for s in (speed, rate))
    inertia = eu.InertiaSphere(params["camera_mass"], 0.05)
    energy = 0.5 * inertia.Mass() * np.sum(v**2, axis=1) + 0.5 * np.einsum("ti,ij,tj->t", w, inertia.Inertia(), w)
    return energy, summary, mbs.GetSensorStoredData(attachment.sensors["journal_radial_lower_offset"])


def test_friction_work_equals_the_energy_lost_in_an_impact():
    """An elastic impact (e = 1: the normal force stores and returns its energy) of a journal
    spinning at 20 rad/s: it slides through the whole contact (slip R_J ω = 0.5 m/s), and the
    kinetic energy it loses is the friction work the bearing counts, to 1e-3."""
    params = resolve({"restitution": 1.0, "bearing_friction": "on", "friction_coefficient": 0.1,
                      "contact_steps_per_impact": 40, "output_period": 1e-5})
    energy, summary, _ = _spinning_journal(params, (0.1, 0.0, 0.0), 20.0, 0.002)
    assert summary["contact_events"]["radial_lower"] == summary["contact_events"]["radial_upper"] == 1
    lost = energy[0] - energy[-1]
    assert lost > 0.01 * energy[0]
    assert summary["friction_work_j"] == pytest.approx(lost, rel=1e-3)


def _contact_angles(offset, clearance_radial):
    """Polar angles [deg, unwrapped] of the journal centre where each contact began."""
    r = np.hypot(offset[:, 1], offset[:, 2])
    touching = r > clearance_radial
    onsets = np.flatnonzero(touching[1:] & ~touching[:-1]) + 1
    return np.degrees(np.unwrap(np.arctan2(offset[onsets, 2], offset[onsets, 1])))


@pytest.mark.parametrize("friction", [0.1, 0.0])
def test_a_spinning_journal_whirls_backward_in_contact(friction):
    """A journal spinning at 20 rad/s (+z) thrown at the bearing wall: at each contact its
    surface slides forward over the bearing, so friction kicks its centre backward, and the
    contacts march round the bearing against the spin: the friction-driven backward whirl of
    a rotor rubbing its stator (H. F. Black, J. Mech. Eng. Sci. 10, 1968; D. Childs,
    Turbomachinery Rotordynamics, 1993), which ends in continuous backward rolling (dry whip, the
    next few ms, not simulated here). Without friction it bounces back and forth through the centre."""
    params = resolve({"bearing_friction": "on", "friction_coefficient": friction, "restitution": 0.5,
                      "output_period": 1e-5})
    _, summary, offset = _spinning_journal(params, (0.05, 0.0, 0.0), 20.0, 0.025)
    angles = _contact_angles(offset, params["clearance_radial"])
    assert len(angles) >= 3
    if friction:
        assert len(angles) >= 5 and np.all(np.diff(angles) < 0.0) and angles[-1] - angles[0] < -360.0
        assert summary["friction_work_j"] > 0.0
    else:
        steps = np.diff(angles)
        assert np.max(np.abs(np.abs(steps) - 180.0)) < 1e-3       # across the centre, along one line


def test_whirl_watch_by_hand():
    """Backward (against the spin), faster than the ratio times the spin, in contact, with the
    journal spinning, for the duration: only then."""
    watch = journal.WhirlWatch(ratio=10.0, min_spin=1.0, duration=0.01)
    u, backward, forward = (1e-4, 0.0, 0.0), (0.0, -0.2, 0.0), (0.0, 0.2, 0.0)   # orbit rate -2000 / +2000 rad/s
    assert not watch.update(0.0, u, forward, 20.0, True)
    assert not watch.update(0.001, u, backward, 20.0, False)          # not touching
    assert not watch.update(0.002, u, backward, 0.5, True)            # spin too slow
    assert not watch.update(0.003, u, (0.0, -0.01, 0.0), 20.0, True)  # 100 rad/s: under 10 x 20
    assert not any(watch.update(0.004 + k * 1e-3, u, backward, 20.0, True) for k in range(10))
    assert watch.update(0.014, u, backward, 20.0, True) and "from t = 0.004 s" in watch.found


def test_a_journal_in_dry_whip_ends_the_run_as_a_result():
    """The spinning journal of the whirl test goes on to roll backward round the bearing (dry
    whip, about 29 ms after it was thrown): the watch ends the run 5 ms into it, with the reason."""
    params = resolve({"bearing_friction": "on", "friction_coefficient": 0.1, "restitution": 0.5,
                      "clearance_whip_duration": 0.005})
    _, mbs, attachment, _ = _journal_model(params, (0.05, 0.0, 0.0), spin=20.0)
    solver = exu.MainSolverImplicitSecondOrder()
    solver.SolveSystem(mbs, solver_settings({**params, **attachment.solver}, 0.1))
    assert attachment.ended() is not None and "dry whip" in attachment.ended()
    assert 0.025 < solver.it.currentTime < 0.05
