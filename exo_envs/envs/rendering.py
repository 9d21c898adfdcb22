"""Frames of the planar walkers: a few polylines on one Agg canvas (no pyplot, no global
backend), the camera following the hip.

The fast path draws the background (the ground) once and then, per frame, only the
polylines, the ground's metre marks and the caption (matplotlib's blitting); ``blit=False`` is
its plain twin, a full redraw of the same artists (``tests/envs/test_rendering.py`` compares
the two; ``benchmarks/render_frames.py`` times both and PyBullet's TinyRenderer)."""

from __future__ import annotations

import numpy as np

from exo_envs.model.geometry import STICK_FIGURE_STYLES, stick_figure_lines

VIEW_WIDTH = 2.0
"""Metres of ground in view, centred on the camera."""
GROUND_MARK_SPACING = 0.25
"""Metres between the ground's marks (they show the walk's progress)."""


class PolylineRenderer:
    """``frame(polylines, center_x, caption)`` -> an RGB array (size, size, 3).

    ``styles``: one dict of matplotlib line properties per polyline; ``ylim``: the vertical
    view (m)."""

    def __init__(self, styles: list[dict], ylim: tuple[float, float] = (-0.1, 1.9), size: int = 320, blit: bool = True):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        dpi = 80
        self.figure = Figure(figsize=(size / dpi, size / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(self.figure)
        ax = self.ax = self.figure.add_axes((0, 0, 1, 1))
        ax.set_xlim(-VIEW_WIDTH / 2, VIEW_WIDTH / 2)
        ax.set_ylim(*ylim)
        ax.axis("off")
        ax.axhline(0.0, color="0.4", lw=0.8)
        self.blit = blit
        self.lines = [ax.plot([], [], animated=blit, **style)[0] for style in styles]
        self.marks = ax.plot([], [], "|", color="0.4", ms=6, animated=blit)[0]
        self.caption = ax.text(0.02, 0.98, "", transform=ax.transAxes, va="top", fontsize=9, animated=blit)
        self.canvas.draw()
        self.background = self.canvas.copy_from_bbox(self.figure.bbox) if blit else None

    def frame(self, polylines: list[np.ndarray], center_x: float, caption: str = "") -> np.ndarray:
        for line, points in zip(self.lines, polylines):
            points = np.asarray(points)
            line.set_data(points[:, 0] - center_x, points[:, 1])
        first = np.ceil((center_x - VIEW_WIDTH / 2) / GROUND_MARK_SPACING) * GROUND_MARK_SPACING
        marks = np.arange(first, center_x + VIEW_WIDTH / 2, GROUND_MARK_SPACING)
        self.marks.set_data(marks - center_x, np.zeros_like(marks))
        self.caption.set_text(caption)
        if self.blit:
            self.canvas.restore_region(self.background)
            for artist in (*self.lines, self.marks, self.caption):
                self.ax.draw_artist(artist)
        else:
            self.canvas.draw()
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()


class StickFigureFrames:
    """The planar biped's frames: :meth:`draw` one configuration, :meth:`of_trace` a single
    support's trace at a frame rate (for a video of the walk)."""

    def __init__(self, model):
        self.model, self.renderer = model, None

    def draw(self, x: np.ndarray, title: str = "") -> np.ndarray:
        """An RGB image of configuration ``x`` (paper coordinates, leg 1 the stance leg), the
        camera on the hip."""
        if self.renderer is None:
            self.renderer = PolylineRenderer([dict(lw=2, **s) for s in STICK_FIGURE_STYLES])
        return self.renderer.frame(stick_figure_lines(self.model, x), float(x[5]), title)

    def of_trace(self, trace: dict | None, fps: float, caption: str) -> list[np.ndarray]:
        """Frames of ``trace`` (times ``t``, states ``x``) at ``fps``, each captioned with its time."""
        trace = trace or {}
        if not len(trace.get("t", ())):
            return []
        t = np.asarray(trace["t"])
        picks = np.minimum(np.searchsorted(t, np.arange(0.0, t[-1], 1.0 / fps)), len(t) - 1)
        return [self.draw(trace["x"][i], f"{caption}, t = {t[i]:.2f} s") for i in picks]
