"""The maneuver and flywheel cases: the drive does what it says, published numbers of the
deterministic (magnetic) runs, converged summaries of the chaotic (clearance) runs, and
regression of key metrics. Durations are shortened where a test says so."""
import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from models.maneuvers import profile
from models.paper_results import PAPER_RESULTS
from models.parameters import resolve
from models.satellite import bus_inertia, camera_inertia, rigid_panel_inertia
from runs.core.cases import CASES
from runs.core.simulate import run

pytestmark = pytest.mark.slow      # full-length runs of 12-40 s simulated time

PARAMS = resolve()
REGRESSION = json.loads((Path(__file__).parent / "data" / "case_regression.json").read_text())


def paper(case, connection, metric):
    return next(r.value for r in PAPER_RESULTS if (r.case, r.connection, r.metric) == (case, connection, metric))


def assert_regression(case, connection, metrics):
    """The stored metrics of a run with the default parameters, each within its tolerance: the
    power of ten at least 100x the largest change measured under round-off (the panel and run
    under OPENBLAS_CORETYPE=Prescott, the run under exudynCPPfast, initial rates or flywheel
    speed scaled by 1 + 1e-15). Flywheel, largest error: 1.4e-9. flywheel_spin, largest and
    final error: 1.9e-10 and 1.6e-9."""
    for name, stored in REGRESSION[case][connection].items():
        assert metrics[name] == pytest.approx(stored["value"], rel=stored["rel"]), name


def shortened(name, duration):
    return dataclasses.replace(CASES[name], duration=lambda params: duration)


@pytest.mark.parametrize("name", ["sinusoidal", "polynomial"])
def test_ideal_joint_follows_the_maneuver(name):
    """The bus attitude is θ(t) about x (prescribed exactly), and the ideal joint keeps the
    camera's axis on the bus's: zero attitude error."""
    result = run(CASES[name], "ideal", PARAMS)
    attitude = result.sensor_data["bus_attitude"]
    expected = np.degrees(profile(name, PARAMS, vectorized=True)(attitude[:, 0])[0])
    assert np.max(np.abs(attitude[:, 1] - expected)) < 1e-9
    assert np.max(np.abs(attitude[:, 2:4])) < 1e-9
    assert result.metrics["camera_attitude_error_max_deg"] < 1e-10


@pytest.mark.parametrize("name, tolerance", [("sinusoidal", 0.03), ("polynomial", 0.03)])
def test_magnetic_maneuver_error_against_the_paper(name, tolerance):
    """The magnetic bearing is deterministic: its largest camera error reproduces the paper's
    (6.06e-4 and 4.98e-4 deg) within 3 % with the calibrated geometry (docs/interpretations.md, 3; the
    quintic number is a prediction, not a fit), and far below the mechanical bound 2c/L."""
    result = run(CASES[name], "magnetic", PARAMS)
    error = result.metrics["camera_attitude_error_max_deg"]
    assert error == pytest.approx(paper(name, "magnetic", "camera_attitude_error_max_deg"), rel=tolerance)
    assert result.metrics["camera_attitude_error_final_deg"] < 0.05 * error   # settles after the maneuver


def test_clearance_maneuver_reaches_the_geometric_tilt():
    """Sinusoidal maneuver, first 12 s (the chaotic impacts are compared through summaries):
    the journal is pressed against both support planes, so the largest tilt is 2c/L plus the
    penetration (paper: 0.114 deg), and there are impacts."""
    result = run(shortened("sinusoidal", 12.0), "clearance", PARAMS)
    c, span = PARAMS["clearance_radial"], PARAMS["bearing_span"]
    bound = math.degrees(math.atan((2 * c + 2 * result.metrics["penetration_max_m"]) / span))
    error = result.metrics["camera_attitude_error_max_deg"]
    assert 0.99 * math.degrees(2 * c / span) <= error <= bound
    assert error == pytest.approx(paper("sinusoidal", "clearance", "camera_attitude_error_max_deg"), rel=0.03)
    assert result.metrics["contact_events_total"] > 10


def test_flywheel_as_stated_is_tiny():
    """docs/interpretations.md, 9: the torque of Eq. (14) never closes the clearance, and the magnetic
    tilt stays near 1e-6 deg (regression values: tests/data/case_regression.json), far below the
    paper's 4e-3."""
    clearance = run(CASES["flywheel"], "clearance", PARAMS)
    magnetic = run(CASES["flywheel"], "magnetic", PARAMS)
    assert clearance.metrics["contact_events_total"] == 0
    assert_regression("flywheel", "magnetic", magnetic.metrics)
    # the bus answers the torque A (cos Ωt, sin Ωt, 0), switched on at t = 0, like the rigid
    # satellite: ω = (A/Ω) J⁻¹ (sin Ωt, 1 - cos Ωt, 0), about 4e-7 rad/s at most. 15 %: the
    # 100 Hz samples miss up to 10 % of a 33 Hz peak, and the flexible panel takes a little.
    satellite = bus_inertia(PARAMS) + rigid_panel_inertia(PARAMS) + camera_inertia(PARAMS).Translated(
        PARAMS["camera_centroid"])
    speed, omega = PARAMS["flywheel_speed"], magnetic.sensor_data["bus_angular_velocity"]
    phase = np.linspace(0.0, 2 * np.pi, 1001)
    impulse = PARAMS["flywheel_imbalance"] * speed * np.stack([np.sin(phase), 1 - np.cos(phase), 0 * phase])
    expected = np.max(np.abs(np.linalg.solve(satellite.InertiaCOM(), impulse)), axis=1)
    measured = np.max(np.abs(omega[:, 1:4]), axis=0)
    assert measured[:2] == pytest.approx(expected[:2], rel=0.15)


def test_flywheel_with_initial_spin_matches_the_paper():
    """The variant of docs/interpretations.md, 9 (free case's spin, camera co-moving): the magnetic tilt rings
    down from the paper's 4e-3 deg towards its 1e-3 (regression values: tests/data/case_regression.json)."""
    result = run(CASES["flywheel_spin"], "magnetic", PARAMS)
    assert result.metrics["camera_attitude_error_max_deg"] == pytest.approx(
        paper("flywheel", "magnetic", "camera_attitude_error_max_deg"), rel=0.05)
    assert_regression("flywheel_spin", "magnetic", result.metrics)
