"""Seed §2.3.2: the numerical E_K and F_N surfaces (Fig. 2.8, 2.9) and the hard-sphere gap (Fig. 2.10).

E_K = KE_out/KE_in (first peak of the tail grain) over N × q for several ω;
one grid of runs serves the three figures.
"""
from __future__ import annotations

import numpy as np

from discrete.analysis import weibull
from discrete.analysis.surfaces import surface

from ..common import Coefficient, FigureResult, base_scene, long_table, new_figure, pcolor


def _surface_axes(ctx):
    if ctx.reduced:
        return [3, 5, 8, 12, 20], [0.0, 0.05, 0.1], [0.0, 0.1]
    return list(range(3, 21)), [k / 100 for k in range(11)], [0.0, 0.05, 0.1]


def _stc_surface(ctx):
    grains, tapers, omegas = _surface_axes(ctx)
    return grains, tapers, omegas, surface(base_scene(), {"contact.restitution": omegas, "chain.grains": grains,
                                                          "chain.taper": tapers})


def _surface_figure(ctx, quantity: str, title: str) -> FigureResult:
    grains, tapers, omegas, data = ctx.memo("stc_surface", lambda: _stc_surface(ctx))
    fig, ax = new_figure(1, len(omegas))
    for k, w in enumerate(omegas):
        pcolor(ax[0, k], tapers, grains, data[quantity][k], xlabel="q", ylabel="N", title=f"{title}, ω = {w:g}")
    table = long_table(["omega", "N", "q"], [omegas, grains, tapers], {q: data[q] for q in ("E_K", "F_out_kN", "F_N")})
    return FigureResult(fig, {"": table}), grains, tapers, omegas, data


def energy_surfaces(ctx) -> FigureResult:
    """Fig. 2.8: numerical E_K(N, q) for several ω (first peak of the tail grain)."""
    result, grains, tapers, omegas, data = _surface_figure(ctx, "E_K", "E_K")
    e = data["E_K"][0]
    result.coefficients = [
        Coefficient("E_K(N=3, q=0, ω=0)", float(e[grains.index(3), 0]), 0.40, "seed: 'approximately 40 %'"),
        Coefficient("E_K(N=20, q=0, ω=0)", float(e[grains.index(20), 0]), weibull.SEED_A, "seed: A of eq. 2.17")]
    return result


def force_surfaces(ctx) -> FigureResult:
    """Fig. 2.9: F_N(N, q) = F_out/F_in for several ω (F_in: head grain straight on the wall)."""
    result, grains, tapers, omegas, data = _surface_figure(ctx, "F_N", "F_N")
    ratio = float(np.nanmean(data["F_N"] / data["E_K"]))
    result.coefficients = [Coefficient("mean F_N/E_K over the grid", ratio, 2.0,
                                       "seed: 'F_N appears twice E_K', its normalisation is not stated")]
    return result


def hard_sphere_difference(ctx) -> FigureResult:
    """Fig. 2.10: hard-sphere (eq. 2.7) minus numerical E_K(N, q) at ω = 0."""
    from discrete import hardsphere

    grains, tapers, omegas, data = ctx.memo("stc_surface", lambda: _stc_surface(ctx))
    n_grid, q_grid = np.meshgrid(grains, tapers, indexing="ij")
    hs = hardsphere.simple_lossless(n_grid, q_grid)
    diff = hs - data["E_K"][0]
    fig, ax = new_figure(1, 1, width=5.0, height=4.0)
    pcolor(ax[0, 0], tapers, grains, diff, xlabel="q", ylabel="N", title="E_K hard sphere − numerical", cmap="coolwarm")
    table = long_table(["N", "q"], [grains, tapers], {"E_K_hard_sphere": hs, "E_K_numerical": data["E_K"][0], "difference": diff})
    return FigureResult(fig, {"": table}, [Coefficient("max |difference|", float(np.abs(diff).max()), None)])
