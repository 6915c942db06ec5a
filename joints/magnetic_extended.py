"""The magnetic bearing beyond the paper's (joints.magnetic_law.extended): whatever of the
digital controller, pair law, unbalance rejection, touchdown bearing and power failure the
parameters ask for, as Exudyn items and step hooks. The touchdown bearing is the clearance
bearing's journal with its own gap (joints.journal.ClearanceBearing, with its contact law,
friction and step control, joints.contact_steps); after a power failure a dry whip on it ends the
run as the clearance bearing's does (joints.journal.WhirlWatch)."""
from __future__ import annotations

import functools
import math

from joints import amb, controller_stages
from models.attachment import Attachment
from joints.bearing import (BearingConnector, FrictionalConnector, FrictionMeter, ReactionMoment, angular_velocities,
                            SymbolicLoad, connector_states, reaction_of)
from joints.contact_steps import STEP_CONTROL, ContactSteps, impact_velocity_variables
from joints.journal import ClearanceBearing, WhirlWatch
from joints.loads import connector_load
from joints.magnetic_law import (AxisLaw, ExcursionCheck, bearings, digital_settings, failing_loops, integral_on,
                                 newton_tolerances, notch_on, notch_settings, pair_laws, solver_step, stages_on,
                                 summarize, touchdown_on)
from joints.power_failure import PowerFailure
from models.geometry import bearing_center
from models.hooks import combine_post_newton


class LawInputs:
    """What the force laws read besides the rotor's state, set by the step hooks once per step:
    the held current of each axis (digital controller; amb.AXES order) and the power of each
    loop (1, or 0 once it failed; amb.LOOPS order). Floats for the Python laws and, where the
    law is symbolic, named exudyn.symbolic values with the same values."""

    def __init__(self, digital: bool, failing: bool, symbolic: bool, notch: bool = False, cross: bool = False,
                 stages: bool = False):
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
        # the continuous controllers' cross-feedback current, held over a step (digital: in `current`)
        self.cross = [0.0] * len(amb.AXES) if cross else None
        self.cross_symbols = (tuple(real(f"mag_cross_{axis}", 0.0) for axis in amb.AXES)
                              if cross and symbolic else None)
        # the continuous controller's stages: the current u = g_e e + g_v v + h of each axis over a step
        # (controller_stages.ContinuousStages.coefficients), e, v the sensed displacement and rate (less the
        # notch's)
        self.stage = tuple([0.0] * len(amb.AXES) for _ in range(3)) if stages else None
        self.stage_symbols = (tuple(tuple(real(f"mag_stage_{kind}_{axis}", 0.0) for axis in amb.AXES)
                                    for kind in ("gain", "rate_gain", "offset")) if stages and symbolic else None)

    def set_stage(self, coefficients) -> None:
        for values, new, symbols in zip(self.stage, coefficients, self.stage_symbols or (None,) * 3, strict=True):
            values[:] = new
            if symbols is not None:
                for variable, value in zip(symbols, new, strict=True):
                    variable.SetValue(value)

    def set_cross(self, values) -> None:
        self.cross[:] = values
        if self.cross_symbols is not None:
            for variable, value in zip(self.cross_symbols, values, strict=True):
                variable.SetValue(value)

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
        return (*(self.current_symbols or ()), *(self.power_symbols or ()), *(self.cross_symbols or ()),
                *(symbol for kind in (self.notch_symbols or ()) for symbol in kind),
                *(symbol for kind in (self.stage_symbols or ()) for symbol in kind))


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
        currents, power, notch, cross, stage = (
            (inputs.current, inputs.power, inputs.notch, inputs.cross, inputs.stage) if sym is None else
            (inputs.current_symbols, inputs.power_symbols, inputs.notch_symbols, inputs.cross_symbols,
             inputs.stage_symbols))
        f = [0.0, 0.0, 0.0]
        for component, axis in self.components:
            x = u[component]
            if currents is not None:
                current = currents[axis]
            elif stage is not None:      # the continuous controller with its stages' states
                e, rate = (x, v[component]) if notch is None else (x - notch[0][axis], v[component] - notch[1][axis])
                current = stage[0][axis] * e + stage[1][axis] * rate + stage[2][axis]
            elif notch is not None:      # the PD does not see the synchronous estimate
                current = self.law.current(x - notch[0][axis], v[component] - notch[1][axis])
            else:
                current = self.law.current(x, v[component])
            if cross is not None and currents is None:
                current = current + cross[axis]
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
        if self.contact_expression is None:
            return tuple(f)
        return self._with_contact(exu.symbolic, u, f, self.contact_expression(u, v))

    def load(self, u, v, w):
        f = self._magnetic(u, v)
        return tuple(a + b for a, b in zip((*f, 0.0, 0.0, 0.0), self.contact_load(u, v, w), strict=True))

    def load_expression(self, u, v, w):
        import exudyn as exu

        f = self._magnetic(u, v, exu.symbolic)
        return self._with_contact(exu.symbolic, u, f, self.contact_load_expression(u, v, w))

    @staticmethod
    def _with_contact(sym, u, f, contact):
        """The magnetic force `f` (three symbolic values) plus the touchdown bearing's SymbolicLoad."""
        return SymbolicLoad(sym.Vector([*f, 0.0, 0.0, 0.0]) + contact.load,
                            sym.Vector(list(reaction_of(u, f))) + contact.reaction)


def attach_extended(mbs, bodies, params, sensor_dir=None) -> Attachment:
    """The bearing with whatever of the digital controller, pair law, touchdown bearing and
    power failure `params` asks for. Hooks, in order: the touchdown bearing's (impact memory,
    contact step control; joints.contact_steps.ContactSteps), then the bearing's own: the power cut,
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
    cross_gain = params["mag_cross_feedback_gain"]
    staged = (stages_on(params) or integral_on(params)) and not digital
    inputs = LawInputs(digital, bool(failing), symbolic, notch and not digital, cross_gain != 0.0 and not digital,
                       staged)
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
    for index, (name, position, radial, axial) in enumerate(bearings(params)):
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
    stages = None
    if staged:
        settings = digital_settings(params)
        stages = controller_stages.ContinuousStages(settings.kp, settings.kd, settings.derivative_stages(),
                                                   settings.lead_stages(), settings.integral)
    excursion = ExcursionCheck(params)
    events = PowerFailure(params, failing)
    for loop in events.failures_due(0.0):      # failed from the start: already in the initial state
        inputs.cut_power(loop)
    start_of_step = exu.ConfigurationType.StartOfStep
    sensed_once = controller is None and (cross_gain != 0.0 or continuous_notch is not None or stages is not None)

    def measured(states):
        (ul, _), (uu, _), (ua, _) = states
        return [ul[0], ul[1], uu[0], uu[1], ua[2]]

    def pre_step(mbs_, t):
        t_start = mbs_.systemData.GetTime(start_of_step)
        states = contact.states if contact is not None else connector_states(mbs_, connectors)
        for loop in events.failures_due(t_start):
            inputs.cut_power(loop)
        if sensed_once:      # the continuous controller's sensed displacements and rates, once for all its parts
            errors, rates = measured(states), measured([(v, None) for _, v in states])   # rates: the same components
        if cross_gain != 0.0:     # scheduled with the spin relative to the bus at the step's start
            spin = angular_velocities(mbs_, connectors[:1])[0][2]
            if controller is not None:
                controller.spin = spin
            else:
                inputs.set_cross(amb.cross_currents(cross_gain * spin, rates))
        if controller is not None:
            inputs.set_currents(controller.start_step(t_start, t, lambda: measured(states)))
        if continuous_notch is not None:
            continuous_notch.start_step(t_start, errors, rates)
        if stages is not None:
            if inputs.notch is not None:
                errors = [e - w for e, w in zip(errors, inputs.notch[0], strict=True)]
                rates = [r - w for r, w in zip(rates, inputs.notch[1], strict=True)]
            stages.start_step(t_start, errors, rates)
            inputs.set_stage(stages.coefficients(t - t_start))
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
    solver = {"step_size": step, **newton_tolerances(params)}
    if touchdown is not None:
        solver.update(newton_relative_tolerance=params["clearance_newton_relative_tolerance"],
                      newton_absolute_tolerance=max(params["clearance_newton_absolute_tolerance"],
                                                    solver.get("newton_absolute_tolerance", 0.0)))
    control = [f"digital: {params['mag_sample_rate']:g} Hz, steps dividing the sample period"] if digital else []
    control += [f"touchdown bearing: {STEP_CONTROL}"] if touchdown is not None else []

    def summary(sensor_data):
        metrics = summarize(sensor_data, params)
        if controller is not None:
            metrics.update(controller.summary())
            metrics.update(amb.current_spread(sensor_data["bearing_currents"], params["mag_ki_radial"]))
        if touchdown is not None:
            metrics.update({f"touchdown_{name}": value for name, value in touchdown.summary().items()})
        if meter is not None:
            metrics["touchdown_friction_work_j"] = meter.work
        if failing:
            metrics.update(events.summary(sensor_data))
        return metrics

    def problem():
        return (contact.problem() if contact is not None else None) or excursion.problem()

    arms = [position - bearing_center(params) for _, position, _, _ in bearings(params)]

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
