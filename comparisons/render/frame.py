"""One frame of a run drawn offscreen: the dataset, a fixed colour range, the colour bar and the time.

Works for either kind of frames (:mod:`.fields`, :mod:`.chain`): both offer
``times_us``, ``views``, ``label(field)``, ``range(field)`` and
``dataset(pv, index, field, view)`` with point scalars ``value``.

    >>> image = render_frame(frames, index=3, field="speed", view="side", size=(400, 300))  # doctest: +SKIP
    >>> image.shape                                                                         # doctest: +SKIP
    (300, 400, 3)
"""
from __future__ import annotations

import numpy as np

#: Colour map of every picture (perceptually uniform, readable in grey).
CMAP = "viridis"
#: The colour bar's place (fractions of the picture height): bottom edge, height with its tick labels.
BAR_Y, BAR_HEIGHT = 0.02, 0.09
#: Unit vectors (camera direction from the focal point, view up) per view; the chain axis is X.
CAMERAS = {"side": ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0)),
           "cutaway": ((-0.25, -0.8, 0.6), (0.0, 0.0, 1.0)),
           "revolved": ((-0.25, -0.8, 0.6), (0.0, 0.0, 1.0))}


def pyvista():
    """pyvista set up for offscreen rendering (EGL when there is no display): the one place it is chosen."""
    from meshes.preview import offscreen_pyvista

    return offscreen_pyvista()


class FrameRenderer:
    """A plotter kept open across frames (one GL context for a whole movie), ``size`` = (width, height) px."""

    def __init__(self, frames, *, field: str, view: str, size=(800, 600), clim=None, decorations: bool = True):
        self.pv = pyvista()
        self.frames, self.field, self.view = frames, field, view
        self.label = frames.label(field)
        self.clim = clim if clim is not None else frames.range(field)
        self.plotter = self.pv.Plotter(off_screen=True, window_size=tuple(size))
        self.plotter.set_background("white")
        self.decorations = decorations
        self.bar_height = max(BAR_HEIGHT, 32.0 / size[1])  # room for the tick labels in small pictures
        self._camera = None

    def font_size(self, at_600px: int) -> int:
        """Text scaled with the picture's height (the sizes read well at 600 px)."""
        return max(7, int(round(at_600px * self.plotter.window_size[1] / 600.0)))

    def render(self, index: int) -> np.ndarray:
        """The frame ``index`` as an RGB image (height, width, 3) uint8."""
        p = self.plotter
        for title in list(p.scalar_bars.keys()):  # clear_actors keeps the bar, and a kept bar is not redrawn
            p.remove_scalar_bar(title)
        p.clear_actors()
        data = self.frames.dataset(self.pv, index, self.field, self.view)
        p.add_mesh(data, scalars="value", cmap=CMAP, clim=self.clim, nan_color="lightgrey", smooth_shading=True,
                   split_sharp_edges=True, ambient=0.3, diffuse=0.75, specular=0.1,
                   show_scalar_bar=self.decorations,
                   scalar_bar_args={"title": self.label, "color": "black", "fmt": "%.3g", "vertical": False,
                                    "position_x": 0.25, "position_y": BAR_Y, "width": 0.5, "height": self.bar_height,
                                    "title_font_size": 14, "label_font_size": 12})
        if self.decorations:
            # VTK puts a horizontal bar's title on the side of its tick labels: labels below, the title as
            # its own text centred above the bar
            bar = p.scalar_bar
            bar.SetTextPositionToPrecedeScalarBar()
            bar.SetTitle("")
            width, height = p.window_size
            title = p.add_text(self.label, position=(width / 2, (BAR_Y + self.bar_height) * height + 2),
                               font_size=self.font_size(10),
                               color="black", name="bar title")
            title.GetTextProperty().SetJustificationToCentered()
            p.add_text(f"t = {self.frames.times_us[index]:.2f} µs", position="upper_left",
                       font_size=self.font_size(11),
                       color="black", name="time")
        if self._camera is None:  # one camera for every frame, fitted to the first
            direction, up = CAMERAS[self.view]
            c = np.array(data.center)
            p.camera.focal_point = c
            p.camera.position = c + np.asarray(direction)
            p.camera.up = up
            if self.view == "side":  # a side view is an elevation: no perspective
                p.enable_parallel_projection()
            p.reset_camera()
            p.camera.zoom(1.15 if self.view == "side" else 1.35)
            self._camera = p.camera.copy()
        else:
            p.camera = self._camera.copy()
        return np.asarray(p.screenshot(return_img=True))[..., :3].copy()

    def close(self) -> None:
        self.plotter.close()


def render_frame(frames, *, index: int, field: str, view: str, size=(800, 600), clim=None) -> np.ndarray:
    """One frame as an RGB array (see :class:`FrameRenderer`)."""
    renderer = FrameRenderer(frames, field=field, view=view, size=size, clim=clim)
    try:
        return renderer.render(index)
    finally:
        renderer.close()
