"""The command line as a user meets it: run folders, summaries, and one-line errors."""
import json
import subprocess
import sys

import imageio.v2 as imageio
import numpy as np
import pytest
from matplotlib.colors import to_rgb

from conftest import ROOT, SHORT_ARGS, assert_refused, runs
from joints import CONNECTIONS


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """The free case's first 0.2 s with every connection, and the comparison plots (3-4 s: the
    tests using it are slow ones)."""
    out = tmp_path_factory.mktemp("results")
    result = runs("free", "--connection", "all", "--out", str(out), *SHORT_ARGS)
    assert result.returncode == 0, result.stderr
    return out


@pytest.mark.slow
@pytest.mark.parametrize("connection", ["ideal", "magnetic"])
def test_run_folder_contents(finished, connection):
    folder = finished / "free" / connection
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["case"] == "free" and summary["connection"] == connection
    assert summary["parameters"]["free_duration"] == 0.2
    assert set(summary["versions"]) >= {"exudyn", "numpy", "python"}
    assert summary["solver"]["steps"] == 200
    for key in ("camera_attitude_error_max_deg", "angular_momentum_drift", "linear_momentum_drift",
                "panel_first_frequency_hz"):
        assert key in summary["metrics"]
    for name in ("bus_angular_velocity", "camera_angular_velocity", "bus_attitude", "camera_attitude_error"):
        data = np.loadtxt(folder / "sensors" / f"{name}.txt", comments="#", delimiter=",")
        assert data.shape == (21, 4) and data[-1, 0] == pytest.approx(0.2)
    assert {p.name for p in (folder / "plots").iterdir()} == {"spacecraft_attitude.png",
                                                              "camera_attitude_error.png"}
    assert not [p for p in folder.parent.iterdir() if "incomplete" in p.name]


@pytest.mark.slow
def test_magnetic_summary_has_bearing_excursion(finished):
    summary = json.loads((finished / "free" / "magnetic" / "summary.json").read_text())
    assert summary["metrics"]["bearing_excursion_max_m"] > 0


def pixels_of(image, color, tolerance=0.1) -> int:
    """Pixels of an RGB(A) image within `tolerance` (0-1 per channel) of a matplotlib colour."""
    rgb = image[..., :3] / 255.0
    return int(np.sum(np.max(np.abs(rgb - np.array(to_rgb(color))), axis=-1) < tolerance))


@pytest.mark.slow
@pytest.mark.parametrize("name, size", [("spacecraft_attitude", (1040, 1300)), ("camera_attitude_error", (520, 1040))])
def test_comparison_plots(finished, name, size):
    """One figure per case with a curve per connection in the connection's colour (its figure
    size at 130 dpi); a single run's figure has none of the other connections' colours. The
    ideal joint's black is also the axes' and the text's, so it is not told apart by colour."""
    image = imageio.imread(finished / "free" / "plots" / f"{name}.png")
    assert image.shape[:2] == size
    coloured = {c: CONNECTIONS[c].style["color"] for c in ("clearance", "magnetic")}
    for connection, color in coloured.items():
        assert pixels_of(image, color) > 300, connection      # seen: 680 to 4200
    single = imageio.imread(finished / "free" / "ideal" / "plots" / f"{name}.png")
    assert all(pixels_of(single, color) == 0 for color in coloured.values())


@pytest.mark.slow
def test_existing_run_is_kept(finished):
    before = (finished / "free" / "ideal" / "summary.json").read_bytes()
    result = runs("free", "--connection", "ideal", "--out", str(finished), *SHORT_ARGS)
    assert result.returncode == 2
    assert "--overwrite" in result.stderr and "Traceback" not in result.stderr
    assert (finished / "free" / "ideal" / "summary.json").read_bytes() == before


@pytest.mark.slow
@pytest.mark.parametrize("args, message", [
    (["free", "--connection", "magnetc"], "unknown connection 'magnetc'"),
    (["free", "--set", "bus_mas=3"], "did you mean 'bus_mass'"),
    (["free", "--set", "bus_mass=heavy"], "bus_mass=heavy"),
])
def test_bad_input_is_one_line(tmp_path, args, message):
    result = runs(*args, "--out", str(tmp_path))
    assert_refused(result, message)
    assert not any(tmp_path.iterdir())


@pytest.mark.slow
def test_list_names_cases_connections_parameters():
    result = runs("list")
    assert result.returncode == 0
    assert "free" in result.stdout and "magnetic" in result.stdout and "mag_kp_radial" in result.stdout


@pytest.mark.slow
@pytest.mark.parametrize("command", ["list", "params"])
def test_listing_loads_neither_the_solver_nor_matplotlib(command):
    """`list` and `params` only print: the cases, connections, parameters and their checks are
    plain Python, so these commands start in a fraction of a second."""
    code = ("import contextlib, io, sys\nfrom runs.cli import main\n"
            f"with contextlib.redirect_stdout(io.StringIO()):\n    assert main([{command!r}]) == 0\n"
            "print(sorted({m.split('.')[0] for m in sys.modules} & {'exudyn', 'matplotlib', 'scipy'}))")
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"


@pytest.mark.slow
def test_no_plots_writes_the_run_without_figures(tmp_path):
    result = runs("free", "--connection", "ideal", "--out", str(tmp_path), "--no-plots", *SHORT_ARGS)
    assert result.returncode == 0, result.stderr
    folder = tmp_path / "free" / "ideal"
    assert (folder / "summary.json").is_file() and (folder / "sensors" / "camera_attitude_error.txt").is_file()
    assert not (folder / "plots").exists() and not (tmp_path / "free" / "plots").exists()
