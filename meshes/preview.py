"""A PNG preview of a chain mesh, rendered offscreen with pyvista/VTK.

Three panels: the whole chain coloured by body, the first grain–grain
contact (3 patch radii across: the graded region) and its pole (4 expected
contact radii across: the ~10 elements per contact radius).
With no X display the render window is VTK's EGL one
(``VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow``, Mesa's software EGL from
Debian's libegl-mesa0): no display, no GPU needed.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

VTK_CELL = {"triangle": 5, "tetra": 10}


def offscreen_pyvista():
    """pyvista, set up for offscreen rendering (imported lazily: it pulls in VTK).

    The one place the render window is chosen: with no ``DISPLAY`` it is VTK's
    EGL window (set before VTK is first imported). Used by the mesh previews and
    by ``comparisons/render``.
    """
    if not os.environ.get("DISPLAY"):
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista

    pyvista.OFF_SCREEN = True
    return pyvista


def _grid(pv, points: np.ndarray, cells: np.ndarray, tags: np.ndarray, cell_type: str):
    """Unstructured grid; the 2-D model is drawn with the chain axis horizontal (X = z, Y = r)."""
    xyz = np.zeros((len(points), 3))
    if points.shape[1] == 2 or np.allclose(points[:, 2], 0.0):
        xyz[:, 0], xyz[:, 1] = points[:, 1], points[:, 0]
    else:
        xyz[:, 0], xyz[:, 1], xyz[:, 2] = points[:, 2], points[:, 0], points[:, 1]
    k = cells.shape[1]
    layout = np.hstack([np.full((len(cells), 1), k), cells]).ravel()
    grid = pv.UnstructuredGrid(layout, np.full(len(cells), VTK_CELL[cell_type], dtype=np.uint8), xyz)
    grid.cell_data["body"] = tags % 7  # cycle colours
    return grid


def render(path: str | Path, msh_path: str | Path, *, dim: int, focus_z_mm: float, patch_mm: float,
           contact_radius_mm: float, window_size=(1800, 600)) -> None:
    """Write the PNG preview of the mesh in ``msh_path``; close-ups centred at z = focus_z_mm."""
    import meshio

    pv = offscreen_pyvista()
    mesh = meshio.read(msh_path, file_format="gmsh")
    cell_type = "triangle" if dim == 2 else "tetra"
    grid = _grid(pv, mesh.points, mesh.get_cells_type(cell_type),
                 mesh.get_cell_data("gmsh:physical", cell_type), cell_type)
    # 3-D close-ups show the section y = 0⁺ (the symmetry plane of half and quarter models)
    section = grid if dim == 2 else grid.slice(normal="z", origin=(0.0, 0.0, 1e-6 * patch_mm))
    panels = [(grid.extract_surface(algorithm="dataset_surface") if dim == 3 else grid, "chain", False, dim == 3)]
    for half, title in ((1.5 * patch_mm, "contact"), (2.0 * contact_radius_mm, "pole")):
        box = [focus_z_mm - half, focus_z_mm + half, -half, half, -half, half]
        part = section.clip_box(box, invert=False, crinkle=dim == 2)
        panels.append((part, f"{title}, {2 * half:.3g} mm across" + (" (section y = 0)" if dim == 3 else ""), True, False))
    plotter = pv.Plotter(off_screen=True, shape=(1, len(panels)), window_size=window_size)
    for column, (part, title, edges, isometric) in enumerate(panels):
        plotter.subplot(0, column)
        plotter.add_mesh(part, scalars="body", cmap="tab10", show_edges=edges, edge_color="black",
                         line_width=0.5, show_scalar_bar=False)
        plotter.add_text(title, font_size=10)
        if isometric:
            plotter.view_isometric()
        else:
            plotter.view_xy()
        plotter.reset_camera()
    plotter.screenshot(str(path))
    plotter.close()
