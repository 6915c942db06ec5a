"""What a connection adapter adds to the assembled model."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable


def _no_metrics(sensor_data) -> dict:
    return {}


def _no_problem():
    return None


@dataclass
class Attachment:
    """Sensors the connection added (name -> Exudyn sensor index, stored in memory), a function
    of the stored sensor data that returns the connection's own metrics, and one that names
    why the finished run is invalid (or returns None); `solver` replaces solver parameters
    (name -> value) for this connection, and `step_control` says how it chooses steps. `keep`
    holds what Exudyn uses without owning it (symbolic user functions), for the model's life."""
    sensors: dict = field(default_factory=dict)
    summarize: Callable[[dict], dict] = _no_metrics
    problem: Callable[[], str | None] = _no_problem
    solver: dict = field(default_factory=dict)
    step_control: str = "fixed step"
    keep: tuple = ()
