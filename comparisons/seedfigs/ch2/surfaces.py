"""Seed §2.3.2: the numerical E_K and F_N surfaces (Fig. 2.8, 2.9) and the hard-sphere gap (Fig. 2.10).

E_K = KE_out/KE_in (first peak of the tail grain) and the force ratios over
N × q for several ω: the seed's F_N (net force on the tail grain over that on
the head grain) and the tail wall's F_out/F_in; one grid of runs, each with
its contact forces recorded at every step, serves the three figures.
"""
from __future__ import annotations

import numpy as np

from discrete.analysis import weibull
from discrete.analysis.surfaces import surface

from ..common import Coefficient, FigureResult, about, base_scene, long_table, new_figure, pcolor, within


def _surface_axes(ctx):
    if ctx.reduced:
        return [3, 5, 8, 12, 20], [0.0, 0.05, 0.1], [0.0, 0.1]
    return list(range(3, 21)), [k / 100 for k in range(11)], [0.0, 0.05, 0.1]


def _stc_surface(ctx):
    grains, tapers, omegas = _surface_axes(ctx)
    return grains, tapers, omegas, surface(base_scene(), {"contact.restitution": omegas, "chain.grains": grains,
                                                          "chain.taper": tapers}, net_forces=True)


def _surface_table(omegas, grains, tapers, data) -> dict:
    return long_table(["omega", "N", "q"], [omegas, grains, tapers],
                      {q: data[q] for q in ("E_K", "F_out_kN", "F_N", "F_N_wall", "F_tail_net_kN", "F_head_net_kN")})


def energy_surfaces(ctx) -> FigureResult:
    """Fig. 2.8: numerical E_K(N, q) for several ω (first peak of the tail grain)."""
    grains, tapers, omegas, data = ctx.memo("stc_surface", lambda: _stc_surface(ctx))
    fig, ax = new_figure(1, len(omegas))
    for k, w in enumerate(omegas):
        pcolor(ax[0, k], tapers, grains, data["E_K"][k], xlabel="q", ylabel="N", title=f"E_K, ω = {w:g}")
    e = data["E_K"][0]
    coefficients = [
        Coefficient("E_K(N=3, q=0, ω=0)", float(e[grains.index(3), 0]),
                    about(0.40, 0.02, "§2.3.2", "'reduces the output kinetic energy to approximately 40 %'")),
        Coefficient("E_K(N=20, q=0, ω=0)", float(e[grains.index(20), 0]),
                    about(weibull.SEED_A, 5e-4, "eq. 2.17", "A = E_K(N = 20, q = 0, ω = 0), fitted to the seed's runs"))]
    return FigureResult(fig, {"": _surface_table(omegas, grains, tapers, data)}, coefficients)


#: "F_N appears to be twice E_K" (§2.3.2), read as 1.5–2.5 E_K.
TWICE = 0.5
#: "can be approximated linearly" in q (§2.3.2), read as a straight line within 0.02 in F_N
#: (3 % of F_N at q = 0, where F_N = 0.64–0.74).
LINEAR = 0.02


def linear_residual(tapers, f_n: np.ndarray) -> float:
    """Largest |F_N − its straight-line fit in q| over every (ω, N) row of ``f_n`` (ω × N × q)."""
    q = np.asarray(tapers, float)
    rows = np.asarray(f_n).reshape(-1, q.size)
    return float(max(np.abs(np.polyval(np.polyfit(q, y, 1), q) - y).max() for y in rows))


def force_surfaces(ctx) -> FigureResult:
    """Fig. 2.9: the seed's F_N(N, q) for several ω (top) and the tail-wall force ratio F_N_wall (bottom).

    F_N = first peak of the net force pushing the tail grain into the wall /
    first peak of the net force stopping the head grain (§2.3.2, Appendix E);
    F_N_wall = F_out/F_in, the force on the wall over the head grain's direct hit
    (discrete/analysis/surfaces.py).
    """
    grains, tapers, omegas, data = ctx.memo("stc_surface", lambda: _stc_surface(ctx))
    fig, ax = new_figure(2, len(omegas))
    for k, w in enumerate(omegas):
        pcolor(ax[0, k], tapers, grains, data["F_N"][k], xlabel="q", ylabel="N", title=f"F_N (seed's), ω = {w:g}")
        pcolor(ax[1, k], tapers, grains, data["F_N_wall"][k], xlabel="q", ylabel="N",
               title=f"F_out/F_in (tail wall), ω = {w:g}")
    ratio, wall = data["F_N"] / data["E_K"], data["F_N_wall"] / data["E_K"]
    coefficients = [Coefficient(f"mean F_N/E_K over N, q at ω = {w:g}", float(ratio[k].mean()),
                                about(2.0, TWICE, "§2.3.2", "'the magnitude of F_N appears to be twice that of E_K'"),
                                f"range {ratio[k].min():.3g}–{ratio[k].max():.3g}")
                    for k, w in enumerate(omegas)]
    coefficients += [
        Coefficient("max |F_N − straight line in q| over ω, N", linear_residual(tapers, data["F_N"]),
                    within(0.0, LINEAR, "§2.3.2", "'can be approximated linearly throughout the parameter space', "
                                                  f"read as within {LINEAR:g}")),
        Coefficient("mean F_N_wall/E_K over the grid (the tail wall's force)", float(np.nanmean(wall)), None,
                    f"range {np.nanmin(wall):.3g}–{np.nanmax(wall):.3g}: the wall feels more than the seed's F_out")]
    j = grains.index(20)
    coefficients += [
        Coefficient("N = 20, q = 0, ω = 0: the seed's F_out, net force on the tail grain (kN)",
                    float(data["F_tail_net_kN"][0, j, 0]), None, "Ti6Al4V, 10 m/s"),
        Coefficient("N = 20, q = 0, ω = 0: force on the tail wall F_out_kN", float(data["F_out_kN"][0, j, 0]), None),
        Coefficient("N = 20, q = 0, ω = 0: the head grain's first net-force peak (kN)",
                    float(data["F_head_net_kN"][0, j, 0]), None, "the normalisation of F_N")]
    return FigureResult(fig, {"": _surface_table(omegas, grains, tapers, data)}, coefficients)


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
    return FigureResult(fig, {"": table}, [Coefficient("max |difference|", float(np.abs(diff).max()), None,
                                                       "hard spheres bound the soft chain from above")])
