"""Seed §2.2: the hard-sphere approximation of the simple tapered chain (Fig. 2.2, 2.3).

E_K = KE_out/KE_in of a cascade of independent binary collisions, lossless
(eq. 2.7) and with a fractional loss E_L per collision (eq. 2.10), with the
impulse at the large end (Fig. 2.2) or the small end (Fig. 2.3).
"""
from __future__ import annotations

import numpy as np

from ..common import Coefficient, FigureResult, long_table, new_figure, pcolor


def hard_sphere_surfaces(ctx) -> FigureResult:
    """Fig. 2.2: E_K(N, q, E_L) of the hard-sphere cascade, eq. 2.7 and 2.10."""
    from discrete import hardsphere

    grains, tapers = np.arange(3, 21), np.linspace(0.0, 0.1, 21)
    losses = (0.0, 0.02, 0.05, 0.1)
    fig, ax = new_figure(1, len(losses))
    values = {}
    n_grid, q_grid = np.meshgrid(grains, tapers, indexing="ij")
    for k, loss in enumerate(losses):
        e_k = hardsphere.simple_lossy(n_grid, q_grid, loss) if loss else hardsphere.simple_lossless(n_grid, q_grid)
        values[f"E_K_EL{loss:g}"] = e_k
        pcolor(ax[0, k], tapers, grains, e_k, xlabel="q", ylabel="N", title=f"E_L = {loss:g}", vmin=0, vmax=1)
    e20 = float(hardsphere.simple_lossless(20, 0.1))
    return FigureResult(fig, {"": long_table(["N", "q"], [grains, tapers], values)},
                        [Coefficient("E_K(N=20, q=0.1, E_L=0) hard sphere", e20, None, "eq. 2.7")])


def hard_sphere_reversed(ctx) -> FigureResult:
    """Fig. 2.3: lossless hard-sphere E_K(N, q) with the impulse at the small end."""
    from discrete import hardsphere

    grains, tapers = np.arange(3, 21), np.linspace(0.0, 0.1, 21)
    n_grid, q_grid = np.meshgrid(grains, tapers, indexing="ij")
    e_k = hardsphere.simple_lossless(n_grid, q_grid, small_end=True)
    fig, ax = new_figure(1, 1, width=5.0, height=4.0)
    pcolor(ax[0, 0], tapers, grains, e_k, xlabel="q", ylabel="N", title="impulse at the small end")
    return FigureResult(fig, {"": long_table(["N", "q"], [grains, tapers], {"E_K": e_k})},
                        [Coefficient("E_K(N=20, q=0.1) reversed", float(e_k[-1, -1]), None)])
