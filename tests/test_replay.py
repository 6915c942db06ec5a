"""Replay of stored runs: the solution file rebuilds the final state, renders need no display,
and `view` without a display fails with one line instead of aborting the process."""
import os

import exudyn as exu
import exudyn.utilities as eu
import imageio.v2 as imageio
import imageio_ffmpeg
import numpy as np
import pytest

import conftest
from models import graphics, sensors
from models.parameters import resolve
from runs.core import outputs, simulate
from runs.tools import replay
from runs.core.cases import CASES

SHORT_FLEXIBLE = conftest.set_args({"free_duration": 0.2})      # flexible panel: its contour is drawn
NO_DISPLAY = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}


def runs(*args):
    """The command line without a display."""
    return conftest.runs(*args, env=NO_DISPLAY)


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("results")
    result = runs("free", "--connection", "magnetic", "--out", str(out), *SHORT_FLEXIBLE)
    assert result.returncode == 0, result.stderr
    return out / "free" / "magnetic"


@pytest.mark.slow
def test_solution_file_is_binary_with_every_write_period(run_folder):
    path = run_folder / outputs.SOLUTION_FILE
    assert path.read_bytes()[:6] == b"EXUBIN"
    solution = eu.LoadSolutionFile(str(path), verbose=False)
    assert solution["nRows"] == 21 and solution["data"][-1, 0] == pytest.approx(0.2)


@pytest.mark.filterwarnings("ignore:magnetic rotor excursion")
def test_stored_solution_reproduces_final_positions(tmp_path):
    params = resolve(conftest.SHORT)
    result = simulate.run(CASES["free"], "magnetic", params, solution_file=tmp_path / "run.sol")
    model = simulate.assemble(CASES["free"], "magnetic", params)
    solution = eu.LoadSolutionFile(str(tmp_path / "run.sol"), verbose=False)
    eu.SetSolutionState(model.mbs, solution, solution["nRows"] - 1, exu.ConfigurationType.Current)
    for body, node in (("bus", model.bodies.bus_node), ("camera", model.bodies.camera_node)):
        for name, variable in (("position", exu.OutputVariableType.Position),
                               ("rotation_matrix", exu.OutputVariableType.RotationMatrix),
                               ("velocity", exu.OutputVariableType.Velocity)):
            stored = result.sensor_data[f"{body}_{name}"][-1]
            assert stored[0] == pytest.approx(0.2)
            np.testing.assert_allclose(model.mbs.GetNodeOutput(node, variable), stored[1:],
                                       rtol=0, atol=1e-12, err_msg=f"{body}_{name}")


@pytest.mark.slow
def test_replay_rebuilds_the_run_from_its_folder(run_folder):
    """summary.json's parameters rebuild the model; its last state gives the sensor files' values."""
    loaded = replay.load(run_folder)
    mbs, bodies = loaded.model.mbs, loaded.model.bodies
    eu.SetSolutionState(mbs, loaded.solution, loaded.solution["nRows"] - 1, exu.ConfigurationType.Current)
    bus = mbs.GetNodeOutput(bodies.bus_node, exu.OutputVariableType.RotationMatrix).reshape(3, 3)
    camera = mbs.GetNodeOutput(bodies.camera_node, exu.OutputVariableType.RotationMatrix).reshape(3, 3)
    attitude = outputs.load_sensor(run_folder, "bus_attitude")[-1]
    error = outputs.load_sensor(run_folder, "camera_attitude_error")[-1]
    omega = outputs.load_sensor(run_folder, "camera_angular_velocity")[-1]
    np.testing.assert_allclose(np.degrees(eu.RotationMatrix2RotXYZ(bus)), attitude[1:], atol=1e-9)
    np.testing.assert_allclose(sensors.camera_tilt_deg(bus, camera), error[1:], atol=1e-9)
    np.testing.assert_allclose(mbs.GetNodeOutput(bodies.camera_node, exu.OutputVariableType.AngularVelocity),
                               omega[1:], atol=1e-11)


@pytest.mark.slow
def test_scale_exaggerates_camera_motion_relative_to_bus(run_folder):
    loaded = replay.load(run_folder)
    stored = loaded.solution["data"].copy()
    np.testing.assert_array_equal(replay.exaggerated(loaded, 1.0)["data"], stored)
    scaled = replay.exaggerated(loaded, 50.0, [0, 10, 20])
    np.testing.assert_array_equal(loaded.solution["data"], stored)          # the file's data untouched
    mbs, bodies = loaded.model.mbs, loaded.model.bodies
    nominal = np.asarray(loaded.params["camera_centroid"]) - bodies.bus_origin

    def relative(data):
        offsets, tilts = [], []
        for row in range(len(data)):
            eu.SetSolutionState(mbs, {**loaded.solution, "data": data, "nRows": len(data)}, row,
                                exu.ConfigurationType.Current)
            p_bus, p_cam = (mbs.GetNodeOutput(n, exu.OutputVariableType.Position)
                            for n in (bodies.bus_node, bodies.camera_node))
            A_bus, A_cam = (mbs.GetNodeOutput(n, exu.OutputVariableType.RotationMatrix).reshape(3, 3)
                            for n in (bodies.bus_node, bodies.camera_node))
            offsets.append(A_bus.T @ (p_cam - p_bus) - nominal)
            tilts.append(sensors.camera_tilt_deg(A_bus, A_cam))
        return np.array(offsets), np.array(tilts)

    offset, tilt = relative(stored[[0, 10, 20]])
    scaled_offset, scaled_tilt = relative(scaled["data"])
    assert np.abs(tilt[-1, 2]) > 1e-4                       # the camera has moved: a real check
    np.testing.assert_allclose(scaled_offset, 50.0 * offset, rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(scaled_tilt[:, 2], 50.0 * tilt[:, 2], rtol=1e-9, atol=1e-12)  # magnitude


@pytest.mark.slow
def test_render_without_display_writes_png_of_requested_size(run_folder, tmp_path):
    result = runs("render", str(run_folder), "--size", "160x120", "--frames", "2", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    frames = sorted(tmp_path.glob("frame_*.png"))
    assert [p.name for p in frames] == ["frame_0000.png", "frame_0001.png"]
    for path in frames:
        image = imageio.imread(path)
        assert image.shape == (120, 160, 3)
        assert image.std() > 20.0                          # not blank
    assert np.any(imageio.imread(frames[0]) != imageio.imread(frames[1]))  # t = 0 and the end differ


@pytest.mark.slow
def test_render_video_has_the_requested_frames(run_folder, tmp_path):
    result = runs("render", str(run_folder), "--video", "--frames", "5", "--size", "160x120",
                  "--scale", "100", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    frames, _ = imageio_ffmpeg.count_frames_and_secs(str(tmp_path / "replay.mp4"))
    assert frames == 5
    with imageio.get_reader(tmp_path / "replay.mp4") as reader:
        assert reader.get_data(0).shape == (120, 160, 3)


@pytest.mark.slow
def test_render_still_and_panel_contour(run_folder, tmp_path):
    path = replay.render_still(run_folder, tmp_path / "paper" / "still.png", size=(200, 150))
    assert imageio.imread(path).shape == (150, 200, 3)
    loaded = replay.load(run_folder)
    replay._configure(loaded, (200, 150), 1.0, loaded.solution["data"])
    contour = loaded.model.system.visualizationSettings.contour
    assert contour.outputVariable == exu.OutputVariableType.DisplacementLocal
    assert 1e-6 < contour.maxValue < 0.1                    # the panel's largest deflection [m]


@pytest.mark.slow
def test_view_without_display_is_one_line(run_folder):
    result = runs("view", str(run_folder))
    conftest.assert_refused(result, "python -m runs render")
    assert result.stderr.startswith("error: no display:")


@pytest.mark.slow
@pytest.mark.parametrize("args, message", [
    (["--frames", "0"], "--frames 0"),
    (["--size", "161x120"], "even"),
    (["--size", "big"], "WIDTHxHEIGHT"),
    (["--scale", "-1"], "--scale -1"),
])
def test_bad_render_input_is_one_line(run_folder, tmp_path, args, message):
    result = runs("render", str(run_folder), "--out", str(tmp_path), *args)
    conftest.assert_refused(result, message)


@pytest.mark.slow
def test_render_of_a_folder_that_is_no_run(tmp_path):
    result = runs("render", str(tmp_path))
    assert result.returncode == 2 and "not a run folder" in result.stderr


def test_bus_box_has_the_bus_inertia():
    params = resolve()
    centre, size = graphics.bus_box(params)
    box = eu.InertiaCuboid(params["bus_mass"] / np.prod(size), size)
    np.testing.assert_allclose(np.diag(box.Inertia()), params["bus_inertia"], rtol=1e-12)
    np.testing.assert_allclose(centre, params["bus_centroid"])


@pytest.mark.slow
def test_view_passes_the_exaggerated_solution_to_the_solution_viewer(run_folder, monkeypatch):
    """Everything but the window, which a test cannot open."""
    shown = []
    monkeypatch.setenv("DISPLAY", ":0")
    monkeypatch.setattr(exu.MainSystem, "SolutionViewer", lambda mbs, solution: shown.append(solution))
    replay.view(run_folder, scale=10.0)
    expected = replay.exaggerated(replay.load(run_folder), 10.0)["data"]
    np.testing.assert_array_equal(shown[0]["data"], expected)
