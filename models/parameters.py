"""Every number of the model, once, with its unit and where it comes from.

Sources: "Table 1/2" and "Sec. x" refer to Bai, Deng & Pan, Aerospace 2025, 12, 497;
"NOTES §x" to ../shared/paper/MODEL-NOTES.md (defaults where the paper is silent).
Values are SI unless the unit says otherwise; a paper value given in other units is
converted here and its printed form kept in the source.
"""
from __future__ import annotations

import difflib
from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping


@dataclass(frozen=True)
class Parameter:
    name: str
    value: object
    unit: str
    source: str
    choices: tuple = ()  # for text parameters: the admissible values


def _p(name, value, unit, source, choices=()):
    return Parameter(name, value, unit, source, tuple(choices))


_DEFINITIONS = (
    # --- Table 1: spacecraft body (rigid); inertia about its own centroid, body axes.
    _p("bus_mass", 2000.0, "kg", "Table 1"),
    _p("bus_centroid", (0.1, 0.2, 0.3), "m", "Table 1"),
    _p("bus_inertia", (1000.0, 800.0, 600.0), "kg m^2", "Table 1 (Ixx, Iyy, Izz about its centroid)"),
    # --- Table 1: solar panel (flexible). A uniform plate 3 m x 1.5 m from the body's
    # y-z plane along +x; Table 1's inertia then holds about the satellite origin (NOTES §4.5).
    _p("panel_mass", 41.4, "kg", "Table 1"),
    _p("panel_centroid_check", (1.5, 0.0, 0.0), "m", "Table 1 (check value; follows from the geometry)"),
    _p("panel_inertia_check", (7.77, 124.21, 131.97), "kg m^2",
       "Table 1 (check value, about the satellite origin: NOTES §4.5)"),
    _p("panel_length", 3.0, "m", "NOTES §4.5 default (3 m reading of Table 1)"),
    _p("panel_width", 1.5, "m", "NOTES §4.5 (fits Table 1's Ixx)"),
    _p("panel_density", 2700.0, "kg/m^3", "NOTES §4.5 choice: solid aluminium plate"),
    _p("panel_youngs_modulus", 70e9, "Pa", "NOTES §4.5 choice: aluminium"),
    _p("panel_poisson_ratio", 0.33, "-", "NOTES §4.5 choice: aluminium"),
    _p("panel_mesh_size", 0.1, "m",
       "choice: netgen maxh, one prism layer split to tets; first frequency +1.1 % over the "
       "Kirchhoff plate (Ritz, tests/test_panel.py); mesh study +2.3 % at 0.15 m, +0.57 % at 0.07 m"),
    _p("panel_mode_count", 6, "-", "choice: Craig-Bampton fixed-interface modes kept"),
    _p("panel_stiffness_damping", 0.0, "s", "choice: stiffness-proportional damping (paper silent)"),
    _p("panel_model", "ffrf", "-", "choice: flexible FFRF panel, or rigid for checks",
       choices=("ffrf", "rigid")),
    # --- Table 1: camera (rigid).
    _p("camera_mass", 30.0, "kg", "Table 1"),
    _p("camera_centroid", (0.0, 0.0, 2.2), "m", "Table 1"),
    _p("camera_inertia", (10.0, 10.0, 10.0), "kg m^2", "Table 1 (about its centroid)"),
    # --- Bearing geometry (NOTES §4.3, calibrated on the sinusoidal maneuver): axis = body z
    # through x = y = 0, two radial bearings `bearing_span` apart centred at `bearing_center_z`.
    _p("bearing_center_z", 1.95, "m", "NOTES §4.3 default (fitted)"),
    _p("bearing_span", 0.100, "m", "NOTES §4.3 default (fitted)"),
    # --- Table 2 and Sec. 4.2: magnetic bearing coefficients and PD gains.
    _p("mag_ks_radial", 339.44e3, "N/m", "Table 2 (k_x = k_y = 339.44 N/mm)"),
    _p("mag_ks_axial", 183.8e3, "N/m", "Table 2 (k_z = 183.8 N/mm)"),
    _p("mag_ki_radial", 456.57, "N/A", "Table 2 (k_ix = k_iy)"),
    _p("mag_ki_axial", 455.151, "N/A", "Table 2 (k_iz)"),
    _p("mag_kp_radial", 750.0, "A/m", "Sec. 4.2 K_PR = 0.75, read as A/mm (NOTES §4.1)"),
    _p("mag_kd_radial", 0.33, "A s/m", "Sec. 4.2 K_DR = 0.00033, read as A s/mm (NOTES §4.1)"),
    _p("mag_kp_axial", 800.0, "A/m", "Sec. 4.2 K_PA = 0.8, read as A/mm (NOTES §4.1)"),
    _p("mag_kd_axial", 0.65, "A s/m", "Sec. 4.2 K_DA = 0.00065, read as A s/mm (NOTES §4.1)"),
    _p("mag_sign", "paper", "-",
       "NOTES §4.2: 'paper' (Eq. 8, k_s restoring) or 'physical' (k_s destabilising)",
       choices=("paper", "physical")),
    _p("mag_air_gap", 0.5e-3, "m", "NOTES §4.10 choice: nominal air gap; larger excursions are flagged"),
    # --- Initial state (Sec. 4.2, NOTES §4.8).
    _p("bus_initial_angular_velocity", (0.1, 0.1, 0.1), "rad/s", "Sec. 4.2"),
    _p("camera_initial_state", "at_rest", "-",
       "Sec. 4.2 / NOTES §4.8: 'at_rest' (paper) or 'co_moving' (softer start); "
       "the ideal joint always starts co-moving", choices=("at_rest", "co_moving")),
    # --- Cases.
    _p("free_duration", 10.0, "s", "Sec. 4.2 (free-floating case)"),
    # --- Solver (generalized-alpha with Euler parameters everywhere: NOTES §5).
    _p("step_size", 1e-3, "s", "choice: generalized-alpha step (see README, convergence)"),
    _p("spectral_radius", 0.9, "-", "choice: generalized-alpha numerical damping at infinity"),
    _p("newton_relative_tolerance", 1e-10, "-", "choice: momentum conserved to 1e-10 (ideal joint)"),
    _p("newton_absolute_tolerance", 1e-8, "-", "choice: with the relative one, momentum to 1e-10"),
    _p("output_period", 1e-2, "s", "choice: sensor sampling period"),
)

PARAMETERS: Mapping[str, Parameter] = MappingProxyType({p.name: p for p in _DEFINITIONS})


class ParameterError(ValueError):
    """A parameter name or value a user gave is not usable; the message says how to fix it."""


def _convert(parameter: Parameter, text: str):
    default = parameter.value
    try:
        if isinstance(default, tuple):
            items = [float(v) for v in text.replace("(", "").replace(")", "").split(",")]
            if len(items) != len(default):
                raise ValueError
            return tuple(items)
        if isinstance(default, bool):
            return {"true": True, "false": False}[text.lower()]
        if isinstance(default, int):
            return int(text)
        if isinstance(default, float):
            return float(text)
    except (ValueError, KeyError):
        shape = f"{len(default)} comma-separated numbers" if isinstance(default, tuple) else type(default).__name__
        raise ParameterError(f"--set {parameter.name}={text}: expected {shape} in {parameter.unit}") from None
    if parameter.choices and text not in parameter.choices:
        raise ParameterError(f"--set {parameter.name}={text}: choose one of {', '.join(parameter.choices)}")
    return text


def _unknown(name: str) -> ParameterError:
    near = difflib.get_close_matches(name, PARAMETERS, n=1)
    hint = f"; did you mean '{near[0]}'?" if near else "; 'python -m runs params' lists them"
    return ParameterError(f"unknown parameter '{name}'{hint}")


def parse_assignments(assignments) -> dict:
    """Turn ["NAME=VALUE", ...] (the CLI's --set) into typed overrides."""
    overrides = {}
    for item in assignments or ():
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep:
            raise ParameterError(f"--set {item}: write NAME=VALUE")
        if name not in PARAMETERS:
            raise _unknown(name)
        overrides[name] = _convert(PARAMETERS[name], text.strip())
    return overrides


def resolve(overrides: Mapping | None = None) -> Mapping:
    """All parameter values, the defaults replaced by `overrides` (name -> typed value)."""
    values = {name: p.value for name, p in PARAMETERS.items()}
    for name, value in (overrides or {}).items():
        if name not in PARAMETERS:
            raise _unknown(name)
        values[name] = value
    return MappingProxyType(values)
