"""What a connection (or a drive) adds to the assembled model, for the driver to use."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable


def _no_metrics(sensor_data) -> dict:
    return {}


def _no_problem():
    return None


@dataclass
class Attachment:
    """Sensors added (name -> Exudyn sensor index, stored in memory); `summarize`, the item's
    own metrics from the stored sensor data; `problem`, why the finished run is invalid (or
    None); `solver`, solver parameters it replaces (name -> value); `step_control`, how it
    chooses steps; `keep`, what Exudyn uses without owning it (symbolic user functions), held
    for the model's life.

    Step hooks (models.hooks composes them, as Exudyn has one slot of each kind):
    `pre_step` callables (mbs, t) -> bool run before every step, a redone one included
    (False stops the solver); `post_newton` callables (mbs, t) -> (error, recommended step)
    run after every Newton solve (an error above 1 redoes the step with the recommended size,
    <= 0 recommends none); `next_step` callables (largest step) -> the size of the step after an
    accepted one (the smallest counts), for hooks that choose each step (Exudyn's own increase is
    then off, runs.core.simulate.run).

    `bearing_load(mbs)` (a connection's): the load the bearing puts on the bus in the current
    configuration, (force [N], moment about the bearing centre [N m]), both in bus axes.
    `ended()`: why a hook stopped the run on purpose (the motion left what the model can
    describe, e.g. a bearing that fails), or None: the run is then a result up to there, not
    an error (runs.core.simulate.run)."""
    sensors: dict = field(default_factory=dict)
    summarize: Callable[[dict], dict] = _no_metrics
    problem: Callable[[], str | None] = _no_problem
    solver: dict = field(default_factory=dict)
    step_control: str = "fixed step"
    keep: tuple = ()
    pre_step: tuple = ()
    post_newton: tuple = ()
    next_step: tuple = ()
    bearing_load: Callable | None = None
    ended: Callable[[], str | None] = _no_problem


def combined(attachments) -> Attachment | None:
    """One Attachment doing what all of `attachments` do (hooks in their order, metrics and
    solver settings merged, the first problem), or None if there are none."""
    items = [a for a in attachments if a is not None]
    if not items:
        return None
    if len(items) == 1:
        return items[0]

    def summarize(sensor_data):
        return {key: value for a in items for key, value in a.summarize(sensor_data).items()}

    def problem():
        return next((p for p in (a.problem() for a in items) if p), None)

    def ended():
        return next((e for e in (a.ended() for a in items) if e), None)

    return Attachment(sensors={k: v for a in items for k, v in a.sensors.items()}, summarize=summarize,
                      problem=problem, solver={k: v for a in items for k, v in a.solver.items()},
                      step_control=items[0].step_control, keep=tuple(k for a in items for k in a.keep),
                      pre_step=tuple(h for a in items for h in a.pre_step),
                      post_newton=tuple(h for a in items for h in a.post_newton),
                      next_step=tuple(h for a in items for h in a.next_step),
                      bearing_load=next((a.bearing_load for a in items if a.bearing_load), None), ended=ended)
