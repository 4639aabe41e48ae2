"""Seed §2.4: the E_K(ω, q) model of eq. 2.16 fitted to N = 20 (Fig. 2.26), beside the seed's eq. 2.17."""
from __future__ import annotations

import numpy as np

from discrete.analysis import weibull
from discrete.analysis.surfaces import surface

from ..common import Coefficient, FigureResult, about, base_scene, keys, long_table, new_figure, pcolor, within

#: The seed's model as a whole should describe N = 20 chains to this (absolute) E_K.
MODEL_TOLERANCE = 5e-3
POLYNOMIAL_MISMATCH = ("the data fix B(q)·q^1.5 and D(q)·ω, not the ten polynomial coefficients one by one; the "
                       "seed's model as a whole agrees with our runs (max |seed eq. 2.17 − simulation| below)")


def _polynomial_seed(value: float):
    return about(value, 0.1 * abs(value), "eq. 2.17", "±10 %")


def weibull_fit(ctx) -> FigureResult:
    """Fig. 2.26: E_K(ω, q) at N = 20: simulation, our fit of eq. 2.16 and the seed's eq. 2.17."""
    if ctx.reduced:
        q_pct, omegas = np.arange(0, 11, 2), np.array([0.0, 0.05, 0.1])
    else:
        q_pct, omegas = np.arange(0, 11), np.round(np.arange(0, 11) * 0.01, 2)
    data = surface(base_scene(**keys(grains=20)), {"chain.taper": list(q_pct / 100.0), "contact.restitution": list(omegas)})
    e_k = data["E_K"]
    qq, ww = np.meshgrid(q_pct, omegas, indexing="ij")
    prefactor, b_poly, d_poly = weibull.fit_ek_model(qq, ww, e_k)
    ours = weibull.ek_model(qq, ww, prefactor=prefactor, b_poly=b_poly, d_poly=d_poly)
    seed = weibull.seed_ek_model(qq, ww)
    fig, ax = new_figure(1, 4, width=3.6, height=3.0)
    for a, z, title in zip(ax[0], (e_k, ours, seed), ("simulation", "fit of eq. 2.16", "seed eq. 2.17")):
        pcolor(a, omegas, q_pct, z, xlabel="ω", ylabel="q (%)", title=title, vmin=0.0, vmax=float(e_k.max()))
    pcolor(ax[0, 3], omegas, q_pct, seed - e_k, xlabel="ω", ylabel="q (%)", title="seed model − simulation", cmap="coolwarm")
    coefficients = [Coefficient("A = E_K(N=20, q=0, ω=0)", prefactor, about(weibull.SEED_A, 5e-4, "eq. 2.17"))]
    powers = range(len(b_poly) - 1, -1, -1)
    coefficients += [Coefficient(f"B: coefficient of q^{p}", float(b), _polynomial_seed(s), mismatch=POLYNOMIAL_MISMATCH)
                     for p, b, s in zip(powers, b_poly, weibull.SEED_B)]
    coefficients += [Coefficient(f"D: coefficient of q^{p}", float(d), _polynomial_seed(s), mismatch=POLYNOMIAL_MISMATCH)
                     for p, d, s in zip(powers, d_poly, weibull.SEED_D)]
    coefficients += [Coefficient("max |our fit − simulation|", float(np.abs(ours - e_k).max()), None),
                     Coefficient("max |seed eq. 2.17 − simulation|", float(np.abs(seed - e_k).max()),
                                 within(0.0, MODEL_TOLERANCE, "eq. 2.17", "the seed's fit to its own N = 20 runs, read "
                                        f"as within {MODEL_TOLERANCE:g} (1.4 % of A)", value=0.0),
                                 "q in per cent, ω as a fraction")]
    table = long_table(["q_percent", "omega"], [q_pct, omegas], {"E_K": e_k, "E_K_fit": ours, "E_K_seed_model": seed})
    return FigureResult(fig, {"": table}, coefficients)
