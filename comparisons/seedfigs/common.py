"""What every seed figure shares: the context, the result, runs and tables.

The base scene is the seed's (§1.3): Ti6Al4V grains, head radius 5 mm, head
grain at 10 m/s, elastic walls, Hertz n = 5/2, ω = 0, automatic time step.
E_K and E_K-like ratios do not depend on the material, so Ti6Al4V is kept
also where the seed used SiC (ω ≠ 0) except in figures that print energies
in joules (2.4–2.7: SiC, KE_in = 0.0838 J as in the seed).
"""
from __future__ import annotations

import math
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


@dataclass(frozen=True)
class Seed:
    """What the seed says a number is: the interval [low, high] that agrees with it, and where it says so.

    value : the number the seed prints (None where it gives only a range or a bound);
    source : section, figure or equation ("§2.3.3", "Fig. 2.6 caption", "eq. 2.17");
    says : the seed's words, or how its number was read into the interval.
    """

    low: float
    high: float
    source: str
    says: str = ""
    value: float | None = None

    def holds(self, x: float) -> bool:
        return bool(self.low <= x <= self.high)

    def describe(self) -> str:
        if self.value is not None and self.low < self.value < self.high and \
                math.isclose(self.value - self.low, self.high - self.value, rel_tol=1e-6):
            text = f"{self.value:.6g} ± {self.high - self.value:.3g}"
        elif self.value is not None and self.low == self.high:
            text = f"{self.value:.6g}"
        elif self.value is not None:
            text = f"{self.value:.6g}, accepted {_bound(self.low)} … {_bound(self.high)}"
        else:
            text = f"{_bound(self.low)} … {_bound(self.high)}"
        return f"{text} ({self.source}" + (f": {self.says})" if self.says else ")")


def _bound(x: float) -> str:
    return "−∞" if x == -math.inf else ("∞" if x == math.inf else f"{x:.6g}")


def about(value: float, tolerance: float, source: str, says: str = "") -> Seed:
    """The seed's ``value`` ± ``tolerance`` (absolute; say in ``says`` how it was chosen)."""
    return Seed(value - tolerance, value + tolerance, source, says, value)


def within(low: float, high: float, source: str, says: str = "", value: float | None = None) -> Seed:
    """A range (or, with ±inf, a bound) the seed states."""
    return Seed(low, high, source, says, value)


@dataclass
class Coefficient:
    """One fitted or measured number of ours, next to what the seed says of it (None: nothing).

    ``mismatch`` documents why ours genuinely differs from the seed where it
    does (the figure's tests then check our number against a reference of its
    own); a difference without it is a failure (tests/comparisons).
    """

    name: str
    ours: float
    seed: Seed | None = None
    note: str = ""
    mismatch: str = ""

    def __post_init__(self):
        self.ours = float(self.ours)

    @property
    def verdict(self) -> str:
        """"agrees", "differs", "not computed" (ours is NaN) or "no seed value"."""
        if self.seed is None:
            return "no seed value"
        if not math.isfinite(self.ours):
            return "not computed"
        return "agrees" if self.seed.holds(self.ours) else "differs"

    def line(self) -> str:
        """``name: ours 0.406886 | seed 0.4 ± 0.025 (§2.3.2: …) → agrees``."""
        text = f"{self.name}: ours {self.ours:.6g}"
        if self.seed is not None:
            text += f" | seed {self.seed.describe()} → {self.verdict}"
            if self.verdict == "differs":
                text += f" (documented: {self.mismatch})" if self.mismatch else " (UNDOCUMENTED)"
        return text + (f"; {self.note}" if self.note else "")


@dataclass
class FigureResult:
    """A matplotlib figure, its data tables ("" is the main CSV) and its numbers."""

    figure: object
    tables: dict[str, dict[str, np.ndarray]]
    coefficients: list[Coefficient] = field(default_factory=list)


#: KE_in of the seed's SiC chains (r = 5 mm, 10 m/s), printed to three figures.
SEED_KE_IN_SIC = about(0.0838, 5e-5, "Fig. 2.4 caption", "'initial kinetic energy as 0.0838 J'")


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
