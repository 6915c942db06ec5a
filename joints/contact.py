"""The contact and friction laws of a journal in a bearing with clearance, shared by the
clearance bearing (joints/clearance.py) and the magnetic bearing's touchdown bearing: pure
functions of numbers (and of exudyn.symbolic values, handed in as `sym`), importable without
Exudyn.

Each contact uses the Lankarani-Nikravesh law (Sec. 2.2, docs/model.md)

    F_n = K δ^n (1 + 3(1 - e²)/4 · δ̇/δ̇⁻),   K = 4 / (3π(σ_i + σ_j)) · sqrt(R_i R_j / (R_i - R_j))

with δ̇⁻ the normal velocity at contact onset, held for that contact (joints.journal.ImpactMemory).
The law is written twice from the same ContactLaw: in plain Python (the readable reference,
force_law = python) and as exudyn.symbolic expressions (force_law = symbolic), where the branches
become IfThenElse / max and δ̇⁻ is a named variable set once per step.

Friction (bearing_friction = on, friction_coefficient > 0): Ambrósio's modified Coulomb law (Ambrósio 2003; used in
clearance joints by Flores et al. 2008) at each contact, F_t = -μ c_d(|s|) F_n s/|s| with s the
slip velocity of the journal's surface over the bearing's, c_d rising linearly from 0 at
friction_velocity_low to 1 at friction_velocity_high. Radial contacts: at the journal's surface
point R_J n, a force and its moment about the journal centre; thrust faces: the spin's slip
R_J ω_z gives a torque about the axis (the faces' lateral sliding is left out, docs/scan.md).
"""
from __future__ import annotations

import math
from dataclasses import dataclass


# contacts, in this order: the two radial support planes, then the upper and lower thrust face
CONTACTS = ("radial_lower", "radial_upper", "axial_upper", "axial_lower")


def material_compliance(youngs_modulus: float, poisson_ratio: float) -> float:
    """σ = (1 - ν²) / (π E), Eq. (3) [1/Pa]."""
    return (1.0 - poisson_ratio**2) / (math.pi * youngs_modulus)


def relative_radius(bearing_radius, journal_radius) -> float:
    """R = R_i R_j / (R_i - R_j) of a journal inside a bearing (internal contact, R_i > R_j) [m]."""
    if bearing_radius <= journal_radius:
        raise ValueError("the bearing radius must exceed the journal radius")
    return bearing_radius * journal_radius / (bearing_radius - journal_radius)


def hertz_stiffness(bearing_radius, journal_radius, sigma_bearing, sigma_journal) -> float:
    """K of Eq. (2) for a journal inside a bearing (internal contact, R_i > R_j) [N/m^1.5]."""
    radius = relative_radius(bearing_radius, journal_radius)
    return 4.0 / (3.0 * math.pi * (sigma_bearing + sigma_journal)) * math.sqrt(radius)


def ln_force(penetration, rate, impact_velocity, stiffness, restitution, exponent=1.5) -> float:
    """Lankarani-Nikravesh normal force [N]; `rate` = dδ/dt (> 0 while compressing),
    `impact_velocity` = δ̇⁻ > 0. Zero without penetration, and never pulling: the hysteresis
    term can exceed the elastic one while the bodies separate fast."""
    if penetration <= 0.0:
        return 0.0
    hysteresis = 1.0 + 0.75 * (1.0 - restitution**2) * rate / impact_velocity
    return max(stiffness * penetration**exponent * hysteresis, 0.0)


def ln_force_expression(sym, penetration, rate, impact_velocity, stiffness, restitution, exponent=1.5, per=None):
    """ln_force on exudyn.symbolic values (`sym` = exudyn.symbolic), for a symbolic user
    function: it is recorded once, so its branches are IfThenElse and max (a Python `if`
    would record one branch only). With `per`, the force divided by it, inside the contact's
    branch (where a divisor that is zero off contact is not)."""
    hysteresis = 1.0 + 0.75 * (1.0 - restitution**2) * rate / impact_velocity
    force = sym.max(stiffness * penetration**exponent * hysteresis, 0.0)
    return sym.IfThenElse(penetration > 0.0, force if per is None else force / per, sym.Real(0.0))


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

    def expression(self, sym, penetration, rate, impact_velocity, per=None):
        """force on exudyn.symbolic values (ln_force_expression; with `per`, divided by it)."""
        return ln_force_expression(sym, penetration, rate, sym.max(impact_velocity, self.min_impact_velocity),
                                   self.stiffness, self.restitution, self.exponent, per)


# The symbolic loads below are exudyn.symbolic.Vector expressions of a journal's load (force,
# then moment about its centre) and of the reaction moment -u × f its force adds on the housing
# (joints.bearing.ReactionMoment). A tree evaluates a subexpression at every reference (there is no
# common-subexpression elimination), and a component of a vector expression evaluates the whole
# vector, so each is written as few scalar factors times constant-shaped vectors: the contact's
# normal force is referenced once per tree instead of once per component (docs/speed.md).

def radial_load_expression(sym, law: ContactLaw, friction, u, v, w, clearance, impact_velocity):
    """The load of a radial contact on exudyn.symbolic values (u, v, w as the connector gives
    them; `friction` a FrictionLaw or None), and its reaction moment: (six-vector, three-vector).
    With the normal force F_n along n = u_xy / e (e = |u_xy|), ψ = F_n / e, the force is
    -ψ u_xy and its reaction ψ u × u_xy; with friction (FrictionLaw.radial) the slip adds
    ψ k (s_t (-u_y, u_x, 0) + s_z (0, 0, e)) and its moment about the centre. Off contact ψ and
    k are zero, and the slip's divisor is held at half the clearance so that nothing is 0/0."""
    eccentricity = sym.sqrt(u[0] * u[0] + u[1] * u[1])
    penetration = eccentricity - clearance
    per_offset = law.expression(sym, penetration, (u[0] * v[0] + u[1] * v[1]) / eccentricity, impact_velocity,
                                per=eccentricity)
    normal = sym.Vector([-u[0], -u[1], 0.0, 0.0, 0.0, 0.0])
    reaction = sym.Vector([-u[1] * u[2], u[0] * u[2], 0.0])
    if friction is None:
        return per_offset * normal, per_offset * reaction
    r = friction.radius
    tangential, axial = friction.slip(u, v, w, sym.max(eccentricity, 0.5 * clearance))
    ratio = sym.IfThenElse(penetration > 0.0, friction.ratio(tangential**2 + axial**2, sym), sym.Real(0.0))
    slip_load = (tangential * sym.Vector([-u[1], u[0], 0.0, 0.0, 0.0, r * eccentricity])
                 + axial * sym.Vector([0.0, 0.0, eccentricity, r * u[1], -r * u[0], 0.0]))
    slip_reaction = (tangential * sym.Vector([u[0] * u[2], u[1] * u[2], -(u[0] * u[0] + u[1] * u[1])])
                     + axial * sym.Vector([-eccentricity * u[1], eccentricity * u[0], 0.0]))
    return per_offset * (normal + ratio * slip_load), per_offset * (reaction + ratio * slip_reaction)


def axial_load_expression(sym, law: ContactLaw, friction, u, v, w, clearance, impact_upper, impact_lower):
    """The load of the thrust faces on exudyn.symbolic values and its reaction moment, as
    radial_load_expression; with friction (FrictionLaw.thrust) the faces' torque about the axis."""
    (upper, upper_rate), (lower, lower_rate) = axial_gaps(u[2], v[2], clearance)
    upper_force = law.expression(sym, upper, upper_rate, impact_upper)
    lower_force = law.expression(sym, lower, lower_rate, impact_lower)
    reaction = (lower_force - upper_force) * sym.Vector([-u[1], u[0], 0.0])
    if friction is None:
        return (lower_force - upper_force) * sym.Vector([0.0, 0.0, 1.0, 0.0, 0.0, 0.0]), reaction
    torque = friction.thrust(1.0, w[2], sym)      # per unit of the faces' normal force
    return (lower_force * sym.Vector([0.0, 0.0, 1.0, 0.0, 0.0, torque])
            + upper_force * sym.Vector([0.0, 0.0, -1.0, 0.0, 0.0, torque])), reaction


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

    def slip(self, u, v, w, eccentricity):
        """(s_t, s_z): the slip of a radial contact's point, tangential and axial (radial)."""
        r = self.radius
        tangential = (u[0] * v[1] - u[1] * v[0]) / eccentricity + r * w[2]
        axial = v[2] + r * (w[0] * u[1] - w[1] * u[0]) / eccentricity
        return tangential, axial

    def radial(self, normal, u, v, w, eccentricity):
        """Load on the journal (fx, fy, fz, mx, my, mz; moment about its centre) of a radial
        contact pressed with `normal`, friction included: u, v, w the journal centre's offset,
        velocity and angular velocity relative to the housing, `eccentricity` = |u_xy| (the
        normal n = u_xy / |u_xy| points from the bearing centre to the journal centre).

        The contact point is R_J n from the journal centre; its slip, the surface velocity
        v + w × R_J n less its normal part, is s_t t + s_z e_z with t = e_z × n,
        s_t = v · t + R_J w_z and s_z = v_z + R_J (w_x n_y - w_y n_x). With
        k = F_n ratio(|s|²), F = -F_n n + k (s_t t + s_z e_z) and the moment R_J n × F =
        R_J k (n_y s_z, -n_x s_z, s_t); its symbolic form is radial_load_expression."""
        r = self.radius
        nx, ny = u[0] / eccentricity, u[1] / eccentricity
        tangential, axial = self.slip(u, v, w, eccentricity)
        ratio = self.ratio(tangential**2 + axial**2)
        return (normal * (-nx - ratio * tangential * ny), normal * (-ny + ratio * tangential * nx),
                normal * ratio * axial, normal * (r * ratio * axial * ny), normal * (-r * ratio * axial * nx),
                normal * (r * ratio * tangential))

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
