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
"""
from __future__ import annotations

import numpy as np


def reaction_of(u, f) -> tuple:
    """-u x f: the moment on the housing of the rotor force f acting at offset u (plain floats
    or exudyn.symbolic values)."""
    fx, fy, fz = f
    return (u[2] * fy - u[1] * fz, u[0] * fz - u[2] * fx, u[1] * fx - u[0] * fy)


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
    """`force` recorded as the connector's symbolic spring function: it is called once, here,
    on symbolic arguments, so it must build its branches with IfThenElse / max, not `if`.
    Returns the function and (u, v, m): its displacement and velocity variables and the
    reaction moment -u x f on them."""
    from exudyn.advancedUtilities import CreateSymbolicUserFunction

    recorded = []

    # the recorder requires exactly these argument names and their number
    def spring(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity, stiffness,
               damping, rotJ0, rotJ1, offset):
        f = force(displacement, velocity)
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
    """The symbolic load function -sum u x f over the connectors' `recorded` (u, v, -u x f)."""
    from exudyn.advancedUtilities import CreateSymbolicUserFunction

    # the recorder requires exactly these argument names and their number
    def reaction_moment(mbs, t, loadVector):
        moment = [0.0, 0.0, 0.0]
        for _, _, reaction in recorded:
            moment = [m + r for m, r in zip(moment, reaction, strict=True)]
        return moment

    return CreateSymbolicUserFunction(mbs, reaction_moment, "loadVectorUserFunction", itemTypeName="LoadTorqueVector")
