"""Mechanical bearing with radial and axial clearance (the paper's connection (b)).

The journal (on the camera) moves freely inside the bearing (on the bus) until it touches:
radially at two support planes `bearing_span` apart (so a tilted journal gets contact torques,
docs/interpretations.md, 3), axially between two thrust faces. Each contact uses the Lankarani-Nikravesh
law (Sec. 2.2, docs/model.md)

    F_n = K δ^n (1 + 3(1 - e²)/4 · δ̇/δ̇⁻),   K = 4 / (3π(σ_i + σ_j)) · sqrt(R_i R_j / (R_i - R_j))

with δ̇⁻ the normal velocity at contact onset, held for that contact (ImpactMemory). The law is
written twice from the same ContactLaw: in plain Python (the readable reference, force_law =
python) and as exudyn.symbolic expressions (force_law = symbolic), where the branches become
IfThenElse / max and δ̇⁻ is a named variable set once per step. It is not linear, so it has no
built-in Exudyn connector (force_law = builtin is refused: parameter_problems).

Friction (bearing_friction = on, friction_coefficient > 0): Ambrósio's modified Coulomb law (Ambrósio 2003; used in
clearance joints by Flores et al. 2008) at each contact, F_t = -μ c_d(|s|) F_n s/|s| with s the
slip velocity of the journal's surface over the bearing's, c_d rising linearly from 0 at
friction_velocity_low to 1 at friction_velocity_high. Radial contacts: at the journal's surface
point R_J n, a force and its moment about the journal centre; thrust faces: the spin's slip
R_J ω_z gives a torque about the axis (the faces' lateral sliding is left out, docs/scan.md).
Without it none of it is built, and the bearing is exactly the frictionless one.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

from joints.attachment import Attachment
from joints.connection import Connection
from joints.bearing import BearingConnector, ReactionMoment, connector_states, evaluated_states, reaction_of
from joints.loads import connector_load
from models.geometry import bearing_center, radial_bearing_positions
from models.parameters import ParameterError

# contacts, in this order: the two radial support planes, then the upper and lower thrust face
CONTACTS = ("radial_lower", "radial_upper", "axial_upper", "axial_lower")
# the force_law values this connection runs with: the contact law is not linear, so no builtin
FORCE_LAWS = ("symbolic", "python")


def material_compliance(youngs_modulus: float, poisson_ratio: float) -> float:
    """σ = (1 - ν²) / (π E), Eq. (3) [1/Pa]."""
    return (1.0 - poisson_ratio**2) / (math.pi * youngs_modulus)


def hertz_stiffness(bearing_radius, journal_radius, sigma_bearing, sigma_journal) -> float:
    """K of Eq. (2) for a journal inside a bearing (internal contact, R_i > R_j) [N/m^1.5]."""
    if bearing_radius <= journal_radius:
        raise ValueError("the bearing radius must exceed the journal radius")
    relative_radius = bearing_radius * journal_radius / (bearing_radius - journal_radius)
    return 4.0 / (3.0 * math.pi * (sigma_bearing + sigma_journal)) * math.sqrt(relative_radius)


def ln_force(penetration, rate, impact_velocity, stiffness, restitution, exponent=1.5) -> float:
    """Lankarani-Nikravesh normal force [N]; `rate` = dδ/dt (> 0 while compressing),
    `impact_velocity` = δ̇⁻ > 0. Zero without penetration, and never pulling: the hysteresis
    term can exceed the elastic one while the bodies separate fast."""
    if penetration <= 0.0:
        return 0.0
    hysteresis = 1.0 + 0.75 * (1.0 - restitution**2) * rate / impact_velocity
    return max(stiffness * penetration**exponent * hysteresis, 0.0)


def ln_force_expression(sym, penetration, rate, impact_velocity, stiffness, restitution, exponent=1.5):
    """ln_force on exudyn.symbolic values (`sym` = exudyn.symbolic), for a symbolic user
    function: it is recorded once, so its branches are IfThenElse and max (a Python `if`
    would record one branch only)."""
    hysteresis = 1.0 + 0.75 * (1.0 - restitution**2) * rate / impact_velocity
    return sym.IfThenElse(penetration > 0.0, sym.max(stiffness * penetration**exponent * hysteresis, 0.0),
                          sym.Real(0.0))


def hertz_impact(mass, stiffness, velocity, exponent=1.5):
    """Elastic (Hertz) impact of `mass` at normal `velocity` on a contact F = K δ^n:
    (peak penetration [m], contact duration [s]). Energy: m v²/2 = K δ^(n+1)/(n+1); duration
    2 (δ_max/v) ∫0^1 (1 - x^(n+1))^(-1/2) dx = 2.9432 δ_max/v for n = 1.5."""
    power = exponent + 1.0
    peak = (power * mass * velocity**2 / (2.0 * stiffness)) ** (1.0 / power)
    integral = math.gamma(1.0 / power) * math.gamma(0.5) / (power * math.gamma(1.0 / power + 0.5))
    return peak, 2.0 * integral * peak / velocity


def contact_period(mass, stiffness, penetration, exponent=1.5):
    """Period [s] of small vibrations of `mass` about a contact pressed to `penetration`
    (tangent stiffness n K δ^(n-1))."""
    return 2.0 * math.pi * math.sqrt(mass / (exponent * stiffness * penetration ** (exponent - 1.0)))


def radial_gap(u, v, clearance):
    """Journal centre offset u, velocity v (housing frame) -> (penetration, normal x, normal y,
    penetration rate); the normal points from the bearing centre to the journal centre."""
    eccentricity = math.hypot(u[0], u[1])
    nx, ny = (u[0] / eccentricity, u[1] / eccentricity) if eccentricity > 0.0 else (1.0, 0.0)
    return eccentricity - clearance, nx, ny, nx * v[0] + ny * v[1]


def axial_gaps(uz, vz, clearance):
    """((penetration, rate) at the upper thrust face, the same at the lower one)."""
    return (uz - clearance, vz), (-uz - clearance, -vz)


@dataclass(frozen=True)
class ContactLaw:
    stiffness: float            # K [N/m^1.5]
    restitution: float          # e
    exponent: float             # n
    min_impact_velocity: float  # floor for δ̇⁻ [m/s]: a resting contact has none

    def force(self, penetration, rate, impact_velocity):
        return ln_force(penetration, rate, max(impact_velocity, self.min_impact_velocity),
                        self.stiffness, self.restitution, self.exponent)

    def expression(self, sym, penetration, rate, impact_velocity):
        """force on exudyn.symbolic values (ln_force_expression)."""
        return ln_force_expression(sym, penetration, rate, sym.max(impact_velocity, self.min_impact_velocity),
                                   self.stiffness, self.restitution, self.exponent)


def radial_force_expression(sym, law: ContactLaw, u, v, clearance, impact_velocity):
    """ClearanceBearing.radial_force on exudyn.symbolic values (radial_gap, then the contact
    force along the normal); each component is selected only where touching, where the
    eccentricity that divides is at least the clearance (it is exactly 0 at the start)."""
    eccentricity = sym.sqrt(u[0] * u[0] + u[1] * u[1])
    penetration = eccentricity - clearance
    force = law.expression(sym, penetration, (u[0] * v[0] + u[1] * v[1]) / eccentricity, impact_velocity)
    zero = sym.Real(0.0)
    return (sym.IfThenElse(penetration > 0.0, -force * u[0] / eccentricity, zero),
            sym.IfThenElse(penetration > 0.0, -force * u[1] / eccentricity, zero), zero)


def axial_force_expression(sym, law: ContactLaw, u, v, clearance, impact_upper, impact_lower):
    """ClearanceBearing.axial_force on exudyn.symbolic values."""
    (upper, upper_rate), (lower, lower_rate) = axial_gaps(u[2], v[2], clearance)
    zero = sym.Real(0.0)
    return zero, zero, (law.expression(sym, lower, lower_rate, impact_lower)
                        - law.expression(sym, upper, upper_rate, impact_upper))


def friction_factor(slip, low, high, sym=None):
    """Ambrósio's dynamic correction coefficient c_d: 0 up to `low`, linear to 1 at `high`
    (a slip speed [m/s]); written with min / max so that the symbolic form (`sym` =
    exudyn.symbolic) is the same expression."""
    lower, upper = (min, max) if sym is None else (sym.min, sym.max)
    return lower(upper((slip - low) / (high - low), 0.0), 1.0)


@dataclass(frozen=True)
class FrictionLaw:
    """Ambrósio's modified Coulomb law (Ambrósio 2003): F_t = -μ c_d(|s|) F_n s / |s|."""
    coefficient: float     # μ
    low: float             # slip speed below which there is no friction [m/s]
    high: float            # slip speed from which it is full Coulomb friction [m/s]
    radius: float          # journal radius: where the radial contacts slip, and the thrust faces' [m]

    def ratio(self, slip_squared, sym=None):
        """-μ c_d(|s|) / |s|: the friction force is this times F_n times the slip velocity s.
        Dividing by max(|s|, low) is exact where c_d > 0 and harmless where it is 0 (no
        division by zero at rest, for either form); `slip_squared` = |s|²."""
        sqrt, upper = (math.sqrt, max) if sym is None else (sym.sqrt, sym.max)
        speed = sqrt(slip_squared)
        return -self.coefficient * friction_factor(speed, self.low, self.high, sym) / upper(speed, self.low)

    def _slip(self, u, v, w, eccentricity, sym):
        """(n_x, n_y, s_t, s_z, ratio(|s|²)) of a radial contact (radial)."""
        r = self.radius
        nx, ny = u[0] / eccentricity, u[1] / eccentricity
        tangential = (u[0] * v[1] - u[1] * v[0]) / eccentricity + r * w[2]
        axial = v[2] + r * (w[0] * u[1] - w[1] * u[0]) / eccentricity
        return nx, ny, tangential, axial, self.ratio(tangential**2 + axial**2, sym)

    def radial(self, normal, u, v, w, eccentricity, sym=None):
        """Load on the journal (fx, fy, fz, mx, my, mz; moment about its centre) of a radial
        contact pressed with `normal`, friction included: u, v, w the journal centre's offset,
        velocity and angular velocity relative to the housing, `eccentricity` = |u_xy| (the
        normal n = u_xy / |u_xy| points from the bearing centre to the journal centre).

        The contact point is R_J n from the journal centre; its slip, the surface velocity
        v + w × R_J n less its normal part, is s_t t + s_z e_z with t = e_z × n,
        s_t = v · t + R_J w_z and s_z = v_z + R_J (w_x n_y - w_y n_x). With
        k = F_n ratio(|s|²), F = -F_n n + k (s_t t + s_z e_z) and the moment R_J n × F =
        R_J k (n_y s_z, -n_x s_z, s_t). Each output references the normal force once and the
        eccentricity as few times as it can: an exudyn.symbolic tree evaluates a shared
        subexpression at every reference (so |s|² squares with ** rather than a product)."""
        r = self.radius
        nx, ny, tangential, axial, ratio = self._slip(u, v, w, eccentricity, sym)
        return (normal * (-nx - ratio * tangential * ny), normal * (-ny + ratio * tangential * nx),
                normal * ratio * axial, normal * (r * ratio * axial * ny), normal * (-r * ratio * axial * nx),
                normal * (r * ratio * tangential))

    def radial_reaction(self, normal, u, v, w, eccentricity, sym=None):
        """-u × F of radial's force F, the moment its reaction adds on the housing
        (joints.bearing.ReactionMoment), expanded so that each component references the
        normal force and the ratio once (the cross product of F's components would reference
        each twice)."""
        nx, ny, tangential, axial, ratio = self._slip(u, v, w, eccentricity, sym)
        return (normal * (ratio * (tangential * nx * u[2] - axial * u[1]) - ny * u[2]),
                normal * (ratio * (axial * u[0] + tangential * ny * u[2]) + nx * u[2]),
                normal * (ny * u[0] - nx * u[1] - ratio * tangential * (nx * u[0] + ny * u[1])))

    def thrust(self, normal, spin, sym=None):
        """Torque about the axis [N m] of the friction at a thrust face pressed with `normal`,
        the journal spinning at `spin` relative to the bearing: slip R_J spin at radius R_J."""
        slip = self.radius * spin
        return normal * (self.ratio(slip * slip, sym) * slip * self.radius)


def friction_law(params) -> FrictionLaw | None:
    """The bearing's friction, or None without it (bearing_friction = off or friction_coefficient = 0;
    'auto' outside a case: off)."""
    if params["bearing_friction"] != "on" or params["friction_coefficient"] == 0.0:
        return None
    return FrictionLaw(params["friction_coefficient"], params["friction_velocity_low"],
                       params["friction_velocity_high"], params["journal_radius"])


def contact_law(params, radial_clearance=None) -> ContactLaw:
    """The contact law of a journal in a bearing `radial_clearance` larger (default
    clearance_radial)."""
    sigma = material_compliance(params["contact_youngs_modulus"], params["contact_poisson_ratio"])
    journal = params["journal_radius"]
    clearance = params["clearance_radial"] if radial_clearance is None else radial_clearance
    stiffness = hertz_stiffness(journal + clearance, journal, sigma, sigma)
    return ContactLaw(stiffness, params["restitution"], params["contact_exponent"],
                      params["contact_min_impact_velocity"])


@dataclass
class ImpactMemory:
    """Per contact: the normal velocity of the last free step (becomes δ̇⁻ when contact starts
    and is held while it lasts), and statistics over accepted steps. Updated once per accepted
    step from the state at its start, never inside Newton iterations."""
    approach: list = field(default_factory=lambda: [0.0] * len(CONTACTS))
    touching: list = field(default_factory=lambda: [False] * len(CONTACTS))
    onset: list = field(default_factory=lambda: [0.0] * len(CONTACTS))
    events: list = field(default_factory=lambda: [0] * len(CONTACTS))
    max_penetration: list = field(default_factory=lambda: [0.0] * len(CONTACTS))
    max_force: list = field(default_factory=lambda: [0.0] * len(CONTACTS))
    first: int | None = None            # the contact that touched first
    first_impact: list = field(default_factory=lambda: [0.0, 0.0, 0.0])  # its v⁻, peak δ, peak F

    def update(self, index, penetration, rate, force, t):
        if penetration > 0.0:
            if not self.touching[index]:
                self.events[index] += 1
                self.touching[index] = True
                self.onset[index] = t
                if self.first is None:
                    self.first = index
                    self.first_impact[0] = self.approach[index]
            self.max_penetration[index] = max(self.max_penetration[index], penetration)
            self.max_force[index] = max(self.max_force[index], force)
            if index == self.first and self.events[index] == 1:
                self.first_impact[1] = max(self.first_impact[1], penetration)
                self.first_impact[2] = max(self.first_impact[2], force)
        else:
            self.touching[index] = False
            self.approach[index] = rate


class ClearanceBearing:
    """Forces of the two radial planes and the thrust faces from the connectors' relative
    displacement u and velocity v (housing frame), with the impact memory. The clearances
    default to clearance_radial and clearance_axial (another bearing, e.g. a magnetic
    bearing's touchdown bearing, gives its own)."""

    def __init__(self, params, radial_clearance=None, axial_clearance=None):
        self.radial_clearance = params["clearance_radial"] if radial_clearance is None else radial_clearance
        self.axial_clearance = params["clearance_axial"] if axial_clearance is None else axial_clearance
        self.law = contact_law(params, self.radial_clearance)
        self.friction = friction_law(params)
        self.memory = ImpactMemory()

    def radial_force(self, plane, u, v):
        penetration, nx, ny, rate = radial_gap(u, v, self.radial_clearance)
        f = self.law.force(penetration, rate, self.memory.approach[plane])
        return -f * nx, -f * ny, 0.0

    def axial_force(self, u, v):
        (upper, upper_rate), (lower, lower_rate) = axial_gaps(u[2], v[2], self.axial_clearance)
        return 0.0, 0.0, (self.law.force(lower, lower_rate, self.memory.approach[3])
                          - self.law.force(upper, upper_rate, self.memory.approach[2]))

    def radial_load(self, plane, u, v, w):
        """radial_force plus its friction: (fx, fy, fz, mx, my, mz) on the journal, the moment
        about the journal centre; `w` is the journal's angular velocity relative to the housing."""
        penetration, nx, ny, rate = radial_gap(u, v, self.radial_clearance)
        normal = self.law.force(penetration, rate, self.memory.approach[plane])
        if normal == 0.0:
            return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        return self.friction.radial(normal, u, v, w, penetration + self.radial_clearance)

    def axial_load(self, u, v, w):
        """axial_force plus the thrust faces' friction torque: (0, 0, fz, 0, 0, mz)."""
        (upper, upper_rate), (lower, lower_rate) = axial_gaps(u[2], v[2], self.axial_clearance)
        upper_force = self.law.force(upper, upper_rate, self.memory.approach[2])
        lower_force = self.law.force(lower, lower_rate, self.memory.approach[3])
        torque = self.friction.thrust(upper_force + lower_force, w[2]) if upper_force or lower_force else 0.0
        return 0.0, 0.0, lower_force - upper_force, 0.0, 0.0, torque

    def load_expressions(self, sym, impact_velocities):
        """radial_load of each plane and axial_load on exudyn.symbolic (u, v, w), as
        force_expressions, each with the reaction moment -u × f of its force f on the housing:
        (six load values, three moment values)."""
        law, friction, radial, axial = self.law, self.friction, self.radial_clearance, self.axial_clearance

        def radial_load(u, v, w, impact_velocity):
            eccentricity = sym.sqrt(u[0] * u[0] + u[1] * u[1])
            penetration = eccentricity - radial
            zero = sym.Real(0.0)

            def touching(values):   # each of `values` where the contact is closed, else zero
                normal = law.expression(sym, penetration, (u[0] * v[0] + u[1] * v[1]) / eccentricity,
                                        impact_velocity)
                return tuple(sym.IfThenElse(penetration > 0.0, value, zero)
                             for value in values(normal, u, v, w, eccentricity, sym))

            return touching(friction.radial), touching(friction.radial_reaction)

        def axial_load(u, v, w):
            (upper, upper_rate), (lower, lower_rate) = axial_gaps(u[2], v[2], axial)
            upper_force = law.expression(sym, upper, upper_rate, impact_velocities[2])
            lower_force = law.expression(sym, lower, lower_rate, impact_velocities[3])
            zero = sym.Real(0.0)
            load = (zero, zero, lower_force - upper_force, zero, zero,
                    friction.thrust(upper_force + lower_force, w[2], sym))
            return load, reaction_of(u, load[:3])

        return (lambda u, v, w: radial_load(u, v, w, impact_velocities[0]),
                lambda u, v, w: radial_load(u, v, w, impact_velocities[1]), axial_load)

    def force_expressions(self, sym, impact_velocities):
        """radial_force of each plane and axial_force as functions of exudyn.symbolic (u, v),
        with `impact_velocities` (δ̇⁻ per contact in CONTACTS order, named symbolic values set
        from the memory once per step) in place of the memory."""
        law, radial, axial = self.law, self.radial_clearance, self.axial_clearance
        return (lambda u, v: radial_force_expression(sym, law, u, v, radial, impact_velocities[0]),
                lambda u, v: radial_force_expression(sym, law, u, v, radial, impact_velocities[1]),
                lambda u, v: axial_force_expression(sym, law, u, v, axial, *impact_velocities[2:]))

    def gaps(self, radial_states, axial_state):
        """[(penetration, rate), ...] in CONTACTS order, from (u, v) of each connector."""
        gaps = [radial_gap(u, v, self.radial_clearance)[::3] for u, v in radial_states]
        u, v = axial_state
        return gaps + list(axial_gaps(u[2], v[2], self.axial_clearance))

    def record_step(self, gaps, t):
        """Update the memory with the `gaps` (as gaps() returns them) of the state at time `t`."""
        for index, (penetration, rate) in enumerate(gaps):   # a free contact has no force to record
            force = self.law.force(penetration, rate, self.memory.approach[index]) if penetration > 0.0 else 0.0
            self.memory.update(index, penetration, rate, force, t)

    def summary(self) -> dict:
        memory = self.memory
        return {
            "contact_events": dict(zip(CONTACTS, memory.events, strict=True)),
            "contact_events_total": sum(memory.events),
            "first_impact_velocity_m_s": memory.first_impact[0],
            "first_impact_penetration_m": memory.first_impact[1],
            "first_impact_force_n": memory.first_impact[2],
            "penetration_max_m": max(memory.max_penetration),
            "contact_force_max_n": max(memory.max_force),
            "contact_stiffness_n_per_m1_5": self.law.stiffness,
        }


def parameter_problems(params) -> list[str]:
    """Why this connection cannot run with `params` at all, one line per cause (empty if it can)."""
    if params["force_law"] not in FORCE_LAWS:
        return [f"force_law = {params['force_law']}: the clearance bearing's contact law is not linear, "
                f"so Exudyn has no built-in connector for it; choose force_law = {' or '.join(FORCE_LAWS)}"]
    return []


def attach(mbs, bodies, params, sensor_dir=None) -> Attachment:
    """Connectors at the two support planes and at the thrust bearing (joints.bearing; with
    friction FrictionalConnector), the reaction moment, the impact memory and the step control,
    and two sensor files: journal_offset (radial offset at each plane and axial offset, m) and
    contact_force (normal force at each plane and axial force, N). With friction the summary
    has the friction work (FrictionMeter), and a backward whirl ends the run (WhirlWatch)."""
    import exudyn as exu

    from models.sensors import add_user_sensor   # Exudyn: imported only to assemble

    problems = parameter_problems(params)
    if problems:
        raise ParameterError("\n".join(problems))
    bearing = ClearanceBearing(params)
    lower, upper = radial_bearing_positions(params)
    positions = (lower, upper, bearing_center(params))
    impact_velocities = impact_velocity_variables(params)
    sensors, connectors = {}, []
    if bearing.friction is None:
        forces = (functools.partial(bearing.radial_force, 0), functools.partial(bearing.radial_force, 1),
                  bearing.axial_force)
        expressions = (bearing.force_expressions(exu.symbolic, impact_velocities) if impact_velocities
                       else (None, None, None))
        connectors = [BearingConnector(mbs, bodies, params, position, force, expression)
                      for position, force, expression in zip(positions, forces, expressions, strict=True)]
    else:
        loads = (functools.partial(bearing.radial_load, 0), functools.partial(bearing.radial_load, 1),
                 bearing.axial_load)
        normals = (functools.partial(bearing.radial_force, 0), functools.partial(bearing.radial_force, 1),
                   bearing.axial_force)
        expressions = (bearing.load_expressions(exu.symbolic, impact_velocities) if impact_velocities
                       else (None, None, None))
        connectors = [FrictionalConnector(mbs, bodies, params, position, load, normal, expression)
                      for position, load, normal, expression in zip(positions, loads, normals, expressions,
                                                                    strict=True)]
    for name, connector in zip(("radial_lower", "radial_upper", "axial"), connectors, strict=True):
        sensors[f"journal_{name}_offset"] = connector.offset_sensor
    ReactionMoment(mbs, bodies.bus_node, connectors)
    contact = ContactSteps(bearing, connectors, params, impact_velocities)
    meter = FrictionMeter(connectors) if bearing.friction is not None else None
    watch = (WhirlWatch(params["clearance_whip_whirl_ratio"], params["clearance_whip_min_spin"],
                        params["clearance_whip_duration"]) if meter is not None else None)

    def pre_step(mbs_, t):
        """The contacts' hook, then with friction the friction meter and the whirl watch (not
        for a redone step: the same start state)."""
        running = contact.pre_step(mbs_, t)
        if meter is not None and not contact.redone:
            t0 = contact.start
            loaded = contact.loaded()
            meter.start_step(mbs_, t0, contact.states, loaded)
            if watch.update(t0, *contact.states[0], connectors[0].spin[2], loaded[0]):
                running = False       # a result up to here (ended)
        return running

    def journal_offset(mbs_, t, inputs, factors, configuration):
        (ul, _), (uu, _), (ua, _) = connector_states(mbs_, connectors)
        return [math.hypot(ul[0], ul[1]), math.hypot(uu[0], uu[1]), ua[2]]

    def contact_force(mbs_, t, inputs, factors, configuration):
        (ul, vl), (uu, vu), (ua, va) = connector_states(mbs_, connectors)
        return [math.hypot(*bearing.radial_force(0, ul, vl)[:2]),
                math.hypot(*bearing.radial_force(1, uu, vu)[:2]), bearing.axial_force(ua, va)[2]]

    arms = [position - bearing_center(params) for position in positions]

    def bearing_load(mbs_):
        states = connector_states(mbs_, connectors)
        if meter is None:
            return connector_load([(u, c.force(u, v)) for c, (u, v) in zip(connectors, states, strict=True)],
                                  arms)
        spins = angular_velocities(mbs_, connectors)
        return connector_load([(u, c.load(u, v, w)) for c, (u, v), w in zip(connectors, states, spins,
                                                                           strict=True)], arms)

    sensors["journal_offset"] = add_user_sensor(mbs, "journal_offset", [], journal_offset, sensor_dir)
    sensors["contact_force"] = add_user_sensor(mbs, "contact_force", [], contact_force, sensor_dir)
    solver = {"newton_relative_tolerance": params["clearance_newton_relative_tolerance"],
              "newton_absolute_tolerance": params["clearance_newton_absolute_tolerance"]}

    def summarize(sensor_data):
        return {**bearing.summary(), **({"friction_work_j": meter.work} if meter is not None else {})}

    return Attachment(sensors, summarize, contact.problem, solver, step_control=STEP_CONTROL,
                      keep=(*impact_velocities, *(c.symbolic for c in connectors if c.symbolic is not None)),
                      pre_step=(pre_step if meter is not None else contact.pre_step,),
                      post_newton=(contact.post_newton,), bearing_load=bearing_load,
                      next_step=(contact.next_step,) if params["contact_step_fraction"] > 0.0 else (),
                      ended=lambda: watch.found if watch is not None else None)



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
    -u x f; ClearanceBearing.load_expressions), recorded once; `normal(u, v)`, its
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
    """`load` (u, v, w -> six exudyn.symbolic values and the three of the reaction moment -u x f)
    recorded as the connector's symbolic spring function. Returns the function and (u, v, m):
    its displacement and velocity variables and the reaction moment's expressions on them (for
    joints.bearing.ReactionMoment)."""
    from exudyn.advancedUtilities import CreateSymbolicUserFunction

    recorded = []

    # the recorder requires exactly these argument names and their number
    def spring(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity, stiffness,
               damping, rotJ0, rotJ1, offset):
        values, reaction = load(displacement, velocity, angularVelocity)
        recorded.append((displacement, velocity, reaction))
        return [-x for x in values]

    function = CreateSymbolicUserFunction(mbs, spring, "springForceTorqueUserFunction", connector)
    return function, recorded[0]


class WhirlWatch:
    """Friction-driven backward whirl (dry whip) of the journal: in contact at a support plane,
    its centre orbiting against its spin faster than `ratio` times the spin, the spin at least
    `min_spin`, for at least `duration` of accepted steps. Beyond its onset the contact forces
    grow to hundreds of kN at tens of µm penetration, where neither the Hertz law nor a real
    bearing holds: the run ends there, as a result (joints.attachment.Attachment.ended)."""

    def __init__(self, ratio: float, min_spin: float, duration: float):
        self.ratio, self.min_spin, self.duration = ratio, min_spin, duration
        self.since = None       # start of the current backward whirl, if any
        self.found = None       # the message once it has lasted `duration`

    def update(self, t0, u, v, spin, touching) -> bool:
        """At the start of the step from t0: the plane's offset u and velocity v, the journal's
        spin about the axis and whether it touches there. True once the whirl has lasted."""
        radius_squared = u[0] * u[0] + u[1] * u[1]
        rate = (u[0] * v[1] - u[1] * v[0]) / radius_squared if radius_squared > 0.0 else 0.0
        if not (touching and abs(spin) >= self.min_spin and rate * spin < 0.0 and abs(rate) > self.ratio * abs(spin)):
            self.since = None
            return False
        if self.since is None:
            self.since = t0
        if t0 - self.since >= self.duration and self.found is None:
            self.found = (f"the journal whirls backward (friction-driven dry whip) from t = {self.since:.6g} s: its "
                          f"centre orbits at {rate:.4g} rad/s against a spin of {spin:.4g} rad/s, beyond "
                          f"clearance_whip_whirl_ratio = {self.ratio:g} times it; the contact forces past this "
                          "point are beyond the Hertz law and a real bearing")
        return self.found is not None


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


STEP_CONTROL = "step_size in free flight, contact_steps_per_impact per contact"


def impact_velocity_variables(params) -> tuple:
    """For the symbolic law: δ̇⁻ of each contact (CONTACTS order) as a named symbolic value,
    set from the impact memory at each step start (ContactSteps); none for the Python law."""
    import exudyn as exu

    if params["force_law"] != "symbolic":
        return ()
    return tuple(exu.symbolic.Real(f"impact_velocity_{name}", 0.0) for name in CONTACTS)


class ContactSteps:
    """The impact memory and the step control of a ClearanceBearing whose contacts the
    `connectors` (radial lower, radial upper, axial) carry, as step hooks for any connection
    that has them (this bearing; a magnetic bearing's touchdown bearing). `pre_step` updates
    the memory from the state at the step start, sets the symbolic `impact_velocities`, and
    keeps that state in `states` (with its `gaps`) for the connection's other hooks;
    `post_newton` redoes a step longer than the contacts allow; a redone step starts from the
    same state, so its pre-step hook (`redone`) has nothing to update. `long_step`: the step
    far from contact (default step_size)."""

    def __init__(self, bearing: ClearanceBearing, connectors, params, impact_velocities=(), long_step=None):
        import exudyn as exu

        self.bearing, self.connectors, self.impact_velocities = bearing, connectors, impact_velocities
        self.step = _StepControl(bearing, params, long_step)
        self.states = self.gaps = None
        self.start, self.redone = None, False    # the step's start time; whether it is a redone step
        self._start_of_step = exu.ConfigurationType.StartOfStep

    def pre_step(self, mbs, t) -> bool:
        t0 = mbs.systemData.GetTime(self._start_of_step)
        self.redone = t0 == self.start
        if self.redone:     # the same start state: the memory and δ̇⁻ are those already set
            return self.step.failure is None
        self.start = t0
        self.states, self.gaps = self.step.start(t0, lambda: connector_states(mbs, self.connectors))
        if self.impact_velocities:    # the symbolic law reads each contact's δ̇⁻ from a named value
            for variable, value in zip(self.impact_velocities, self.bearing.memory.approach, strict=True):
                variable.SetValue(value)
        return self.step.failure is None   # False stops the solver

    def post_newton(self, mbs, t):
        return self.step.check(t, t - self.start, evaluated_states(mbs, self.connectors))

    def loaded(self) -> tuple:
        """Per connector, whether a contact of it is closed at the step start."""
        touching = [penetration > 0.0 for penetration, _ in self.gaps]
        return touching[0], touching[1], touching[2] or touching[3]

    def problem(self):
        return self.step.failure

    def next_step(self, largest):
        return self.step.next_step(largest)


class _StepControl:
    """Generalized-alpha with steps that resolve each contact: during an impact (one Hertz
    contact duration of the camera mass at the impact velocity from its onset)
    `contact_steps_per_impact` steps per that duration, in lasting contact
    `contact_steps_per_period` per period of vibration about the current penetration; in free
    flight at most half the time the closest gap needs to close, and `step_size` far from
    contact. A step longer than that is repeated with the shorter one (Exudyn's recommended
    step size after Newton, `contact_step_fraction` f of the allowed one if f > 0). With f > 0
    the step after an accepted one is f times what the contacts allow at its end (`next_step`,
    models.hooks), instead of Exudyn's adaptive step that doubles every 10 steps: in lasting
    contact that doubled step is rejected, and the redone ones, cut to 3/4 of the step tried,
    stay below the allowed. The impact memory is updated at the start of every step, i.e.
    once per accepted step. The state and gaps of a step that `check` accepts are kept for
    the start of the next one: it is the same state, and querying it again costs a tenth of a
    compiled run."""

    def __init__(self, bearing: ClearanceBearing, params, long_step=None):
        self.bearing = bearing
        self.mass = params["camera_mass"]
        self.long_step = params["step_size"] if long_step is None else long_step
        self.steps_per_impact = params["contact_steps_per_impact"]
        self.steps_per_period = params["contact_steps_per_period"]
        self.penetration_limit = params["contact_penetration_limit"]
        self.fraction = params["contact_step_fraction"]
        self.failure = None
        self.accepted = (None, None, None)   # (end time, connector states, gaps) of the last step
        self.allowed = self.long_step         # the step the contacts allow after the last one
        law = bearing.law
        # a contact's impact velocity is held while it lasts: its duration is computed once
        self._impact_duration = functools.lru_cache(maxsize=256)(
            lambda velocity: hertz_impact(self.mass, law.stiffness, velocity, law.exponent)[1])

    def start(self, t, query):
        """At the start of a step, time `t` (that of the last accepted step): update the memory
        and return the connector states, those `check` kept or else `query()`, and their gaps;
        sets `failure` beyond the penetration limit."""
        end, states, gaps = self.accepted
        if end != t:
            states = query()
            gaps = self.bearing.gaps(states[:2], states[2])
        self.bearing.record_step(gaps, t)
        deepest = max(self.bearing.memory.max_penetration)
        if deepest > self.penetration_limit:
            self.failure = (f"contact penetration {deepest * 1e6:.1f} µm exceeds "
                            f"contact_penetration_limit = {self.penetration_limit * 1e6:.1f} µm at "
                            f"t = {t:.6g} s, beyond the range of the Hertz contact law; "
                            "raise contact_steps_per_impact or check the contact parameters")
        return states, gaps

    def allowed_step(self, gaps, t) -> float:
        law, memory = self.bearing.law, self.bearing.memory
        allowed = self.long_step
        for index, (penetration, rate) in enumerate(gaps):
            if penetration > 0.0:
                period = contact_period(self.mass, law.stiffness, penetration, law.exponent)
                allowed = min(allowed, period / self.steps_per_period)
                duration = self._impact_duration(max(memory.approach[index], law.min_impact_velocity))
                if t - memory.onset[index] < duration:
                    allowed = min(allowed, duration / self.steps_per_impact)
            elif rate > 0.0 and -0.5 * penetration < allowed * rate:   # else the gap allows the step anyway
                impact = self._impact_duration(rate) / self.steps_per_impact
                allowed = min(allowed, max(impact, -0.5 * penetration / rate))
        return allowed

    def check(self, t, step, states):
        """After Newton: [error, recommended step]; an error above the discontinuous-iteration
        tolerance (1) makes the solver repeat the step with the recommended size."""
        gaps = self.bearing.gaps(states[:2], states[2])
        allowed = self.allowed_step(gaps, t)
        if step > 1.000001 * allowed:
            return [10.0, allowed * (self.fraction or 1.0)]
        self.accepted, self.allowed = (t, states, gaps), allowed
        return [0.0, -1.0]

    def next_step(self, largest):
        """The step after an accepted one (f > 0): `largest`, Exudyn's fixed step, where the
        contacts allow the long step, else f times what they allow."""
        return largest if self.allowed >= self.long_step else min(largest, self.fraction * self.allowed)

    def problem(self):
        return self.failure


CONNECTION = Connection(name="clearance", summary="mechanical bearing with radial and axial clearance, "
                        "Lankarani-Nikravesh contact", attach=attach, force_laws=FORCE_LAWS,
                        parameter_problems=parameter_problems, style={"color": "tab:red", "lw": 0.8})
