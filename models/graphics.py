"""Exudyn graphics of the bodies, for the SolutionViewer and the raytracer (runs/replay.py).

Static graphicsData in each body's local frame (origin at its node), passed when the body is
created: nothing is evaluated while the solver runs. The bus is the uniform box with Table 1's
bus mass and inertia; the panel is its plate (the FFRF panel draws its own mesh, coloured by the
deformation contour at replay); the journal (on the camera) has the parameter `journal_radius`.
The camera and the bearing housing (on the bus) have drawing sizes only: the paper gives none.
"""
from __future__ import annotations

import numpy as np
import exudyn.graphics as graphics

from models import panel as panel_module
from models.geometry import BEARING_AXIS, radial_bearing_positions

BUS_COLOR = [0.85, 0.68, 0.3, 1.0]        # gold foil
PANEL_COLOR = [0.15, 0.25, 0.6, 1.0]       # solar cells
CAMERA_COLOR = [0.3, 0.3, 0.32, 1.0]
LENS_COLOR = [0.05, 0.05, 0.05, 1.0]
HOUSING_COLOR = [0.35, 0.55, 0.8, 1.0]
JOURNAL_COLOR = [0.8, 0.8, 0.82, 1.0]

# Drawing sizes [m] (not model parameters: no force law uses them).
CAMERA_RADIUS = 0.15
CAMERA_LENGTH = 0.3           # along the bearing axis, centred on the camera centroid
LENS_RADIUS = 0.06            # the lens points along the camera's local x: it shows the spin
LENS_LENGTH = 0.12
HOUSING_RADIUS_FACTOR = 2.0   # housing outer radius / journal radius
HOUSING_GAP_FACTOR = 0.2      # drawn bore clearance / journal radius, far above the model's, so
                              # that a tilted journal shows in the bore
HOUSING_MARGIN = 0.02         # housing and journal reach this far beyond the radial bearings
PEDESTAL_RADIUS = 0.04


def bus_box(params) -> tuple[np.ndarray, np.ndarray]:
    """(centre, edge lengths) of the uniform box with the bus's mass and inertia, body frame:
    I_xx = m (b² + c²) / 12 etc. solved for the edges a, b, c."""
    inertia = np.asarray(params["bus_inertia"], dtype=float)
    squares = 6.0 / params["bus_mass"] * (inertia.sum() - 2.0 * inertia)
    return np.asarray(params["bus_centroid"], dtype=float), np.sqrt(squares)


def _housing_span(params) -> tuple[float, float]:
    lower, upper = radial_bearing_positions(params)
    return lower[2] - HOUSING_MARGIN, upper[2] + HOUSING_MARGIN


def bus(params, origin, rigid_panel: bool) -> list:
    """Bus box, pedestal and bearing housing (and the plate if the panel is rigid), relative to
    the bus node at body-frame `origin`."""
    origin = np.asarray(origin, dtype=float)
    axis = np.asarray(BEARING_AXIS)
    centre, size = bus_box(params)
    bottom, top = _housing_span(params)
    bus_top = centre[2] + 0.5 * size[2]
    journal = params["journal_radius"]
    data = [graphics.Brick(centerPoint=centre - origin, size=size, color=BUS_COLOR),
            graphics.Cylinder(pAxis=bottom * axis - origin, vAxis=(top - bottom) * axis,
                              radius=HOUSING_RADIUS_FACTOR * journal,
                              radiusInner=(1.0 + HOUSING_GAP_FACTOR) * journal,
                              color=HOUSING_COLOR, nTiles=32)]
    if bottom > bus_top:
        data.append(graphics.Cylinder(pAxis=bus_top * axis - origin, vAxis=(bottom - bus_top) * axis,
                                      radius=PEDESTAL_RADIUS, color=HOUSING_COLOR))
    if rigid_panel:
        length, width = params["panel_length"], params["panel_width"]
        data.append(graphics.Brick(centerPoint=np.array([0.5 * length, 0.0, 0.0]) - origin,
                                   size=[length, width, panel_module.panel_thickness(params)],
                                   color=PANEL_COLOR))
    return data


def camera(params) -> list:
    """Camera body with its lens, and the journal down through the housing, relative to the
    camera node (its centroid)."""
    centre = np.asarray(params["camera_centroid"], dtype=float)
    axis = np.asarray(BEARING_AXIS)
    body_bottom = -0.5 * CAMERA_LENGTH * axis
    journal_end = (_housing_span(params)[0] - centre[2]) * axis
    return [graphics.Cylinder(pAxis=body_bottom, vAxis=CAMERA_LENGTH * axis, radius=CAMERA_RADIUS,
                              color=CAMERA_COLOR, nTiles=32),
            graphics.Cylinder(pAxis=[0.9 * CAMERA_RADIUS, 0.0, 0.0],   # inside the curved side: no gap
                              vAxis=[LENS_LENGTH, 0.0, 0.0], radius=LENS_RADIUS, color=LENS_COLOR,
                              nTiles=24),
            graphics.Cylinder(pAxis=journal_end, vAxis=body_bottom - journal_end,
                              radius=params["journal_radius"], color=JOURNAL_COLOR, nTiles=24)]


def style_panel(mbs, panel_object) -> None:
    """The FFRF panel draws its own surface mesh: give it the plate's colour, and no node
    markers (thousands of them would hide the deformation contour)."""
    mbs.SetObjectParameter(panel_object, "Vcolor", PANEL_COLOR)
    mbs.SetObjectParameter(panel_object, "VshowNodes", False)


def scene_radius(params, centre) -> float:
    """Radius of the sphere about body-frame `centre` that holds the undeformed satellite's
    drawing: a view that shows this sphere shows the satellite in any attitude."""
    camera_centroid = np.asarray(params["camera_centroid"], dtype=float)
    points = [np.reshape(g["points"], (-1, 3)) for g in bus(params, (0.0, 0.0, 0.0), rigid_panel=True)]
    points += [np.reshape(g["points"], (-1, 3)) + camera_centroid for g in camera(params)]
    return float(np.linalg.norm(np.concatenate(points) - np.asarray(centre), axis=1).max())
