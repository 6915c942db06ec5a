"""Pointing indices and jitter spectra of whole runs (runs/analysis/metrics.py pointing_summary):
computed over the analysis window from the stored tilt, zero for the ideal joint, the spectrum
plot in the run folder, and a window that does not fit refused before anything runs."""
import json

import numpy as np
import pytest

from models.parameters import ParameterError, resolve
from runs.analysis.pointing import pointing_metrics, pointing_problems
from runs.analysis.spectra import jitter_metrics, jitter_spectrum
from runs.api import run_case
from runs.core.cases import CASES
from runs.core.outputs import load_sensor
from runs.sweeps.engine import evaluate

SHORT = {"free_duration": 2.0, "panel_model": "rigid"}


@pytest.mark.filterwarnings("ignore:magnetic rotor excursion")
def test_summary_indices_are_those_of_the_stored_tilt_after_the_window_start(tmp_path):
    result = run_case("free", "magnetic", out=tmp_path, pointing_requirement_rpe_arcsec=100.0, **SHORT)
    folder = tmp_path / "free" / "magnetic"
    summary = json.loads((folder / "summary.json").read_text())["metrics"]
    error = load_sensor(folder, "camera_attitude_error")
    quiet = error[:, 0] >= 1.0                    # the free case's analysis window: after 1 s
    assert np.count_nonzero(quiet) == 101
    expected = pointing_metrics(error[quiet, 0], error[quiet, 1:3], 1.0, 10.0)
    expected.update(jitter_metrics(jitter_spectrum(error[quiet, 0], error[quiet, 1:3], 0.25)))
    for name, value in expected.items():                   # the sensor file keeps 12 digits
        assert summary[name] == (None if value is None else pytest.approx(value, rel=1e-9, abs=1e-15)), name
    assert summary["pointing_pde_max_deg"] is None           # 1 s of window: no pair 10 s apart
    assert summary["pointing_rpe_requirement_ratio"] == pytest.approx(summary["pointing_rpe_max_arcsec"] / 100.0)
    assert result.metrics["pointing_ape_max_deg"] >= result.metrics["pointing_rpe_max_deg"] / 2
    assert (folder / "plots" / "jitter_spectrum.png").stat().st_size > 10_000


def test_the_ideal_joint_has_no_pointing_error():
    """Its tilt is round-off (the joint imposes the axis): every index below 1e-9 deg."""
    metrics = run_case("free", "ideal", **SHORT).metrics
    for name in ("pointing_ape_max_deg", "pointing_rpe_max_deg", "jitter_rms_deg"):
        assert 0 <= metrics[name] < 1e-9, name


def test_a_run_that_ends_before_the_window_has_no_indices():
    metrics = run_case("free", "ideal", free_duration=0.2, panel_model="rigid").metrics
    assert not any(name.startswith(("pointing_", "jitter_rms")) for name in metrics)


@pytest.mark.parametrize("overrides, message", [
    ({"free_duration": 1.5}, "pointing_window = 1 s is longer than the analysis window of the free case (0.5 s"),
    ({"pointing_window": 0.001}, "pointing_window = 0.001 s is shorter than the sample interval output_period = "
                                 "0.01 s"),
    ({"free_duration": 2.0, "pointing_extra_windows": (0.5, 2.0)},
     "pointing_extra_windows: 2 s is longer than the analysis window of the free case (1 s"),
])
def test_a_window_that_does_not_fit_is_refused_before_running(overrides, message):
    assert pointing_problems(CASES["free"], resolve(overrides))[0].startswith(message)
    with pytest.raises(ParameterError, match=message.replace("(", r"\(")):
        run_case("free", "ideal", **overrides)
    assert evaluate("free", "ideal", overrides)["status"] == "refused"


def test_maneuver_windows():
    """The maneuver cases' analysis window is the 10 s after the 30 s maneuver: 10 s fits, 10.5 s does not."""
    assert pointing_problems(CASES["polynomial"], resolve({"pointing_window": 10.0})) == []
    assert "analysis window of the polynomial case (10 s, from 30 s" in \
        pointing_problems(CASES["polynomial"], resolve({"pointing_window": 10.5}))[0]


def test_irregular_samples_are_interpolated_onto_the_output_grid():
    """Sensor samples written off the grid (a varying step): a ramp, which linear interpolation
    keeps exactly, gives its closed-form RPE, rate x (Δt - dt) / 2 (tests/test_pointing.py)."""
    from runs.analysis.metrics import analysis_window

    rng, rate, dt = np.random.default_rng(3), 0.02, 1e-3
    times = np.sort(np.r_[0.0, 4.0, rng.uniform(0.0, 4.0, 3000)])
    error = np.c_[times, rate * times, np.zeros_like(times), rate * times]
    grid, tilt = analysis_window(error, 1.0, dt)
    assert grid[0] == times[times >= 1.0][0] and np.allclose(np.diff(grid), dt, rtol=0, atol=1e-12)
    assert np.allclose(tilt[:, 0], rate * grid, rtol=0, atol=1e-15)
    rpe = pointing_metrics(grid, tilt, 1.0, 10.0)["pointing_rpe_max_deg"]
    assert rpe == pytest.approx(rate * (1.0 - dt) / 2, rel=1e-9)
    uniform = np.arange(0, 4001) * dt
    same = analysis_window(np.c_[uniform, uniform, uniform, uniform], 1.0, dt)[0]
    assert np.array_equal(same, uniform[uniform >= 1.0])          # uniform samples are kept as they are


@pytest.mark.slow
def test_extra_windows_add_their_indices():
    """pointing_extra_windows (a list of any length, from --set or a TOML array) adds each
    window's RPE and PDE under a suffixed name, equal to the pure function's for that window;
    the plain names stay pointing_window's."""
    from models.parameters import parse_assignments, parse_toml
    from runs.analysis.pointing import relative_performance_error

    assert parse_assignments(["pointing_extra_windows=0.25,0.5"]) == {"pointing_extra_windows": (0.25, 0.5)}
    assert parse_assignments(["pointing_extra_windows="]) == {"pointing_extra_windows": ()}
    assert parse_toml("pointing_extra_windows = [0.25]", "p.toml") == {"pointing_extra_windows": (0.25,)}
    with pytest.raises(ParameterError, match="pointing_extra_windows = \\(0.5, -1\\) s: each component must be > 0"):
        resolve({"pointing_extra_windows": (0.5, -1.0)})
    plain = run_case("free", "magnetic", free_duration=2.0, panel_model="rigid")
    result = run_case("free", "magnetic", free_duration=2.0, panel_model="rigid", pointing_extra_windows=(0.25, 0.5))
    error = result.sensor_data["camera_attitude_error"]
    quiet = error[error[:, 0] >= 1.0]
    for window, suffix in ((0.25, "_0p25s"), (0.5, "_0p5s")):
        expected = relative_performance_error(quiet[:, 0], quiet[:, 1:3], window).max_deg
        assert result.metrics[f"pointing_rpe_max_deg{suffix}"] == pytest.approx(expected, rel=1e-12)
    assert result.metrics["pointing_rpe_max_deg"] == plain.metrics["pointing_rpe_max_deg"]
    assert "pointing_rpe_max_deg_0p25s" not in plain.metrics
