"""What every seed figure shares: the context, the result, runs and tables.

The base scene is the seed's (§1.3): Ti6Al4V grains, head radius 5 mm, head
grain at 10 m/s, elastic walls, Hertz n = 5/2, ω = 0, automatic time step.
E_K and E_K-like ratios do not depend on the material, so Ti6Al4V is kept
also where the seed used SiC (ω ≠ 0) except in figures that print energies
in joules (2.4–2.7: SiC, KE_in = 0.0838 J as in the seed).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from taperchain.model.run import Run
from taperchain.model.scene import load_scene


@dataclass
class Context:
    """How a figure run is configured: ``reduced`` = small grid and short runs (tests, CI)."""

    reduced: bool = False
    cache: dict = field(default_factory=dict)

    def memo(self, key, compute):
        """``compute()`` once per run for data several figures share."""
        if key not in self.cache:
            self.cache[key] = compute()
        return self.cache[key]


@dataclass
class Coefficient:
    """One fitted or measured number, next to the seed's (None: the seed prints none)."""

    name: str
    ours: float | str
    seed: float | str | None = None
    note: str = ""


@dataclass
class FigureResult:
    """A matplotlib figure, its data tables ("" is the main CSV) and its numbers."""

    figure: object
    tables: dict[str, dict[str, np.ndarray]]
    coefficients: list[Coefficient] = field(default_factory=list)


def base_scene(**values):
    """The seed's default scene with ``{"section.key": value}`` changed."""
    return load_scene().replace(**values) if values else load_scene()


def keys(**values) -> dict:
    """``keys(grains=20, taper=0.1)`` → {"chain.grains": 20, "chain.taper": 0.1}; known short names only."""
    names = {"grains": "chain.grains", "taper": "chain.taper", "kind": "chain.kind",
             "interstitial": "chain.interstitial", "exponent": "contact.exponent",
             "restitution": "contact.restitution", "velocity": "impact.velocity_m_s",
             "material": "chain.material", "end": "impact.end", "head_wall": "walls.head",
             "tail_wall": "walls.tail"}
    return {names[k]: v for k, v in values.items()}


def record(scene, *, duration_us: float, interval_us: float,
           series=("energy", "velocities", "kinetic_energy")) -> Run:
    """:func:`taperchain.solvers.solve` of ``scene`` for a fixed duration, recording ``series``.

    The returned :class:`~taperchain.model.run.Run` has ``run.series[name]``
    (``head_velocity`` always among them) sampled every ``interval_us``
    rounded to a whole number of time steps.
    """
    from taperchain.solvers import solve

    scene = scene.replace(**{"outputs.series": list(series), "run.duration_us": float(duration_us),
                             "outputs.interval_us": float(interval_us)})
    return solve(scene, series=tuple(series))


def on_grid(t_grid: np.ndarray, t_us: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Resample (rows,) or (rows × k) values onto ``t_grid`` (runs differ in their step)."""
    values = np.asarray(values)
    if values.ndim == 1:
        return np.interp(t_grid, t_us, values)
    return np.column_stack([np.interp(t_grid, t_us, values[:, j]) for j in range(values.shape[1])])


def new_figure(rows: int = 1, cols: int = 1, *, width: float = 4.0, height: float = 3.0, **kwargs):
    """(figure, axes array rows × cols) without pyplot (no global state; Agg canvas)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width * cols, height * rows), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False, **kwargs)
    return fig, axes


def pcolor(ax, x, y, z, *, xlabel, ylabel, title, cmap="viridis", **kw):
    """A ``pcolormesh`` of z (len(y) × len(x)) on ``ax`` with its colour bar and labels."""
    mesh = ax.pcolormesh(x, y, z, shading="nearest", cmap=cmap, **kw)
    ax.figure.colorbar(mesh, ax=ax)
    ax.set(xlabel=xlabel, ylabel=ylabel, title=title)


def long_table(names, axes, values: dict) -> dict:
    """A grid as a long table: one column per axis (``names``), one per quantity in ``values``."""
    grids = np.meshgrid(*axes, indexing="ij")
    table = {n: g.ravel() for n, g in zip(names, grids)}
    table.update({k: np.asarray(v).ravel() for k, v in values.items()})
    return table


def label(q: float) -> str:
    return f"{q:.2f}".rstrip("0").rstrip(".") if q else "0"
