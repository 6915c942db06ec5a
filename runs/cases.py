"""The paper's cases: each is data (duration, description) plus an optional driver hook that
adds loads or prescribed motion to the assembled satellite."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable


@dataclass(frozen=True)
class Case:
    name: str
    description: str
    paper_reference: str
    duration_parameter: str                    # parameter holding the simulated time [s]
    drive: Callable | None = None              # drive(mbs, bodies, params): loads, prescribed motion


CASES = {
    "free": Case(
        name="free",
        description="free-floating satellite, bus spinning at (0.1, 0.1, 0.1) rad/s, no external load",
        paper_reference="Sec. 4.2, Fig. 6",
        duration_parameter="free_duration",
    ),
}
