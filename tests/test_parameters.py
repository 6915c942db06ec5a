"""Parameter overrides: typed, checked, with helpful messages."""
import pytest

from models.parameters import PARAMETERS, ParameterError, parse_assignments, resolve


def test_every_parameter_has_unit_and_source():
    for p in PARAMETERS.values():
        assert p.unit and p.source, p.name


def test_typed_overrides():
    overrides = parse_assignments(["bus_mass=1500", "bus_initial_angular_velocity=0,0,0.2",
                                   "mag_sign=physical", "panel_mode_count=4"])
    params = resolve(overrides)
    assert params["bus_mass"] == 1500.0
    assert params["bus_initial_angular_velocity"] == (0.0, 0.0, 0.2)
    assert params["mag_sign"] == "physical"
    assert params["panel_mode_count"] == 4


@pytest.mark.parametrize("text, message", [
    ("bus_mas=1", "did you mean 'bus_mass'"),
    ("bus_mass", "NAME=VALUE"),
    ("bus_mass=heavy", "expected float"),
    ("bus_centroid=1,2", "3 comma-separated numbers"),
    ("mag_sign=sideways", "choose one of paper, physical"),
])
def test_bad_overrides_name_the_problem(text, message):
    with pytest.raises(ParameterError, match=message):
        parse_assignments([text])
