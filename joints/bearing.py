"""Exudyn adapter shared by the force-law bearings (magnetic, clearance).

Each bearing is one rigid-body spring-damper connector between the bus (housing, marker 0) and
the camera (rotor, marker 1) that evaluates a pure force law of the rotor's displacement and
velocity in the housing frame, in one of three ways (parameter force_law):
    python    a Python user function calling the law: the readable reference, and the slowest,
              since the interpreter runs in every residual evaluation (about five per step);
    symbolic  the same law recorded once as an exudyn.symbolic expression tree, run in C++;
    builtin   Exudyn's own linear spring-damper, for a law that is linear (the speed reference).
The non-intrinsic formulation is used: the intrinsic one scales offsets by (φ/2)/sin(φ/2) under
relative spin φ (docs/model.md).

The connector applies the rotor force f at the rotor marker and its reaction -f at the housing
marker, u = (rotor - housing point) apart. A bearing's reaction on the housing acts through the
rotor's point (magnetic flux, or contact normal, passes through the journal centre), so the bus
also carries the moment -u x f (ReactionMoment). Without it the pair creates angular momentum of
order u x f (1e-5 of the free case's, docs/model.md). No placement of the connector avoids it:
its torque acts on both bodies, equal and opposite, so the pair of forces is collinear only
where f is parallel to u.

A bearing with friction (FrictionalConnector) also takes the journal's relative angular
velocity and applies a torque; FrictionMeter integrates the friction's work over the steps.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np


def reaction_of(u, f) -> tuple:
    """-u x f: the moment on the housing of the rotor force f acting at offset u (plain floats
    or exudyn.symbolic values)."""
    fx, fy, fz = f
    return (u[2] * fy - u[1] * fz, u[0] * fz - u[2] * fx, u[1] * fx - u[0] * fy)


class SymbolicLoad(NamedTuple):
    """A symbolic law's load on the journal (six values: force, then moment about the journal
    centre) and the reaction moment -u x f its force adds on the housing, each an
    exudyn.symbolic.Vector expression written with its shared factors outside (a tree evaluates
    a subexpression at every reference, joints/contact.py)."""
    load: object
    reaction: object


class BearingConnector:
    """A connector at body-frame `position` applying force(u, v) -> (fx, fy, fz), the force on
    the rotor in the housing frame, evaluated as params["force_law"] says: `force` in Python;
    `symbolic_force`, the same law on exudyn.symbolic values (default `force`, for a law of
    plain arithmetic), recorded once; or for 'builtin' the law's `linear` = (stiffness, damping)
    per housing axis [N/m, N s/m]. `index` is the Exudyn object, `offset_sensor` stores the
    rotor's displacement relative to the housing (m, housing frame), and `reaction` is -u x f
    of the latest Python evaluation, for the bus moment (ReactionMoment). For a symbolic law,
    `recorded` = (u, v, m): the recorded function's argument variables, which hold the
    arguments of its latest evaluation, and the expressions of -u x f on them."""

    def __init__(self, mbs, bodies, params, position, force, symbolic_force=None, linear=None):
        import exudyn as exu
        import exudyn.itemInterface as items

        self.force = force
        self.force_law = params["force_law"]
        self.reaction = (0.0, 0.0, 0.0)
        self.arguments = None     # (u, v) of the Python law's latest evaluation
        self.symbolic = None      # the recorded function: the connector uses it without owning it
        self.recorded = None
        position = np.asarray(position, dtype=float)
        options = {}
        if self.force_law == "python":
            options["springForceTorqueUserFunction"] = self._spring_force
        elif self.force_law == "builtin":
            if linear is None:
                raise ValueError("force_law = builtin needs a linear law (stiffness, damping)")
            stiffness, damping = linear
            options.update(stiffness=np.diag([*stiffness, 0.0, 0.0, 0.0]),
                           damping=np.diag([*damping, 0.0, 0.0, 0.0]))
        self.index = mbs.CreateRigidBodySpringDamper(
            itemNumbers=[bodies.bus, bodies.camera],
            localPosition0=list(position - bodies.bus_origin),
            localPosition1=list(position - np.asarray(params["camera_centroid"])),
            useGlobalFrame=False, useIntrinsicFormulation=False, show=False, **options)
        if self.force_law == "symbolic":
            self.symbolic, self.recorded = _record_symbolic(mbs, self.index, symbolic_force or force)
            mbs.SetObjectParameter(self.index, "springForceTorqueUserFunction", self.symbolic)
        self.offset_sensor = mbs.AddSensor(items.SensorObject(
            objectNumber=self.index, storeInternal=True, writeToFile=False,
            outputVariableType=exu.OutputVariableType.DisplacementLocal))

    def _spring_force(self, mbs, t, item, u, rotation, v, angular_velocity, stiffness, damping,
                      rot0, rot1, offset):
        f = self.force(u, v)
        self.arguments = (u, v)
        self.reaction = reaction_of(u, f)
        return [-f[0], -f[1], -f[2], 0.0, 0.0, 0.0]  # the connector expects the restoring force


def _record_symbolic(mbs, connector, force):
    """`force` (u, v -> three values, or a SymbolicLoad) recorded as the connector's symbolic
    spring function: it is called once, here, on symbolic arguments, so it must build its
    branches with IfThenElse / max, not `if`. Returns the function and (u, v, m): its
    displacement and velocity variables and the reaction moment -u x f on them."""
    from exudyn.advancedUtilities import CreateSymbolicUserFunction

    recorded = []

    # the recorder requires exactly these argument names and their number
    def spring(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity, stiffness,
               damping, rotJ0, rotJ1, offset):
        f = force(displacement, velocity)
        if isinstance(f, SymbolicLoad):
            recorded.append((displacement, velocity, f.reaction))
            return -f.load
        recorded.append((displacement, velocity, reaction_of(displacement, f)))
        return [-f[0], -f[1], -f[2], 0.0, 0.0, 0.0]

    function = CreateSymbolicUserFunction(mbs, spring, "springForceTorqueUserFunction", connector)
    return function, recorded[0]


def connector_states(mbs, connectors) -> list:
    """(u, v) of each connector, housing frame, as lists of floats (arithmetic on numpy
    scalars would cost the step hooks several times more). Connectors report the current
    configuration only; before a step's Newton iteration it is still the last accepted step's."""
    import exudyn as exu

    displacement, velocity = exu.OutputVariableType.DisplacementLocal, exu.OutputVariableType.VelocityLocal
    return [(mbs.GetObjectOutput(c.index, displacement).tolist(), mbs.GetObjectOutput(c.index, velocity).tolist())
            for c in connectors]


def evaluated_states(mbs, connectors) -> list:
    """(u, v) of each connector at its latest evaluation, as lists of floats: what a symbolic
    law's argument variables or a Python law's last arguments hold, for a third of the cost of
    connector_states (a built-in connector is queried). Right after a Newton solve it is the
    converged state, which the solver evaluates last (tests/test_force_laws.py checks it
    against connector_states)."""
    states = []
    for c in connectors:
        if c.recorded is not None:
            states.append((c.recorded[0].Evaluate().tolist(), c.recorded[1].Evaluate().tolist()))
        elif c.arguments is not None:
            states.append(c.arguments)
        else:
            states.extend(connector_states(mbs, [c]))
    return states


class ReactionMoment:
    """One body-fixed torque on the bus: the sum of the connectors' reaction moments -u x f,
    each of the connector's latest evaluation, which within a converged Newton iteration is
    that of the final state (Exudyn evaluates the connectors before the loads).

    Python connectors: the sum of what each evaluation cached (`reaction`). Symbolic
    connectors: a symbolic load function, run in C++ like them, on their recorded argument
    variables and moment expressions (`recorded`); it gives the Python law's numbers. Built-in
    connectors run no function whose arguments could be read, so for them `held` is true: the
    moment of the state at the start of each step is computed with the Python law and held
    through the step (`start_step`, called by a pre-step hook). Its impulse lags by one step,
    an error that telescopes instead of accumulating (docs/speed.md)."""

    def __init__(self, mbs, bus_node, connectors):
        import exudyn.itemInterface as items

        self.mbs, self.connectors = mbs, connectors
        self.held = any(c.force_law == "builtin" for c in connectors)
        self.moment = [0.0, 0.0, 0.0]      # the held moment
        marker = mbs.AddMarker(items.MarkerNodeRigid(nodeNumber=bus_node))
        if self.held:
            self.load = mbs.AddLoad(items.LoadTorqueVector(markerNumber=marker, bodyFixed=True,
                                                           loadVector=[0.0, 0.0, 0.0]))
            return
        if all(c.recorded is not None for c in connectors):
            moment = _record_reaction(mbs, [c.recorded for c in connectors])
            # the load uses it without owning it: kept with the system, which outlives the load
            mbs.sys.setdefault("symbolic_functions", []).append(moment)
            self.load = mbs.AddLoad(items.LoadTorqueVector(markerNumber=marker, bodyFixed=True,
                                                           loadVectorUserFunction=moment))
            return

        def reaction_moment(mbs_, t, load):
            return [sum(c.reaction[0] for c in connectors), sum(c.reaction[1] for c in connectors),
                    sum(c.reaction[2] for c in connectors)]

        self.load = mbs.AddLoad(items.LoadTorqueVector(markerNumber=marker, bodyFixed=True,
                                                       loadVectorUserFunction=reaction_moment))

    def start_step(self, states) -> None:
        """With `held`, hold the moment of `states` ((u, v) per connector, start of the step)."""
        if not self.held:
            return
        moment = [0.0, 0.0, 0.0]
        for c, (u, v) in zip(self.connectors, states, strict=True):
            moment = [m + r for m, r in zip(moment, reaction_of(u, c.force(u, v)), strict=True)]
        if moment != self.moment:
            self.mbs.SetLoadParameter(self.load, "loadVector", moment)
            self.moment = moment


def _record_reaction(mbs, recorded):
    """The symbolic load function -sum u x f over the connectors' `recorded` (u, v, -u x f),
    -u x f as three expressions or as one exudyn.symbolic.Vector expression (a SymbolicLoad's)."""
    import exudyn as exu
    from exudyn.advancedUtilities import CreateSymbolicUserFunction

    vector = exu.symbolic.Vector
    reactions = [r if isinstance(r, vector) else vector(list(r)) for _, _, r in recorded]

    # the recorder requires exactly these argument names and their number
    def reaction_moment(mbs, t, loadVector):
        return sum(reactions[1:], reactions[0])

    return CreateSymbolicUserFunction(mbs, reaction_moment, "loadVectorUserFunction", itemTypeName="LoadTorqueVector")


def angular_velocities(mbs, connectors) -> list:
    """The journal's angular velocity relative to the housing at each connector (housing
    frame, lists of floats)."""
    import exudyn as exu

    variable = exu.OutputVariableType.AngularVelocityLocal
    return [mbs.GetObjectOutput(c.index, variable).tolist() for c in connectors]


class FrictionalConnector(BearingConnector):
    """A BearingConnector whose law also takes the journal's relative angular velocity w and
    gives a torque: `load(u, v, w)` -> (fx, fy, fz, mx, my, mz) on the journal (housing frame),
    `expression` the same law on exudyn.symbolic values with its reaction moment (load,
    -u x f; joints.journal.ClearanceBearing.load_expressions), recorded once; `normal(u, v)`, its
    normal force alone (the frictionless law, for the friction power). The connector applies
    the moment as a pair (on the journal and, reversed, on the bus); the force as a
    BearingConnector does, the bus also carrying the reaction -u x f (joints.bearing.ReactionMoment
    reads each evaluation: the Python law's `reaction` and `arguments`, the symbolic one's
    `recorded` variables and moment expressions). `spin` is w as the bearing last queried it (at
    a step start, FrictionMeter), and `force(u, v)` the law's force there."""

    def __init__(self, mbs, bodies, params, position, load, normal, expression=None):
        self.load, self.normal, self.spin = load, normal, [0.0, 0.0, 0.0]
        # built as a Python connector (its user function is this class's _spring_force), then,
        # for the symbolic law, given the recorded function instead
        super().__init__(mbs, bodies, {**params, "force_law": "python"}, position, self.held_force)
        self.force_law = params["force_law"]
        if self.force_law == "symbolic":
            self.symbolic, self.recorded = _record_load(mbs, self.index, expression)
            mbs.SetObjectParameter(self.index, "springForceTorqueUserFunction", self.symbolic)

    def held_force(self, u, v):
        return self.load(u, v, self.spin)[:3]

    def _spring_force(self, mbs, t, item, u, rotation, v, angular_velocity, stiffness, damping,
                      rot0, rot1, offset):
        load = self.load(u, v, angular_velocity)
        self.arguments = (u, v)
        self.reaction = reaction_of(u, load[:3])
        return [-x for x in load]   # the connector expects the restoring force and torque


def _record_load(mbs, connector, load):
    """`load` (u, v, w -> SymbolicLoad) recorded as the connector's symbolic spring function.
    Returns the function and (u, v, m): its displacement and velocity variables and the
    reaction moment's expression on them (for joints.bearing.ReactionMoment)."""
    from exudyn.advancedUtilities import CreateSymbolicUserFunction

    recorded = []

    # the recorder requires exactly these argument names and their number
    def spring(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity, stiffness,
               damping, rotJ0, rotJ1, offset):
        values, reaction = load(displacement, velocity, angularVelocity)
        recorded.append((displacement, velocity, reaction))
        return -values

    function = CreateSymbolicUserFunction(mbs, spring, "springForceTorqueUserFunction", connector)
    return function, recorded[0]


class FrictionMeter:
    """Energy dissipated by friction [J] over the accepted steps: at each step start the
    friction power of the state there, trapezoidal in time. The power of a connector's load
    on the journal's relative motion is f · v + m · w (f at the journal centre, m about it:
    F · v_c at the contact point); less that of its normal force alone, f_n · v, it is the
    friction's, F_t · s. The spins it queries stay in the connectors (FrictionalConnector.spin,
    for the whirl watch)."""

    def __init__(self, connectors):
        self.connectors = connectors
        self.work = 0.0
        self.last = None            # (time, power) at the start of the last step

    def start_step(self, mbs, t0, states, touching) -> None:
        """At the start of the step from t0 (once: a redone step starts from the same state),
        with the connectors' (u, v) `states` and whether each is `touching` (only those can rub,
        and only their spins are queried)."""
        rubbing = [c for c, touches in zip(self.connectors, touching, strict=True) if touches]
        for connector, spin in zip(rubbing, angular_velocities(mbs, rubbing), strict=True):
            connector.spin = spin
        power = 0.0
        for connector, (u, v), rubbing in zip(self.connectors, states, touching, strict=True):
            if rubbing:
                w = connector.spin
                load, normal = connector.load(u, v, w), connector.normal(u, v)
                power += ((load[0] - normal[0]) * v[0] + (load[1] - normal[1]) * v[1] + (load[2] - normal[2]) * v[2]
                          + load[3] * w[0] + load[4] * w[1] + load[5] * w[2])
        if self.last is not None:
            self.work -= 0.5 * (power + self.last[1]) * (t0 - self.last[0])
        self.last = (t0, power)
