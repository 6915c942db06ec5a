"""What a sweep is: its axes (parsed from --vary NAME=SPEC or a [sweep] table of a parameter
file) and the Sweep, a grid of runs of one case with one connection."""
from __future__ import annotations

import difflib
import itertools
import json
import math
import tomllib
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from models.parameters import PARAMETERS, ParameterError, check_names, parse_table

DEFAULT_METRIC = "camera_attitude_error_max_deg"
_AXIS_FORMS = "write NAME=START:STOP:N, NAME=START:STOP:N:log or NAME=V1,V2,..."


class SweepError(ValueError):
    """The sweep cannot run as asked; the message says what to do (one line, exit code 2)."""


@dataclass(frozen=True)
class Axis:
    """One swept parameter and its values in grid order; `log`: geometric spacing."""
    name: str
    values: tuple
    log: bool = False


def _number(value, where: str) -> float:
    try:
        number = float(value) if not isinstance(value, bool) else math.nan
    except (TypeError, ValueError):
        number = math.nan
    if not math.isfinite(number):
        raise ParameterError(f"{where}: '{value}' is not a finite number; {_AXIS_FORMS}")
    return number


def parse_axis(name: str, spec, where: str) -> Axis:
    """The axis NAME = `spec`: 'START:STOP:N' (N values, linear), 'START:STOP:N:log'
    (geometric) or a list of values ('V1,V2,...' or a TOML array)."""
    check_names([name], f"{where}: ")
    default = PARAMETERS[name].value
    if type(default) not in (int, float):
        raise ParameterError(f"{where}: {name} is not a number ({PARAMETERS[name].unit}, default "
                             f"{default!r}); sweep numbers only and run one sweep per value of {name}")
    log = False
    if isinstance(spec, str) and ":" in spec:
        parts = [part.strip() for part in spec.split(":")]
        log = parts[3:] == ["log"]
        if len(parts) not in (3, 4) or (len(parts) == 4 and not log):
            raise ParameterError(f"{where}: {_AXIS_FORMS}")
        start, stop = (_number(part, where) for part in parts[:2])
        if not parts[2].isdigit() or int(parts[2]) < 1:
            raise ParameterError(f"{where}: N = '{parts[2]}' must be a whole number >= 1")
        if log and not (start > 0 and stop > 0):
            raise ParameterError(f"{where}: a log axis needs START > 0 and STOP > 0")
        values = (np.geomspace if log else np.linspace)(start, stop, int(parts[2])).tolist()
    else:
        items = spec.split(",") if isinstance(spec, str) else spec
        values = [_number(item, where) for item in (items if isinstance(items, list) else [items])]
    if not values:
        raise ParameterError(f"{where}: no values; {_AXIS_FORMS}")
    if isinstance(default, int):
        if any(v != round(v) for v in values):
            raise ParameterError(f"{where}: {name} is a whole number; these values are not: "
                                 f"{', '.join(f'{v:g}' for v in values if v != round(v))}")
        values = [int(round(v)) for v in values]
    return Axis(name, tuple(values), log)


def parse_axes(items, where: str = "--vary") -> list[Axis]:
    """Axes from ['NAME=SPEC', ...] (the CLI's --vary), in the order given: the first varies
    slowest in the grid."""
    axes = []
    for item in items:
        name, sep, spec = item.partition("=")
        if not sep:
            raise ParameterError(f"{where} {item}: {_AXIS_FORMS}")
        axes.append(parse_axis(name.strip(), spec.strip(), f"{where} {item}"))
    return axes


_FILE_KEYS = {"case": str, "connection": str, "vary": dict, "workers": int, "out": str, "metric": str}


def parse_file(text: str, source: str) -> tuple[dict, dict]:
    """A parameter file (--params) that may hold a [sweep] table of case, connection, workers,
    out, metric and [sweep.vary] NAME = "START:STOP:N[:log]" or [V1, V2, ...]: (parameter
    overrides, sweep options with `vary` as axes)."""
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ParameterError(f"{source}: malformed TOML: {error}") from None
    options = document.pop("sweep", {})
    if not isinstance(options, dict):
        raise ParameterError(f"{source}: sweep = {options!r}: write the sweep as a table, [sweep]")
    problems = []
    for key, value in options.items():
        kind = _FILE_KEYS.get(key)
        if kind is None:
            near = difflib.get_close_matches(key, _FILE_KEYS, n=1)
            problems.append(f"{source}: [sweep] {key}: unknown key" + (f"; did you mean '{near[0]}'?" if near
                            else f"; the keys are {', '.join(_FILE_KEYS)}"))
        elif not isinstance(value, kind) or isinstance(value, bool):
            expected = "a table" if kind is dict else kind.__name__
            problems.append(f"{source}: [sweep] {key} = {value!r}: expected {expected}")
    if problems:
        raise ParameterError("\n".join(problems))
    axes = [parse_axis(name, spec, f"{source}: [sweep.vary] {name}") for name, spec in options.get("vary", {}).items()]
    return parse_table(document, source), {**options, "vary": axes}


@dataclass(frozen=True)
class Sweep:
    """A grid of runs: every combination of the axes' values (the first axis slowest), each
    point one run of `case` with `connection` and `params` with the point's values."""
    case: str
    connection: str
    axes: tuple
    params: Mapping          # every parameter's value; a swept one's is replaced per point
    metric: str = DEFAULT_METRIC

    def __post_init__(self):
        names = [axis.name for axis in self.axes]
        if not names:
            raise SweepError("a sweep needs at least one --vary NAME=START:STOP:N")
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise SweepError(f"--vary names {', '.join(twice)} more than once")

    @property
    def size(self) -> int:
        return math.prod(len(axis.values) for axis in self.axes)

    def identity(self) -> dict:
        """What makes two sweeps the same grid of runs (kept in sweep.json, checked by --resume):
        case, connection, axes, parameters, and the model code and library versions."""
        from runs.core.outputs import code_hash, run_key

        return json.loads(json.dumps({
            "case": self.case, "connection": self.connection,
            "axes": [{"name": a.name, "values": list(a.values), "log": a.log} for a in self.axes],
            "parameters": dict(self.params),
            "code": {"code_sha256": code_hash(), "versions": run_key(self.params)["versions"]}}))

    def variation(self) -> dict:
        """ParameterVariation's `parameters`: each axis's values."""
        return {axis.name: list(axis.values) for axis in self.axes}

    def point_values(self) -> "AxisValues":
        return AxisValues(tuple(axis.name for axis in self.axes))

    def point_overrides(self):
        """Each point's parameter overrides, in grid order (the first axis slowest)."""
        names = [axis.name for axis in self.axes]
        grid = itertools.product(*(axis.values for axis in self.axes))
        return (dict(zip(names, values, strict=True)) for values in grid)


@dataclass(frozen=True)
class AxisValues:
    """A grid point's own table columns and parameter overrides: its axis values (picklable: it
    travels to the pool workers and MPI ranks with the job)."""
    names: tuple

    def __call__(self, point: dict) -> tuple[dict, dict, str]:
        values = {name: point[name] for name in self.names}
        return values, values, ", ".join(f"{name} = {value:g}" for name, value in values.items())
