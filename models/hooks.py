"""Exudyn's step hooks, shared: a MainSystem has one pre-step and one post-Newton slot, so the
model owns both and calls, in the order they were added, every hook of the connection,
drives and controllers (models.attachment.Attachment.pre_step / post_newton).

Order and semantics:
- pre-step (before every step, a redone one too, with t the step's end time): every hook in
  order; the first that returns False stops the solver and the later ones are not called;
- post-Newton (after each Newton solve): every hook; the step's error is the largest, and the
  recommended step the smallest positive one, so a step any hook rejects is redone for all
  (Exudyn then calls every pre-step hook again for the shorter step);
- next step (after a post-Newton that every hook accepts, error 0): the smallest size the
  `next_step` hooks give is the solver's next step (`bind` gives the solver).
This module is the one place that calls SetPreStepUserFunction / SetPostNewtonUserFunction."""
from __future__ import annotations

from typing import Callable, Iterable


class StepHooks:
    """The hooks of one model; `install` puts the composed functions into Exudyn's slots."""

    def __init__(self):
        self.pre_step: list[Callable] = []
        self.post_newton: list[Callable] = []
        self.next_step: list[Callable] = []
        self.solver = None

    def add(self, attachment) -> None:
        """Register the hooks of an Attachment (a connection's or a drive's)."""
        self.pre_step.extend(attachment.pre_step)
        self.post_newton.extend(attachment.post_newton)
        self.next_step.extend(attachment.next_step)

    def bind(self, solver) -> None:
        """The solver whose next step the `next_step` hooks set."""
        self.solver = solver

    def run_pre_step(self, mbs, t) -> bool:
        for hook in self.pre_step:      # stops at the first False
            if not hook(mbs, t):
                return False
        return True

    def run_post_newton(self, mbs, t) -> list[float]:
        result = combine_post_newton(hook(mbs, t) for hook in self.post_newton)
        if self.next_step and result[0] == 0.0:
            it = self.solver.it
            it.currentStepSize = min(hook(it.maxStepSize) for hook in self.next_step)
        return result

    def install(self, mbs) -> None:
        """Set Exudyn's slots; a model without hooks gets none (no Python runs per step)."""
        if self.pre_step:
            mbs.SetPreStepUserFunction(self.run_pre_step)
        if self.post_newton:
            mbs.SetPostNewtonUserFunction(self.run_post_newton)


def combine_post_newton(results: Iterable) -> list[float]:
    """[largest error, smallest positive recommended step or -1] of (error, step) pairs."""
    error, recommended = 0.0, -1.0
    for hook_error, hook_step in results:
        error = max(error, hook_error)
        if hook_step > 0.0 and (recommended <= 0.0 or hook_step < recommended):
            recommended = hook_step
    return [error, recommended]
