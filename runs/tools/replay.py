"""Replay of a finished run folder: `view` opens Exudyn's SolutionViewer (needs a display),
`render` draws frames with Exudyn's software raytracer (no display, no OpenGL) as PNG files or
an MP4 (ffmpeg from the imageio-ffmpeg wheel).

The model is rebuilt from the run's summary.json (case, connection and every resolved
parameter) with runs.core.simulate.assemble, so the stored solution's coordinates fit it one to one.
Without a display the OpenGL renderer aborts the whole process (docs/model.md), so `view`
checks for one before anything touches OpenGL.
"""
from __future__ import annotations

import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np
import exudyn as exu
import exudyn.utilities as eu

from joints import CONNECTIONS
from models import graphics, satellite
from models.geometry import BEARING_AXIS
from models.parameters import ParameterError, resolve
from runs.core import outputs, simulate
from runs.core.cases import CASES
from runs.core.errors import ReplayError
from runs.tools import DEFAULT_SIZE, DEFAULT_VIDEO_FRAMES

# View: bearing axis up, seen from the -y side, 0.37 rad above the x-y plane, turned 0.5 rad
# about the axis so that the panel and the camera's lens both show.
VIEW_ROTATION = (eu.RotationMatrixX(-1.2) @ eu.RotationMatrixZ(0.5)).T


@dataclass
class Replay:
    folder: Path
    case: str
    connection: str
    params: Mapping
    model: simulate.Model
    solution: dict          # exudyn.utilities.LoadSolutionFile of the run's solution file


def load(run_folder) -> Replay:
    """Rebuild the model of a run folder and load its solution file."""
    folder = Path(run_folder)
    summary_file, solution_file = folder / "summary.json", folder / outputs.SOLUTION_FILE
    if not summary_file.is_file():
        raise ReplayError(f"{folder} is not a run folder (it has no summary.json)")
    if not solution_file.is_file():
        raise ReplayError(f"{folder} has no {outputs.SOLUTION_FILE} (a run from before runs stored "
                          "their solution); run it again to replay it")
    try:
        summary = json.loads(summary_file.read_text())
        case, connection, stored = summary["case"], summary["connection"], summary["parameters"]
    except (ValueError, KeyError) as error:
        raise ReplayError(f"{summary_file} is not a run summary ({error})") from None
    if case not in CASES or connection not in CONNECTIONS:
        raise ReplayError(f"{summary_file}: case '{case}' or connection '{connection}' is unknown here")
    stored = {name: tuple(value) if isinstance(value, list) else value   # JSON stores tuples as lists
              for name, value in stored.items()}
    try:
        params = resolve(stored)
    except ParameterError as error:
        raise ReplayError(f"{summary_file}: {error}") from None
    model = simulate.assemble(CASES[case], connection, params)
    solution = eu.LoadSolutionFile(str(solution_file), verbose=False)
    stored_size, model_size = solution["columnsExported"][0], model.mbs.systemData.ODE2Size()
    if stored_size != model_size or solution["nRows"] == 0:
        raise ReplayError(f"{solution_file} ({solution['nRows']} rows of {stored_size} coordinates) "
                          f"does not fit the rebuilt model ({model_size} coordinates)")
    return Replay(folder, case, connection, params, model, solution)


def _node_pose(mbs, node, coordinates):
    """Global position and rotation matrices of an Euler-parameter node for rows of its
    coordinates (which are relative to the node's reference coordinates)."""
    total = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates")) + coordinates
    return total[:, :3], np.array([eu.EulerParameters2RotationMatrix(ep) for ep in total[:, 3:7]])


def exaggerated(replay: Replay, scale: float, rows=None) -> dict:
    """A copy of the solution (its rows `rows`, default all) in which the camera's displacement
    and tilt relative to the bus are multiplied by `scale`; its spin about the bearing axis is
    kept. Only positions change (velocities are not drawn); the stored file is untouched."""
    solution = replay.solution
    data = np.array(solution["data"][slice(None) if rows is None else rows], dtype=float)
    if scale != 1.0:
        mbs, bodies = replay.model.mbs, replay.model.bodies
        bus = 1 + mbs.GetNodeODE2Index(bodies.bus_node) + np.arange(7)      # column 0 is time
        camera = 1 + mbs.GetNodeODE2Index(bodies.camera_node) + np.arange(7)
        bus_position, bus_rotation = _node_pose(mbs, bodies.bus_node, data[:, bus])
        camera_position, camera_rotation = _node_pose(mbs, bodies.camera_node, data[:, camera])
        nominal = np.asarray(replay.params["camera_centroid"]) - bodies.bus_origin  # bus frame
        axis = np.asarray(BEARING_AXIS)
        reference = np.asarray(mbs.GetNodeParameter(bodies.camera_node, "referenceCoordinates"))
        for row, (p_bus, A_bus, p_cam, A_cam) in enumerate(zip(bus_position, bus_rotation, camera_position,
                                                               camera_rotation, strict=True)):
            relative = A_bus.T @ A_cam
            tilted_axis = relative @ axis
            normal = np.cross(axis, tilted_axis)     # tilt: the rotation taking axis to tilted_axis
            angle = np.arctan2(np.linalg.norm(normal), axis @ tilted_axis)
            tilt = angle * normal / np.linalg.norm(normal) if angle > 0.0 else np.zeros(3)
            tilt_matrix = eu.RotationVector2RotationMatrix(tilt)
            spin = tilt_matrix.T @ relative
            offset = A_bus.T @ (p_cam - p_bus) - nominal
            position = p_bus + A_bus @ (nominal + scale * offset)
            rotation = A_bus @ eu.RotationVector2RotationMatrix(scale * tilt) @ spin
            ep = np.asarray(eu.RotationMatrix2EulerParameters(rotation))
            old = data[row, camera[3:]] + reference[3:]
            ep = ep if ep @ old >= 0.0 else -ep      # the sign the stored row has
            data[row, camera] = np.concatenate([position, ep]) - reference
    return {**solution, "data": data, "nRows": len(data)}


def _panel_deformation_max(replay: Replay, data) -> float:
    """Largest nodal displacement of the FFRF panel relative to its frame over the rows [m]."""
    bodies = replay.model.bodies
    first = 1 + replay.model.mbs.GetNodeODE2Index(bodies.panel["modal_node"])
    modal = data[:, first:first + bodies.panel_model.mode_count]
    displacements = (modal @ bodies.panel_model.cms.modeBasis.T).reshape(len(data), -1, 3)
    return float(np.linalg.norm(displacements, axis=2).max())


def _configure(replay: Replay, size, scale: float, data) -> None:
    """Visualization settings for both renderers: fixed view on the system's mass centre big
    enough for any attitude, camera-frame light, panel contour of |local displacement|."""
    settings = replay.model.system.visualizationSettings
    settings.view0.window.renderWindowSize = list(size)
    caption = f"{replay.case} / {replay.connection}"
    if scale != 1.0:
        caption += f", camera motion relative to the bus x{scale:g}"
    settings.general.renderWindowString = caption
    settings.general.autoFitScene = False
    advanced = settings.openGL.advanced
    centre = satellite.system_mass_centre(replay.params)
    advanced.initialCenterPoint = list(VIEW_ROTATION.T @ centre)   # given in the view's frame
    advanced.initialZoom = 1.05 * graphics.scene_radius(replay.params, centre)  # half the view height
    advanced.initialModelRotation = VIEW_ROTATION.tolist()
    settings.view0.scene.drawCoordinateSystem = 0
    settings.view0.scene.showMeshEdges = False
    for items in (settings.nodes, settings.markers, settings.loads, settings.sensors):
        items.show = False
    settings.openGL.light0.useCameraFrame = True
    settings.openGL.light0.position = [0.4, 0.6, 1.0, 0.0]
    settings.openGL.light0.diffuse = 0.6
    settings.openGL.light1.enable = False
    settings.openGL.lightModelAmbient = [0.35, 0.35, 0.35, 1.0]
    settings.raytracer.numberOfThreads = min(256, os.cpu_count() or 1)
    if replay.model.bodies.panel is not None:
        contour = settings.contour
        contour.outputVariable = exu.OutputVariableType.DisplacementLocal
        contour.outputVariableComponent = -1          # the norm
        contour.rigidBodiesColored = False
        contour.automaticRange = False                # one colour scale for all frames
        contour.minValue = 0.0
        contour.maxValue = _panel_deformation_max(replay, data)


def _frame_rows(n_rows: int, frames: int) -> np.ndarray:
    """`frames` rows evenly spread over the solution, first and last included; one frame is the
    final state."""
    if not 1 <= frames <= n_rows:
        raise ReplayError(f"--frames {frames}: choose 1 to {n_rows} (the rows of the solution file; "
                          "more need a smaller solution_write_period)")
    return np.round(np.linspace(n_rows - 1 if frames == 1 else 0, n_rows - 1, frames)).astype(int)


def _render(replay: Replay, rows, size, scale: float):
    """Yield the raytraced image (height, width, 3) of each of the solution rows `rows`."""
    solution = exaggerated(replay, scale, rows)
    _configure(replay, size, scale, solution["data"])
    mbs, renderer = replay.model.mbs, replay.model.system.renderer
    for row in range(solution["nRows"]):
        # the raytracer draws the current configuration
        eu.SetSolutionState(mbs, solution, row, exu.ConfigurationType.Current)
        mbs.systemData.SetTime(solution["data"][row, 0], exu.ConfigurationType.Current)
        yield renderer.RedrawAndGetImage(useRaytracer=True)


def _check_scale(scale: float) -> None:
    if scale < 0.0:
        raise ReplayError(f"--scale {scale:g}: the exaggeration factor must be >= 0")


def _check_size(size) -> None:
    if min(size) < 16 or size[0] % 2 or size[1] % 2:
        raise ReplayError(f"--size {size[0]}x{size[1]}: width and height must be even and at least 16 "
                          "(H.264 video needs even sizes)")


def render(run_folder, out=None, frames=None, video=False, scale=1.0, size=DEFAULT_SIZE,
           fps=25) -> list[Path]:
    """Render a run folder: `frames` PNG files frame_NNNN.png (default 1, the final state), or
    with `video` one replay.mp4 of `frames` frames (default 250), into `out` (default
    <run folder>/render). Returns the written files."""
    import imageio.v2 as imageio

    _check_size(size)
    _check_scale(scale)
    if fps <= 0.0:
        raise ReplayError(f"--fps {fps:g}: the frame rate must be positive")
    replay = load(run_folder)
    if frames is None:
        frames = min(DEFAULT_VIDEO_FRAMES, replay.solution["nRows"]) if video else 1
    rows = _frame_rows(replay.solution["nRows"], frames)
    out = Path(out) if out is not None else replay.folder / "render"
    out.mkdir(parents=True, exist_ok=True)
    images = _render(replay, rows, size, scale)
    if video:
        path = out / "replay.mp4"
        with imageio.get_writer(path, fps=fps, codec="libx264", macro_block_size=1) as writer:
            for image in images:
                writer.append_data(image)
        return [path]
    for stale in out.glob("frame_*.png"):    # an earlier render with more frames
        stale.unlink()
    paths = [out / f"frame_{i:04d}.png" for i in range(frames)]
    for path, image in zip(paths, images, strict=True):
        imageio.imwrite(path, image)
    return paths


def render_still(run_folder, path, size=DEFAULT_SIZE, scale=1.0, time=None) -> Path:
    """One PNG of a run folder at simulated `time` (the nearest stored row; default: the end)."""
    import imageio.v2 as imageio

    _check_size(size)
    _check_scale(scale)
    replay = load(run_folder)
    times = replay.solution["data"][:, 0]
    row = len(times) - 1 if time is None else int(np.argmin(np.abs(times - time)))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    imageio.imwrite(path, next(_render(replay, [row], size, scale)))
    return path


REPORT_STILL_SIZE, REPORT_STILL_SCALE = (960, 540), 200.0


def report_stills(out: Path, figures: Path) -> list[tuple[str, str]]:
    """The report's stills into `figures`: the final state of each case's clearance run under
    `out` (not the scan cases), the camera's motion relative to the bus x200. Returns (file
    name, caption) pairs, in case order."""
    made = []
    for case in CASES:
        folder = outputs.run_folder(out, case, "clearance")
        if (folder / "summary.json").exists() and CASES[case].scan is None:
            name = f"still_{case}_clearance.png"
            render_still(folder, Path(figures) / name, size=REPORT_STILL_SIZE, scale=REPORT_STILL_SCALE)
            made.append((name, f"{case}, mechanical bearing, final state, camera motion relative to the bus "
                               f"x{REPORT_STILL_SCALE:g}."))
    return made


def display_problem() -> str | None:
    """Why no window can open here, or None. Checked before any OpenGL call, since GLFW without
    a display aborts the process instead of raising."""
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        return "neither DISPLAY nor WAYLAND_DISPLAY is set"
    return None


def view(run_folder, scale=1.0) -> None:
    """Open the run in Exudyn's SolutionViewer (OpenGL window and its Tk dialog)."""
    _check_scale(scale)
    problem = display_problem()
    if problem:
        raise ReplayError(f"no display: {problem}; use 'python -m runs render {run_folder}' "
                          "for images without a display")
    replay = load(run_folder)
    solution = exaggerated(replay, scale)
    _configure(replay, DEFAULT_SIZE, scale, solution["data"])
    replay.model.mbs.SolutionViewer(solution)
