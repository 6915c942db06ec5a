"""A journal in a bearing with clearance, as the clearance bearing and the magnetic bearing's
touchdown bearing both have one: the contacts' forces with their impact memory
(ClearanceBearing), and the watch for the friction-driven backward whirl that ends a run
(WhirlWatch). Pure: importable without Exudyn."""
from __future__ import annotations

from dataclasses import dataclass, field

from joints.bearing import SymbolicLoad
from joints.contact import (CONTACTS, axial_gaps, axial_load_expression, contact_law, friction_law,
                            radial_gap, radial_load_expression)


@dataclass
class ImpactMemory:
    """Per contact: the normal velocity of the last free step (becomes δ̇⁻ when contact starts
    and is held while it lasts), and statistics over accepted steps. Updated once per accepted
    step from the state at its start, never inside Newton iterations.

    A contact event is a closure after the contact opened by at least `separation_gap`: in
    lasting contact the journal rattles, its surfaces parting by nanometres to micrometres,
    and how many of those closures the steps resolve depends on the steps
    (contact_separation_gap, docs/speed.md); every closure still gets its own δ̇⁻ and onset.
    An event while no other contact touches starts a contact episode of the journal
    (`episode_onsets`, their times)."""
    separation_gap: float = 0.0
    approach: list = field(default_factory=lambda: [0.0] * len(CONTACTS))
    touching: list = field(default_factory=lambda: [False] * len(CONTACTS))
    onset: list = field(default_factory=lambda: [0.0] * len(CONTACTS))
    opened: list = field(default_factory=lambda: [float("inf")] * len(CONTACTS))  # largest gap since release
    events: list = field(default_factory=lambda: [0] * len(CONTACTS))
    episode_onsets: list = field(default_factory=list)
    max_penetration: list = field(default_factory=lambda: [0.0] * len(CONTACTS))
    max_force: list = field(default_factory=lambda: [0.0] * len(CONTACTS))
    first: int | None = None            # the contact that touched first
    first_impact: list = field(default_factory=lambda: [0.0, 0.0, 0.0])  # its v⁻, peak δ, peak F
    first_closed: bool = False          # the first contact's first closure still lasts

    def update(self, index, penetration, rate, force, t):
        if penetration > 0.0:
            if not self.touching[index]:
                self.touching[index] = True
                self.onset[index] = t
                if self.opened[index] >= self.separation_gap:
                    self.events[index] += 1
                    if not any(self.touching[:index] + self.touching[index + 1:]):
                        self.episode_onsets.append(t)
                if self.first is None:
                    self.first, self.first_closed = index, True
                    self.first_impact[0] = self.approach[index]
            self.max_penetration[index] = max(self.max_penetration[index], penetration)
            self.max_force[index] = max(self.max_force[index], force)
            if index == self.first and self.first_closed:
                self.first_impact[1] = max(self.first_impact[1], penetration)
                self.first_impact[2] = max(self.first_impact[2], force)
        else:
            if self.touching[index]:
                self.touching[index], self.opened[index] = False, 0.0
                self.first_closed = self.first_closed and index != self.first
            self.opened[index] = max(self.opened[index], -penetration)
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
        self.memory = ImpactMemory(params["contact_separation_gap"])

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

    def load_expressions(self, sym, impact_velocities, friction=True):
        """radial_load of each plane and axial_load as functions of exudyn.symbolic (u, v, w),
        each giving a SymbolicLoad: the load and the reaction moment -u × f of its force f on
        the housing (joints.contact.radial_load_expression). `impact_velocities`: δ̇⁻ per contact
        in CONTACTS order, named symbolic values set from the memory once per step, in place of
        the memory. Without `friction`, radial_force and axial_force, functions of (u, v)."""
        law, radial, axial = self.law, self.radial_clearance, self.axial_clearance
        friction = self.friction if friction else None

        def radial_load(plane):
            return lambda u, v, w=None: SymbolicLoad(*radial_load_expression(
                sym, law, friction, u, v, w, radial, impact_velocities[plane]))

        def axial_load(u, v, w=None):
            return SymbolicLoad(*axial_load_expression(sym, law, friction, u, v, w, axial, *impact_velocities[2:]))

        return radial_load(0), radial_load(1), axial_load

    def force_expressions(self, sym, impact_velocities):
        """radial_force of each plane and axial_force as functions of exudyn.symbolic (u, v)."""
        return self.load_expressions(sym, impact_velocities, friction=False)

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

    def summary(self, episode_window=None) -> dict:
        """The memory's statistics; with `episode_window` [s] also the contact episodes that
        started within it."""
        memory = self.memory
        episodes = {} if episode_window is None else {
            f"contact_episodes_first_{episode_window:g}s": sum(t <= episode_window for t in memory.episode_onsets)}
        return {
            "contact_events": dict(zip(CONTACTS, memory.events, strict=True)),
            "contact_events_total": sum(memory.events),
            **episodes,
            "first_impact_velocity_m_s": memory.first_impact[0],
            "first_impact_penetration_m": memory.first_impact[1],
            "first_impact_force_n": memory.first_impact[2],
            "penetration_max_m": max(memory.max_penetration),
            "contact_force_max_n": max(memory.max_force),
            "contact_stiffness_n_per_m1_5": self.law.stiffness,
        }


class WhirlWatch:
    """Friction-driven backward whirl (dry whip) of the journal: in contact at a support plane,
    its centre orbiting against its spin faster than `ratio` times the spin, the spin at least
    `min_spin`, for at least `duration` of accepted steps. Beyond its onset the contact forces
    grow to hundreds of kN at tens of µm penetration, where neither the Hertz law nor a real
    bearing holds: the run ends there, as a result (models.attachment.Attachment.ended)."""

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
