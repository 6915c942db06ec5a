"""Input checks that need no simulation: physical ranges, magnetic stability, parameter files,
what a run can be (runs.core.specification), checked once per run."""
import dataclasses
import math
import re

import pytest

from conftest import SHORT, assert_refused, runs
from joints import CONNECTIONS
from joints.magnetic_law import stability_problems
from models.parameters import (PARAMETERS, ParameterError, parse_assignments, parse_toml, resolve,
                               to_toml, validate)
from runs.core.cases import CASES
from runs.core.specification import MAX_STEPS, specify


def test_defaults_are_valid():
    assert validate(resolve()) == []


@pytest.mark.parametrize("name, value, message", [
    ("bus_mass", 0.0, "bus_mass = 0 kg: must be > 0"),
    ("camera_mass", -30.0, "camera_mass = -30 kg: must be > 0"),
    ("bus_inertia", (1000.0, 0.0, 600.0), "bus_inertia = (1000, 0, 600) kg m^2: each component must be > 0"),
    ("camera_inertia", (1.0, 1.0, 10.0),
     "camera_inertia = (1, 1, 10) kg m^2: Izz = 10 exceeds the sum of the other two moments (2)"),
    ("clearance_radial", 0.0, "clearance_radial = 0 m: must be > 0 (the bearing radius"),
    ("clearance_axial", -1e-4, "clearance_axial = -0.0001 m: must be > 0"),
    ("journal_radius", 0.0, "journal_radius = 0 m: must be > 0"),
    ("contact_youngs_modulus", 0.0, "contact_youngs_modulus = 0 Pa: must be > 0"),
    ("restitution", 0.0, "restitution = 0: must be in (0, 1]"),
    ("restitution", 1.5, "restitution = 1.5: must be in (0, 1]"),
    ("step_size", 0.0, "step_size = 0 s: must be > 0"),
    ("free_duration", -1.0, "free_duration = -1 s: must be > 0"),
    ("spectral_radius", 1.5, "spectral_radius = 1.5: must be in [0, 1]"),
    ("bus_centroid", (math.nan, 0.0, 0.0), "bus_centroid = (nan, 0, 0) m: each component must be a finite number"),
])
def test_non_physical_value_is_refused(name, value, message):
    with pytest.raises(ParameterError) as refused:
        resolve({name: value})
    assert str(refused.value).startswith(message)


def test_boundary_values_are_accepted():
    """e = 1 (elastic impact) and a flat body (Izz = Ixx + Iyy) are physical."""
    assert validate(resolve({"restitution": 1.0, "camera_inertia": (1.0, 2.0, 3.0)})) == []


def test_every_problem_gets_its_own_line():
    with pytest.raises(ParameterError) as refused:
        resolve({"bus_mass": -1.0, "step_size": 0.0, "bus_mas": 1.0})
    assert str(refused.value) == "unknown parameter 'bus_mas'; did you mean 'bus_mass'?"
    with pytest.raises(ParameterError) as refused:
        resolve({"bus_mass": -1.0, "step_size": 0.0})
    assert len(str(refused.value).splitlines()) == 2


def test_set_reports_every_bad_assignment():
    with pytest.raises(ParameterError) as refused:
        parse_assignments(["bus_mass=heavy", "panel_mode_count=2.5", "mag_sign=up"])
    assert str(refused.value).splitlines() == [
        "--set bus_mass=heavy: expected float in kg",
        "--set panel_mode_count=2.5: expected int",
        "--set mag_sign=up: choose one of paper, physical"]


def test_magnetic_gains_stable_by_default_under_both_signs():
    assert stability_problems(resolve()) == []
    assert stability_problems(resolve({"mag_sign": "physical"})) == []


@pytest.mark.parametrize("overrides, message", [
    ({"mag_sign": "physical", "mag_kp_radial": 700.0},
     "radial bearing unstable with mag_sign = physical: closed-loop stiffness 2 k_i K_P - 2 k_s = -3.968e+04 N/m "
     "must be > 0; needs mag_kp_radial > 743.457 A/m"),
    ({"mag_sign": "physical", "mag_kp_axial": 400.0},
     "axial bearing unstable with mag_sign = physical: closed-loop stiffness"),
])
def test_unstable_magnetic_gains_are_named(overrides, message):
    problems = stability_problems(resolve(overrides))
    assert len(problems) == 1 and message in problems[0]


def test_negative_damping_is_named_unstable():
    """resolve() refuses a negative gain; the stability check still names one (a sweep or a
    caller that builds its own parameter mapping can reach it)."""
    problems = stability_problems({**resolve(), "mag_kd_radial": -0.1})
    assert len(problems) == 1 and "radial bearing unstable with mag_sign = paper: closed-loop damping" in problems[0]


def test_parameter_file_round_trip():
    changed = resolve({"bus_mass": 1000 * (0.1 + 0.2), "bus_centroid": (1e-17, -2.5, 3.0), "panel_mode_count": 4,
                       "mag_sign": "physical"})
    for params in (resolve(), changed):
        text = to_toml(params)
        assert resolve(parse_toml(text, "p.toml")) == params
    lines = [line for line in to_toml(resolve()).splitlines() if not line.startswith("#")]
    assert [line.split(" = ")[0] for line in lines] == list(PARAMETERS)
    assert "bus_mass = 2000.0  # [kg] Table 1" in lines
    assert "bus_mass = 300.00000000000006  # [kg] Table 1; default 2000.0" in to_toml(changed)


@pytest.mark.parametrize("text, message", [
    ("bus_mass = 1500\nstep_size = \n", "p.toml: malformed TOML: Invalid value (at line 2, column 13)"),
    ("bus_mass = 'heavy'\n", "p.toml: bus_mass = 'heavy': expected float in kg"),
    ("bus_centroid = [1, 2]\n", "p.toml: bus_centroid = [1, 2]: expected an array of 3 numbers in m"),
    ("panel_mode_count = 2.5\n", "p.toml: panel_mode_count = 2.5: expected int"),
    ("bus_mass = true\n", "p.toml: bus_mass = True: expected float in kg"),
    ("mag_sign = 'up'\n", "p.toml: mag_sign = 'up': choose one of paper, physical"),
    ("bus_mas = 1.0\n", "p.toml: unknown parameter 'bus_mas'; did you mean 'bus_mass'?"),
    ("[solver]\nstep_size = 1e-4\n", "p.toml: [solver] is a table"),
])
def test_bad_parameter_file_names_the_problem(text, message):
    with pytest.raises(ParameterError) as refused:
        parse_toml(text, "p.toml")
    assert str(refused.value).startswith(message)


def test_parameter_file_types():
    """TOML integers are taken for floats, arrays for tuples; the values then validate."""
    overrides = parse_toml("bus_mass = 1500\nbus_centroid = [0, 0, 1]\npanel_model = 'rigid'\n", "p.toml")
    assert overrides == {"bus_mass": 1500.0, "bus_centroid": (0.0, 0.0, 1.0), "panel_model": "rigid"}
    assert isinstance(overrides["bus_mass"], float)


# Inputs a new user tried that used to start (or run to the end): each is one line before the solve.
REFUSED_BEFORE_THE_SOLVE = [
    ({"free_duration": 1e7}, "the free case's 1e+07 s at step_size = 0.001 s is 1e+10 steps"),
    ({"camera_static_unbalance": 1e6}, "puts the 30 kg camera's centroid 3.33e+04 m off its axis, beyond the "
                                       "bearing's journal"),
    ({"mag_controller": "digital", "mag_sensor_noise": 1e3}, "mag_sensor_noise = 1000 m: must be <= a tenth of "
                                                              "mag_air_gap"),
    ({"bus_mass": 1e-12}, "bus_mass = 1e-12 kg: must be >= camera_mass = 30 kg"),
]


def _run_refusal(overrides) -> str:
    with pytest.raises(ParameterError) as refused:
        specify(CASES["free"], "magnetic", resolve(overrides))
    return str(refused.value)


@pytest.mark.parametrize("overrides, message", REFUSED_BEFORE_THE_SOLVE)
def test_impossible_runs_are_refused_in_one_line(overrides, message):
    refusal = _run_refusal(overrides)
    assert message in refusal and len(refusal.splitlines()) == 1


@pytest.mark.slow
@pytest.mark.parametrize("overrides, message", REFUSED_BEFORE_THE_SOLVE)
def test_impossible_runs_are_refused_by_the_command_line(overrides, message):
    assert_refused(runs("free", "--connection", "magnetic", *(a for name, value in overrides.items()
                                                             for a in ("--set", f"{name}={value}"))), message)


def test_the_longest_run_is_below_what_exudyn_can_count():
    """Exudyn holds numberOfSteps in 32 bits: beyond 2^31 - 1 the step size wraps negative and
    the solver runs backwards (the 'stopped at t = -0.92 s' of a 1e7 s run)."""
    assert MAX_STEPS < 2**31 - 1
    step = PARAMETERS["step_size"].value
    assert "steps" not in " ".join(validate(resolve({"free_duration": MAX_STEPS * step})))
    specify(CASES["free"], "ideal", resolve({"free_duration": MAX_STEPS * step}))
    assert "1.01e+08 steps" in _run_refusal({"free_duration": 1.01 * MAX_STEPS * step})


@pytest.mark.parametrize("overrides, message", [
    ({"bus_inertia": (1e7, 1e7, 1e7)}, "puts its mass 86.6 m from its centroid on average"),
    ({"camera_inertia": (1e-6, 1e-6, 1e-6)}, "less than a ball of osmium, the densest material, has (0.0528 m)"),
    ({"camera_static_unbalance": 30 * 25e-3}, "beyond the bearing's journal"),
    ({"mag_sensor_noise": 0.11 * 0.5e-3}, "mag_sensor_noise"),
])
def test_bodies_a_satellite_cannot_have_are_refused(overrides, message):
    with pytest.raises(ParameterError, match=re.escape(message)):
        resolve(overrides)


def test_the_satellites_in_use_are_accepted():
    """The Table 1 satellite, the tests' immovable bus (1e9 kg, conftest.HEAVY_BUS) and sensor
    noise at a tenth of the air gap are bodies and sensors that can be."""
    assert validate(resolve({"bus_mass": 1e9, "bus_inertia": (1e12, 1e12, 1e12),
                             "mag_sensor_noise": 0.1 * 0.5e-3, "camera_static_unbalance": 0.99 * 30 * 25e-3})) == []


@pytest.mark.filterwarnings("ignore:magnetic rotor excursion")
def test_a_run_is_checked_once(monkeypatch, tmp_path):
    """The connection's parameter checks run once per run, whether it runs in memory or into
    a run folder (they used to run again inside attach, which called them by their module name)."""
    import joints.magnetic
    from runs.api import run_case

    calls = []
    magnetic = CONNECTIONS["magnetic"]

    def counted(params):
        calls.append(1)
        return magnetic.parameter_problems(params)

    monkeypatch.setitem(CONNECTIONS, "magnetic", dataclasses.replace(magnetic, parameter_problems=counted))
    monkeypatch.setattr(joints.magnetic, "parameter_problems", counted)
    run_case("free", "magnetic", **SHORT)
    assert len(calls) == 1
    run_case("free", "magnetic", out=tmp_path, plots=False, **SHORT)
    assert len(calls) == 2
