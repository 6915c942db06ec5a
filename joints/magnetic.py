"""Active magnetic bearings (the paper's connection (c)): one axial, two radial, PD current control.

Force law per controlled axis (Sec. 3.2-3.3, docs/model.md): the controller sets the offset
current from the measured rotor displacement, Δi = K_P Δx + K_D Δẋ, and the stator pair gives
    paper sign    F = -2 k_i Δi - 2 k_s Δx      (Eq. 8/9 as printed: k_s restoring)
    physical sign F = -2 k_i Δi + 2 k_s Δx      (force grows as the gap closes: k_s destabilising)
so the closed loop is a spring-damper with k = 2 k_i K_P ± 2 k_s and d = 2 k_i K_D. Being linear,
the law also runs as Exudyn's built-in spring-damper with those k and d (force_law = builtin), and
being plain arithmetic it records unchanged as a symbolic user function (force_law = symbolic).

Beyond the paper (docs/magnetic-bearing.md; pure physics in joints/amb.py), each a parameter
whose default keeps the paper's bearing: the force from the currents of a differential
electromagnet pair (mag_model = nonlinear), a digital controller (mag_controller = digital)
whose held currents the compiled law reads as named symbolic values set once per step, a
touchdown bearing (mag_touchdown) with the clearance bearing's contact law, friction and step
control, and a loss of power (amb_failure_axes at amb_failure_time), after which a dry whip on
the touchdown bearing ends the run as the clearance bearing's does (joints.clearance.WhirlWatch).
"""
from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass

import numpy as np

from joints import amb
from joints.attachment import Attachment
from joints.clearance import (STEP_CONTROL, ClearanceBearing, ContactSteps, FrictionalConnector, FrictionMeter,
                              WhirlWatch, angular_velocities, impact_velocity_variables)
from joints.connection import Connection
from joints.bearing import BearingConnector, ReactionMoment, connector_states, reaction_of
from joints.loads import connector_load
from models.geometry import bearing_center, radial_bearing_positions
from models.hooks import combine_post_newton
from models.parameters import ParameterError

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
        return self.force_at_current(displacement, self.current(displacement, velocity))

    def force_at_current(self, displacement, current):
        """The linearised stator pair's force [N] at offset current `current` (Eqs. 8-9)."""
        return -2.0 * self.ki * current + _KS_SIGN[self.sign] * 2.0 * self.ks * displacement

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


def stability_problems(params) -> list[str]:
    """Why the closed loop is unstable under `mag_sign`, one line per cause: with stiffness
    k <= 0 or damping d < 0 the rotor leaves the bearing exponentially, so the run's numbers
    would describe a bearing that cannot exist. Empty if both axes are stable."""
    problems = []
    for axis, law in (("radial", radial_law(params)), ("axial", axial_law(params))):
        where = f"magnetic {axis} bearing unstable with mag_sign = {law.sign}"
        if law.stiffness <= 0.0:
            ks_term = "+ 2 k_s" if _KS_SIGN[law.sign] < 0 else "- 2 k_s"
            needed = (f"; needs mag_kp_{axis} > {_KS_SIGN[law.sign] * law.ks / law.ki:.6g} A/m"
                      if law.ki > 0.0 else "")
            problems.append(f"{where}: closed-loop stiffness 2 k_i K_P {ks_term} = "
                            f"{law.stiffness:.4g} N/m must be > 0{needed}")
        if law.damping < 0.0:
            problems.append(f"{where}: closed-loop damping 2 k_i K_D = {law.damping:.4g} N s/m "
                            f"must be >= 0 (mag_kd_{axis}, mag_ki_{axis})")
    return problems


def bearing_force(radial: AxisLaw | None, axial: AxisLaw | None, displacement, velocity) -> tuple:
    """Force on the rotor [N] in the housing frame of a bearing that controls x, y (radial)
    and/or z (axial); `displacement`, `velocity` are the rotor's relative to the housing.
    Plain floats (or exudyn.symbolic values): this runs inside the solver's residual, where
    numpy's call overhead dominates."""
    fx = fy = fz = 0.0
    if radial is not None:
        fx = radial.force(displacement[0], velocity[0])
        fy = radial.force(displacement[1], velocity[1])
    if axial is not None:
        fz = axial.force(displacement[2], velocity[2])
    return fx, fy, fz


def linear_coefficients(radial: AxisLaw | None, axial: AxisLaw | None) -> tuple:
    """((k_x, k_y, k_z), (d_x, d_y, d_z)) [N/m, N s/m] of the bearing_force of these axes, which
    is -k u - d v per axis: the built-in connector's stiffness and damping."""
    laws = (radial, radial, axial)
    return (tuple(law.stiffness if law else 0.0 for law in laws),
            tuple(law.damping if law else 0.0 for law in laws))


def _bearings(params):
    """(name, position in the body frame, radial law or None, axial law or None)."""
    lower, upper = radial_bearing_positions(params)
    radial, axial = radial_law(params), axial_law(params)
    return (("radial_lower", lower, radial, None),
            ("radial_upper", upper, radial, None),
            ("axial", bearing_center(params), None, axial))


def touchdown_on(params) -> bool:
    """Whether the touchdown bearing is in the model ('auto' outside a case: no; a case
    settles 'auto' first, runs.core.cases.settled)."""
    return params["mag_touchdown"] == "on"


def failing_loops(params) -> tuple:
    """The loops (amb.LOOPS) that lose power at amb_failure_time ('auto' outside a case: none)."""
    choice = params["amb_failure_axes"]
    return amb.LOOPS if choice == "all" else (choice,) if choice in amb.LOOPS else ()


def notch_on(params) -> bool:
    """Whether the radial controllers reject the unbalance ('auto' outside a case: no)."""
    return params["mag_unbalance_rejection"] == "notch"


def extended(params) -> bool:
    """Whether anything beyond the paper's linear continuous PD is in the model."""
    return (params["mag_model"] != "linear" or params["mag_controller"] != "continuous" or touchdown_on(params)
            or bool(failing_loops(params)) or notch_on(params))


def notch_settings(params) -> tuple:
    """(Ω, ε, T per axis of amb.AXES) of the unbalance rejection (joints.amb.notch_matrices): the
    notch at |scan_rate| with T = 1/S(jΩ) on the radial axes (0: none on the axial one), S the
    single-axis sensitivity of the continuous PD carrying half the camera (amb.axis_sensitivity;
    at the scan frequency, far below the bearing modes and the sample rate, it is the
    quasi-static ratio of the passive to the closed-loop stiffness, which the digital loop shares)."""
    law, rate = radial_law(params), abs(params["scan_rate"])
    sensitivity = complex(amb.axis_sensitivity(rate, 0.5 * params["camera_mass"], law.ks, law.ki, law.kp, law.kd,
                                                _KS_SIGN[law.sign]))
    gains = tuple(1.0 / sensitivity if owner != "axial" else 0.0 for owner in amb.AXIS_LOOP)
    return rate, 2.0 * math.pi * params["mag_notch_bandwidth_hz"], gains


def pair_laws(params) -> dict:
    """The differential pair of the radial and of the axial axes (joints.amb.pair_law)."""
    gap = params["mag_air_gap"]
    return {"radial": amb.pair_law(params["mag_ks_radial"], params["mag_ki_radial"], gap),
            "axial": amb.pair_law(params["mag_ks_axial"], params["mag_ki_axial"], gap)}


def bandwidth_hz(params) -> float:
    """The bearing's closed-loop bandwidth: the fastest pole of any axis, each axis carrying its
    share of the camera (half on each radial bearing, all on the axial one)."""
    m = params["camera_mass"]
    return max(amb.closed_loop_bandwidth_hz(law.stiffness, law.damping, mass)
               for law, mass in ((radial_law(params), 0.5 * m), (axial_law(params), m)))


def sample_period(params) -> float:
    return 1.0 / params["mag_sample_rate"]


def solver_step(params) -> float:
    """The solver step: step_size, or with the digital controller the largest step not above it
    that divides the sample period (a command then changes only at a step's start)."""
    if params["mag_controller"] != "digital":
        return params["step_size"]
    period = sample_period(params)
    return period / max(1, math.ceil(period / params["step_size"] - 1e-9))


def parameter_problems(params) -> list[str]:
    """Why the magnetic bearing cannot run with `params` at all, one line per cause: a law the
    chosen force_law cannot express, the pair law with the paper's sign, a digital controller
    sampling too slowly for the bearing, and bearings the solver step cannot resolve
    (resolution_problems, with the digital controller's step)."""
    problems = []
    if params["force_law"] == "builtin" and extended(params):
        problems.append("force_law = builtin is Exudyn's linear spring-damper, i.e. only the paper's linear "
                        "continuous PD without touchdown bearing, power failure or notch; choose force_law = symbolic "
                        "or python")
    if params["mag_model"] == "nonlinear" and params["mag_sign"] != "physical":
        problems.append("mag_model = nonlinear is a real electromagnet pair, whose k_s destabilises: it needs "
                        "mag_sign = physical")
    if notch_on(params):
        if params["mag_sign"] != "paper":
            problems.append("mag_unbalance_rejection = notch takes its gain from the single-axis sensitivity, which "
                            "holds the paper sign's loop; with mag_sign = physical the tilt-coupled loop at the scan "
                            "frequency needs the multivariable gain (the stability review finds the notch unstable)")
        scan_hz = abs(params["scan_rate"]) / (2.0 * math.pi)
        if params["mag_notch_bandwidth_hz"] >= scan_hz:
            problems.append(f"mag_notch_bandwidth_hz = {params['mag_notch_bandwidth_hz']:g} Hz: the notch at the scan "
                            f"frequency ({scan_hz:.4g} Hz, scan_rate) must be narrower than it")
    if params["mag_controller"] == "digital":
        bandwidth = bandwidth_hz(params)
        if params["mag_sample_rate"] < 2.0 * bandwidth:
            problems.append(f"mag_sample_rate = {params['mag_sample_rate']:g} Hz is below twice the bearing's "
                            f"closed-loop bandwidth ({bandwidth:.4g} Hz, its fastest axis): the digital controller "
                            "cannot follow it")
    return problems + resolution_problems({**params, "step_size": solver_step(params)})


class LawInputs:
    """What the force laws read besides the rotor's state, set by the step hooks once per step:
    the held current of each axis (digital controller; amb.AXES order) and the power of each
    loop (1, or 0 once it failed; amb.LOOPS order). Floats for the Python laws and, where the
    law is symbolic, named exudyn.symbolic values with the same values."""

    def __init__(self, digital: bool, failing: bool, symbolic: bool, notch: bool = False):
        import exudyn as exu

        self.current = [0.0] * len(amb.AXES) if digital else None
        self.power = [1.0] * len(amb.LOOPS) if failing else None
        self.notch = ([0.0] * len(amb.AXES), [0.0] * len(amb.AXES)) if notch else None
        real = exu.symbolic.Real
        self.current_symbols = (tuple(real(f"mag_current_{axis}", 0.0) for axis in amb.AXES)
                                if digital and symbolic else None)
        self.power_symbols = (tuple(real(f"mag_power_{loop}", 1.0) for loop in amb.LOOPS)
                              if failing and symbolic else None)
        self.notch_symbols = (tuple(tuple(real(f"mag_notch_{kind}_{axis}", 0.0) for axis in amb.AXES)
                                    for kind in ("offset", "rate")) if notch and symbolic else None)

    def set_notch(self, offsets, rates) -> None:
        """The continuous notch's estimate (w, w') of each axis, subtracted from what the PD senses."""
        for values, new, symbols in zip(self.notch, (offsets, rates), self.notch_symbols or (None, None), strict=True):
            values[:] = new
            if symbols is not None:
                for variable, value in zip(symbols, new, strict=True):
                    variable.SetValue(value)

    def set_currents(self, values) -> None:
        self.current[:] = values
        if self.current_symbols is not None:
            for variable, value in zip(self.current_symbols, values, strict=True):
                variable.SetValue(value)

    def cut_power(self, loop: int) -> None:
        self.power[loop] = 0.0
        if self.power_symbols is not None:
            self.power_symbols[loop].SetValue(0.0)

    def symbols(self) -> tuple:
        return (*(self.current_symbols or ()), *(self.power_symbols or ()),
                *(symbol for kind in (self.notch_symbols or ()) for symbol in kind))


class BearingLaw:
    """The force law of one connector of the extended bearing: the magnetic force of its
    controlled axes (linear or pair law, at the PD's current or the held digital current, times
    the loop's power) plus the touchdown bearing's contact force (`contact`, a function of
    (u, v), and its symbolic twin `contact_expression`). With the touchdown bearing's friction,
    `load` and `load_expression` give the six-component load of a FrictionalConnector: the
    magnetic force plus the touchdown bearing's load (`contact_load`, of (u, v, w), and
    `contact_load_expression`, which also gives the reaction moment -u × f of the whole force),
    whose `force` stays the normal part (for the friction power)."""

    def __init__(self, components, law: AxisLaw, pair, loop: int, inputs: LawInputs, contact=None,
                 contact_expression=None, contact_load=None, contact_load_expression=None):
        self.components = components      # ((housing component, axis index in amb.AXES), ...)
        self.law, self.pair, self.loop, self.inputs = law, pair, loop, inputs
        self.contact, self.contact_expression = contact, contact_expression
        self.contact_load, self.contact_load_expression = contact_load, contact_load_expression

    def _magnetic(self, u, v, sym=None):
        """The controlled axes' force: from the inputs' numbers, or with `sym` from their symbols."""
        inputs = self.inputs
        currents, power, notch = ((inputs.current, inputs.power, inputs.notch) if sym is None else
                                  (inputs.current_symbols, inputs.power_symbols, inputs.notch_symbols))
        f = [0.0, 0.0, 0.0]
        for component, axis in self.components:
            x = u[component]
            if currents is not None:
                current = currents[axis]
            elif notch is not None:      # the PD does not see the synchronous estimate
                current = self.law.current(x - notch[0][axis], v[component] - notch[1][axis])
            else:
                current = self.law.current(x, v[component])
            force = self.pair.force(x, current, sym) if self.pair is not None else self.law.force_at_current(x, current)
            f[component] = force if power is None else power[self.loop] * force
        return f

    def force(self, u, v):
        f = self._magnetic(u, v)
        if self.contact is not None:
            f = [a + b for a, b in zip(f, self.contact(u, v), strict=True)]
        return tuple(f)

    def expression(self, u, v):
        import exudyn as exu

        f = self._magnetic(u, v, exu.symbolic)
        if self.contact_expression is not None:
            f = [a + b for a, b in zip(f, self.contact_expression(u, v), strict=True)]
        return tuple(f)

    def load(self, u, v, w):
        f = self._magnetic(u, v)
        return tuple(a + b for a, b in zip((*f, 0.0, 0.0, 0.0), self.contact_load(u, v, w), strict=True))

    def load_expression(self, u, v, w):
        import exudyn as exu

        f = self._magnetic(u, v, exu.symbolic)
        load, reaction = self.contact_load_expression(u, v, w)
        return ((*(a + b for a, b in zip(f, load[:3], strict=True)), *load[3:]),
                tuple(a + b for a, b in zip(reaction_of(u, f), reaction, strict=True)))


def attach(mbs, bodies, params, sensor_dir=None) -> Attachment:
    """One connector per bearing (joints.bearing) evaluating the force law as force_law says, a
    displacement sensor per bearing, and the reaction moment that keeps the force pairs
    collinear (joints.bearing.ReactionMoment: in C++ for the symbolic law, held over each step
    for the built-in one); beyond the paper's bearing (`extended`), the digital controller,
    touchdown bearing and power failure (_attach_extended)."""
    problems = parameter_problems(params)
    if problems:
        raise ParameterError("\n".join(problems))
    if extended(params):
        return _attach_extended(mbs, bodies, params, sensor_dir)
    sensors, connectors = {}, []
    for name, position, radial, axial in _bearings(params):
        connector = BearingConnector(mbs, bodies, params, position, functools.partial(bearing_force, radial, axial),
                                     linear=linear_coefficients(radial, axial))
        sensors[f"bearing_{name}_offset"] = connector.offset_sensor
        connectors.append(connector)
    reaction = ReactionMoment(mbs, bodies.bus_node, connectors)
    excursion = _ExcursionCheck(params)
    check_period, next_check = params["output_period"], [0.0]

    def pre_step(mbs_, t):
        """The held moment (built-in law) every step; the excursion once per output period,
        which a diverging rotor takes many of to leave the limit (a check per step would cost
        the symbolic law a third of its run)."""
        if not reaction.held and t < next_check[0]:
            return True
        states = connector_states(mbs_, connectors)
        reaction.start_step(states)
        if t < next_check[0]:
            return True
        next_check[0] = t + check_period
        return excursion.check(states, t)     # False stops the solver

    arms = [position - bearing_center(params) for _, position, _, _ in _bearings(params)]

    def bearing_load(mbs_):
        states = connector_states(mbs_, connectors)
        return connector_load([(u, c.force(u, v)) for c, (u, v) in zip(connectors, states, strict=True)], arms)

    return Attachment(sensors, lambda sensor_data: summarize(sensor_data, params),
                      problem=excursion.problem,
                      keep=tuple(c.symbolic for c in connectors if c.symbolic is not None),
                      pre_step=(pre_step,), bearing_load=bearing_load)


class _ExcursionCheck:
    """Stops a run whose rotor leaves mag_excursion_limit (an unstable or overloaded bearing: the
    linear law means nothing there) or, with the pair law, reaches the stator (the air gap)."""

    def __init__(self, params):
        self.limit, self.failure = params["mag_excursion_limit"], None
        self.stator = params["mag_model"] == "nonlinear" and params["mag_air_gap"] < self.limit
        if self.stator:
            self.limit = params["mag_air_gap"]

    def check(self, states, t) -> bool:
        largest = max(math.sqrt(sum(x * x for x in u)) for u, _ in states)
        if largest <= self.limit:
            return True
        if self.stator:
            self.failure = (f"magnetic rotor excursion {largest * 1e3:.3g} mm reached the stator (air gap "
                            f"{self.limit * 1e3:g} mm) at t = {t:.6g} s: set mag_touchdown = on to protect it")
        else:
            self.failure = (f"magnetic rotor excursion {largest * 1e3:.3g} mm exceeds mag_excursion_limit = "
                            f"{self.limit * 1e3:g} mm at t = {t:.6g} s: the bearing is unstable or overloaded "
                            "(check the gains and mag_sign)")
        return False

    def problem(self):
        return self.failure


def _attach_extended(mbs, bodies, params, sensor_dir=None) -> Attachment:
    """The bearing with whatever of the digital controller, pair law, touchdown bearing and
    power failure `params` asks for. Hooks, in order: the touchdown bearing's (impact memory,
    contact step control; joints.clearance.ContactSteps), then the bearing's own: the power cut,
    the controller's sample and held currents, the reaction moment, with touchdown friction its
    work (FrictionMeter) and, after a power failure, the whirl watch, and the excursion check
    before each step; after Newton, no step may cross a sample instant or the failure time."""
    import exudyn as exu

    from models.sensors import add_user_sensor   # Exudyn: imported only to assemble

    symbolic = params["force_law"] == "symbolic"
    digital = params["mag_controller"] == "digital"
    failing = failing_loops(params)
    pairs = pair_laws(params) if params["mag_model"] == "nonlinear" else {"radial": None, "axial": None}
    notch = notch_on(params)
    inputs = LawInputs(digital, bool(failing), symbolic, notch and not digital)
    step = solver_step(params)
    touchdown = contact = meter = watch = None
    impact_velocities = ()
    contacts = contact_expressions = loads = load_expressions = (None, None, None)
    if touchdown_on(params):
        gap = params["mag_touchdown_gap"]
        touchdown = ClearanceBearing(params, radial_clearance=gap, axial_clearance=gap)
        contacts = (functools.partial(touchdown.radial_force, 0), functools.partial(touchdown.radial_force, 1),
                    touchdown.axial_force)
        impact_velocities = impact_velocity_variables(params)
        if impact_velocities:
            contact_expressions = touchdown.force_expressions(exu.symbolic, impact_velocities)
        if touchdown.friction is not None:
            loads = (functools.partial(touchdown.radial_load, 0), functools.partial(touchdown.radial_load, 1),
                     touchdown.axial_load)
            if impact_velocities:
                load_expressions = touchdown.load_expressions(exu.symbolic, impact_velocities)
    sensors, connectors = {}, []
    layout = (((0, 0), (1, 1)), ((0, 2), (1, 3)), ((2, 4),))   # (housing component, axis) per connector
    for index, (name, position, radial, axial) in enumerate(_bearings(params)):
        law = BearingLaw(layout[index], radial or axial, pairs["radial" if radial else "axial"],
                         amb.LOOPS.index(name), inputs, contacts[index], contact_expressions[index], loads[index],
                         load_expressions[index])
        if law.contact_load is not None:
            connector = FrictionalConnector(mbs, bodies, params, position, law.load, law.force,
                                            law.load_expression if symbolic else None)
        else:
            connector = BearingConnector(mbs, bodies, params, position, law.force,
                                         law.expression if symbolic else None)
        sensors[f"bearing_{name}_offset"] = connector.offset_sensor
        connectors.append(connector)
    reaction = ReactionMoment(mbs, bodies.bus_node, connectors)
    if touchdown is not None:
        contact = ContactSteps(touchdown, connectors, params, impact_velocities, long_step=step)
    if touchdown is not None and touchdown.friction is not None:
        meter = FrictionMeter(connectors)
        if failing:      # a rotor dropped with friction can go into dry whip: the run ends there, a result
            watch = WhirlWatch(params["clearance_whip_whirl_ratio"], params["clearance_whip_min_spin"],
                               params["clearance_whip_duration"])
    controller = amb.DigitalController(digital_settings(params)) if digital else None
    continuous_notch = _ContinuousNotch(notch_settings(params), inputs) if notch and not digital else None
    excursion = _ExcursionCheck(params)
    events = _Events(params, failing)
    for loop in events.failures_due(0.0):      # failed from the start: already in the initial state
        inputs.cut_power(loop)
    start_of_step = exu.ConfigurationType.StartOfStep

    def measured(states):
        (ul, _), (uu, _), (ua, _) = states
        return [ul[0], ul[1], uu[0], uu[1], ua[2]]

    def pre_step(mbs_, t):
        t_start = mbs_.systemData.GetTime(start_of_step)
        states = contact.states if contact is not None else connector_states(mbs_, connectors)
        for loop in events.failures_due(t_start):
            inputs.cut_power(loop)
        if controller is not None:
            inputs.set_currents(controller.start_step(t_start, t, lambda: measured(states)))
        if continuous_notch is not None:
            rates = measured([(v, None) for _, v in states])      # the same components of the velocities
            continuous_notch.start_step(t_start, measured(states), rates)
        if reaction.held:
            reaction.start_step(states)
        events.track(t_start, states, contact)
        if meter is not None:
            loaded = contact.loaded()
            meter.start_step(mbs_, t_start, states, loaded)
            if watch is not None and watch.update(t_start, *states[0], connectors[0].spin[2], loaded[0]):
                return False          # dry whip: a result up to here (ended)
        return excursion.check(states, t)     # False stops the solver

    def post_newton(mbs_, t):
        """The touchdown bearing's step control, then no step across the failure time or, with
        the digital controller, across a sample instant: there every recommended step is an
        aligned one (DigitalController.aligned_step), as an arbitrary one would leave a sliver
        before the next instant that no step can close."""
        t_start = mbs_.systemData.GetTime(start_of_step)
        step = t - t_start
        error, recommended = contact.post_newton(mbs_, t) if contact is not None else (0.0, -1.0)
        if controller is None:
            crossing = events.crossing(t_start, t)
            return combine_post_newton([(error, recommended)] + ([(10.0, crossing)] if crossing is not None else []))
        if error > 1.0:
            return [error, controller.aligned_step(t_start, min(recommended, 0.5 * step))]
        if controller.crossing(t_start, t) is not None:
            return [10.0, controller.aligned_step(t_start, 0.5 * step)]
        return [error, recommended]

    if digital:
        sensors["bearing_currents"] = add_user_sensor(mbs, "bearing_currents", [],
                                                      lambda *args: list(inputs.current), sensor_dir)
    if notch:
        def notch_estimate(mbs_, *args):
            """The notch's estimate w of each radial axis, then the sensed displacement of each."""
            estimate = controller.notch.estimate()[0] if controller is not None else inputs.notch[0]
            return list(estimate[:4]) + measured(connector_states(mbs_, connectors))[:4]

        sensors["bearing_notch"] = add_user_sensor(mbs, "bearing_notch", [], notch_estimate, sensor_dir)
    if touchdown is not None:
        def touchdown_force(mbs_, t, inputs_, factors, configuration):
            (ul, vl), (uu, vu), (ua, va) = connector_states(mbs_, connectors)
            return [math.hypot(*touchdown.radial_force(0, ul, vl)[:2]),
                    math.hypot(*touchdown.radial_force(1, uu, vu)[:2]), touchdown.axial_force(ua, va)[2]]

        sensors["touchdown_force"] = add_user_sensor(mbs, "touchdown_force", [], touchdown_force, sensor_dir)
    hooks = ((contact.pre_step,) if contact is not None else ()) + (pre_step,)
    solver = {"step_size": step}
    if touchdown is not None:
        solver.update(newton_relative_tolerance=params["clearance_newton_relative_tolerance"],
                      newton_absolute_tolerance=params["clearance_newton_absolute_tolerance"])
    control = [f"digital: {params['mag_sample_rate']:g} Hz, steps dividing the sample period"] if digital else []
    control += [f"touchdown bearing: {STEP_CONTROL}"] if touchdown is not None else []

    def summary(sensor_data):
        metrics = summarize(sensor_data, params)
        if controller is not None:
            metrics.update(controller.summary())
        if touchdown is not None:
            metrics.update({f"touchdown_{name}": value for name, value in touchdown.summary().items()})
        if meter is not None:
            metrics["touchdown_friction_work_j"] = meter.work
        if failing:
            metrics.update(events.summary(sensor_data))
        return metrics

    def problem():
        return (contact.problem() if contact is not None else None) or excursion.problem()

    arms = [position - bearing_center(params) for _, position, _, _ in _bearings(params)]

    def bearing_load(mbs_):     # magnetic and touchdown loads, as the connectors' laws give them
        states = connector_states(mbs_, connectors)
        if meter is None:
            return connector_load([(u, c.force(u, v)) for c, (u, v) in zip(connectors, states, strict=True)], arms)
        spins = angular_velocities(mbs_, connectors)
        return connector_load([(u, c.load(u, v, w)) for c, (u, v), w in zip(connectors, states, spins, strict=True)],
                              arms)

    return Attachment(sensors, summary, problem, solver, step_control="; ".join(control) or "fixed step",
                      keep=(*inputs.symbols(), *impact_velocities,
                            *(c.symbolic for c in connectors if c.symbolic is not None)),
                      pre_step=hooks, post_newton=(post_newton,), bearing_load=bearing_load,
                      ended=lambda: watch.found if watch is not None else None)


def digital_settings(params) -> amb.DigitalSettings:
    """The digital controller of the five axes (amb.AXES order) from the parameters; the current
    limit is mag_current_limit times each axis's bias current i0."""
    pairs = pair_laws(params)
    per_axis = ("radial",) * 4 + ("axial",)
    return amb.DigitalSettings(
        kp=tuple(params[f"mag_kp_{a}"] for a in per_axis), kd=tuple(params[f"mag_kd_{a}"] for a in per_axis),
        integral=tuple(params[f"mag_integral_{a}"] for a in per_axis),
        limit=tuple(params["mag_current_limit"] * pairs[a].i0 for a in per_axis),
        period=sample_period(params), delay=params["mag_delay_samples"],
        amplifier_rate=2.0 * math.pi * params["mag_amplifier_bandwidth_hz"],
        noise=params["mag_sensor_noise"], seed=params["mag_noise_seed"],
        notch=notch_settings(params) if notch_on(params) else None)


class _ContinuousNotch:
    """The continuous controllers' notch, advanced at every new step start over the accepted
    step with the sensed displacements and rates of its start held; its estimate goes to the
    force laws (LawInputs.set_notch). A redone step changes nothing."""

    def __init__(self, settings, inputs: LawInputs):
        self.filter, self.inputs = amb.SynchronousNotch(*settings), inputs
        self.start = self.held = None

    def start_step(self, t_start: float, displacements, rates) -> None:
        if t_start == self.start:
            return
        if self.start is not None:
            self.filter.advance(t_start - self.start, *self.held)
        self.start, self.held = t_start, (displacements, rates)
        self.inputs.set_notch(*self.filter.estimate())


class _Events:
    """The power failure: which loops fail and when (`failures_due`, once), no step across the
    failure time (`crossing`; with the digital controller, whose steps keep to the sample grid,
    the power goes at the first step that starts at or after it, which is the failure time
    itself when that is a multiple of the sample period), and what the drop does (`track`, at
    each step start: the first touchdown contact after the failure and, from then on, the whirl of
    the journal centres on the touchdown bearing: their orbit angle about the bearing axis,
    unwrapped, while they are out by more than half the touchdown gap)."""

    def __init__(self, params, failing):
        self.loops = [amb.LOOPS.index(loop) for loop in failing]
        self.time = params["amb_failure_time"]
        self.tolerance = 1e-3 * solver_step(params)     # reached within it (DigitalController.tolerance)
        self.done = not self.loops
        self.orbit_radius = 0.5 * params["mag_touchdown_gap"]
        self.touchdown_time = None
        self.angles = [None, None]           # last orbit angle per radial plane
        self.turned = [0.0, 0.0]             # unwrapped angle [rad] while orbiting
        self.orbiting = [0.0, 0.0]           # time spent orbiting [s]
        self.last = None

    def failures_due(self, t_start) -> list:
        if self.done or t_start < self.time - self.tolerance:
            return []
        self.done = True
        return self.loops

    def crossing(self, t_start, t_end):
        """The step length that ends at the failure time if [t_start, t_end] would cross it."""
        if self.done or t_start >= self.time - self.tolerance or t_end <= self.time + self.tolerance:
            return None
        return self.time - t_start

    def track(self, t_start, states, contact) -> None:
        if not self.loops or not self.done:
            return
        if self.touchdown_time is None and contact is not None and any(p > 0.0 for p, _ in contact.gaps):
            self.touchdown_time = t_start
        if self.touchdown_time is None:
            return                           # the drop is not a whirl
        for plane in (0, 1):
            u = states[plane][0]
            if math.hypot(u[0], u[1]) < self.orbit_radius:
                self.angles[plane] = None
                continue
            angle = math.atan2(u[1], u[0])
            if self.angles[plane] is not None:
                self.turned[plane] += math.remainder(angle - self.angles[plane], 2.0 * math.pi)
                self.orbiting[plane] += t_start - self.last
            self.angles[plane] = angle
        self.last = t_start

    def summary(self, sensor_data) -> dict:
        """The failure's metrics; the camera's error before and after it and the rotor's spin
        where the satellite's sensors are in `sensor_data`."""
        orbiting = sum(self.orbiting)
        rate = sum(self.turned) / orbiting / (2.0 * math.pi) if orbiting > 0.0 else 0.0
        metrics = {"amb_failure_time_s": self.time, "amb_failure_loops": [amb.LOOPS[i] for i in self.loops],
                   "touchdown_time_s": self.touchdown_time,
                   "drop_duration_s": None if self.touchdown_time is None else self.touchdown_time - self.time,
                   "whirl_rate_hz": rate, "whirl_orbit_time_s": orbiting}
        if "camera_attitude_error" not in sensor_data:
            return metrics
        error = sensor_data["camera_attitude_error"]
        before, after = error[:, 0] < self.time, error[:, 0] >= self.time
        spin = _relative_spin(sensor_data, after)
        if orbiting == 0.0:
            direction = "none (no orbit on the touchdown bearing)"
        elif abs(spin) < 1e-3:
            direction = "none (the rotor does not spin)"
        else:
            direction = "forward" if rate * spin > 0.0 else "backward"
        return {**metrics,
                "camera_attitude_error_max_before_failure_deg": float(error[before, 3].max()) if before.any() else None,
                "camera_attitude_error_max_after_failure_deg": float(error[after, 3].max()) if after.any() else None,
                "rotor_spin_rad_s": spin, "whirl_direction": direction,
                # whirl over spin: +1 synchronous (the unbalance's), -R_J / gap rolling backward (dry whip)
                "whirl_ratio": 2.0 * math.pi * rate / spin if abs(spin) >= 1e-3 else None}


def _relative_spin(sensor_data, rows) -> float:
    """Mean spin of the camera relative to the bus about the bearing axis (the bus's z) over
    `rows` [rad/s]."""
    if not rows.any():
        return 0.0
    rotation = sensor_data["bus_rotation_matrix"][rows, 1:10].reshape(-1, 3, 3)
    relative = sensor_data["camera_angular_velocity"][rows, 1:4] - sensor_data["bus_angular_velocity"][rows, 1:4]
    return float(np.mean(np.einsum("ti,ti->t", relative, rotation[:, :, 2])))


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
                      "touch the protection bearing (mag_touchdown = on adds it)", stacklevel=2)
    return {"bearing_excursion_max_m": largest,
            **{f"bearing_excursion_{name}_m": value for name, value in excursions.items()},
            "bearing_excursion_exceeds_air_gap": largest > params["mag_air_gap"]}


def resolution_problems(params) -> list[str]:
    """Magnetic bearings whose fastest motion step_size cannot resolve, one line per cause:
    fewer than min_steps_per_bearing_period steps per period 2π/|s| of the bearing's fastest
    pole s. The step then cannot follow the bearing at all: generalized-alpha filters the mode
    out (the jitter it should show is lost, and momentum drifts: 1e-5 instead of 1e-7 at
    mag_kp_radial = 1e7), or Newton fails as the step collapses (mag_kp_radial = 1e9; 1e30 in
    the sinusoidal case after 30 s for 4 ms simulated), or the rotor leaves the bearing at once
    (mag_kd_radial = 1e5). Empty if every bearing is resolved.

    The poles are estimated for each kind of bearing (the two radial ones, the axial one)
    alone, with the camera and the bus as rigid bodies at their initial positions: the natural
    frequency |s| = sqrt(|k| λ) and, for the fast pole of an overdamped mode, the damping rate
    |s| <= d λ, with k and d the closed-loop stiffness and damping (AxisLaw) and λ the largest
    eigenvalue of the bodies' mobility at the bearing's springs (the inverse effective mass).
    For a camera held by a fixed bus on the two radial bearings, λ = 2 / m_camera would be the
    simplest reading (the camera's mass shared by the two); λ adds the camera's tilt on the
    bearings and the bus's recoil (55 Hz radial at the paper's gains instead of 48 Hz, 31 Hz
    axial). The panel's mass is left out, and a maneuver holds the bus: both would lower the
    poles, so this is an upper bound, i.e. the refusal is on the safe side."""
    def largest_mobility(springs) -> float:
        """Largest eigenvalue [1/kg] of W = sum over camera and bus of J M^-1 J^T, J's row for
        a spring at body-frame point p along unit n being (n, r x n), r = p - the body's
        centroid (principal inertias in body axes): the nonzero squared natural frequencies
        of springs k on the two bodies are the eigenvalues of sqrt(k) W sqrt(k)."""
        mobility = np.zeros((len(springs), len(springs)))
        for mass, inertia, centroid in ((params["camera_mass"], params["camera_inertia"], params["camera_centroid"]),
                                        (params["bus_mass"], params["bus_inertia"], params["bus_centroid"])):
            rows = np.array([np.concatenate([n, np.cross(np.asarray(p) - centroid, n)]) for p, n in springs])
            mobility += rows @ np.diag([1.0 / mass] * 3 + [1.0 / i for i in inertia]) @ rows.T
        return float(np.linalg.eigvalsh(mobility)[-1])

    step, steps = params["step_size"], params["min_steps_per_bearing_period"]
    fastest = 2.0 * math.pi / (steps * step)           # [rad/s] the fastest |s| resolved
    lower, upper = radial_bearing_positions(params)
    x, y, z = np.eye(3)
    problems = []
    for axis, law, springs in (("radial", radial_law(params), ((lower, x), (lower, y), (upper, x), (upper, y))),
                               ("axial", axial_law(params), ((bearing_center(params), z),))):
        mobility = largest_mobility(springs)
        frequency, rate = math.sqrt(abs(law.stiffness) * mobility), law.damping * mobility
        resolves = (f"step_size = {step:g} s resolves up to {fastest / (2.0 * math.pi):.4g} Hz, "
                    f"a rate of {fastest:.4g} 1/s (min_steps_per_bearing_period = {steps:g}); "
                    "lower the gain or the step")
        if frequency > fastest:
            problems.append(f"mag_kp_{axis} = {law.kp:g} A/m gives the magnetic {axis} bearing (closed-loop "
                            f"stiffness {law.stiffness:.4g} N/m) a frequency of {frequency / (2.0 * math.pi):.4g} "
                            f"Hz; {resolves}")
        if rate > fastest:
            problems.append(f"mag_kd_{axis} = {law.kd:g} A s/m gives the magnetic {axis} bearing (closed-loop "
                            f"damping {law.damping:.4g} N s/m) a damping rate of {rate:.4g} 1/s; {resolves}")
    return problems


CONNECTION = Connection(name="magnetic", summary="active magnetic bearings: one axial, two radial, PD current "
                        "control", attach=attach, force_laws=("symbolic", "python", "builtin"),
                        parameter_problems=parameter_problems, stability_problems=stability_problems,
                        style={"color": "tab:blue", "lw": 0.8})
