"""Seed §2.3.4: velocity distributions and the relaxation to quasi-equilibrium (Fig. 2.15, 2.16, 2.25).

Each grain's velocity binned over a long run with a Gaussian fit (Fig. 2.15,
2.16), and |v|max(t) over the grains with the fit of eq. 2.15 (Fig. 2.25).
"""
from __future__ import annotations

import numpy as np

from discrete.analysis import fit_gaussian, fit_relaxation, max_speed, velocity_histogram, virial_per_grain
from discrete.analysis.distributions import gaussian, relaxation_model

from ..common import Coefficient, FigureResult, base_scene, keys, new_figure, record


def _velocity_distribution(ctx, grains: int) -> FigureResult:
    duration = 1000.0 if ctx.reduced else 10000.0
    r = record(base_scene(**keys(grains=grains, taper=0.0)), duration_us=duration, interval_us=0.2, series=("velocities",))
    s = r.series["velocities"]
    v = s.values[s.t_us > 0.1 * duration]   # drop the first tenth: the transient
    cols = 4 if grains > 4 else grains
    rows = -(-grains // cols)
    fig, ax = new_figure(rows, cols, width=2.6, height=2.0)
    table, coefficients = {}, []
    expected = np.sqrt(2.0 * virial_per_grain(2.5, grains) * r.observables.KE_in_J / r.chain.masses_mg) * 1000.0
    for i in range(grains):
        centres, counts = velocity_histogram(v[:, i], bins=50, limit_m_s=10.0)
        amplitude, mean, sigma = fit_gaussian(centres, counts)
        a = ax[i // cols, i % cols]
        a.bar(centres, counts, width=centres[1] - centres[0], alpha=0.6)
        a.plot(centres, gaussian(centres, amplitude, mean, sigma), "r-", lw=1)
        a.set(title=f"grain {i + 1}", xlabel="v (m/s)")
        table["v_m_s"] = centres
        table[f"counts_grain{i + 1}"] = counts
        table[f"gauss_grain{i + 1}"] = gaussian(centres, amplitude, mean, sigma)
        if i in (0, grains // 2, grains - 1):
            coefficients.append(Coefficient(f"σ grain {i + 1} (m/s)", sigma, None,
                                            f"equal share of ⟨KE⟩ (eq. 2.12) would give {expected[i]:.3g} m/s"))
    for j in range(grains, rows * cols):
        ax[j // cols, j % cols].set_visible(False)
    return FigureResult(fig, {"": table}, coefficients)


def velocity_distribution_n4(ctx) -> FigureResult:
    """Fig. 2.15: velocity histograms (50 bins on ±10 m/s) with Gaussian fits, N = 4, q = 0, 10 ms."""
    return _velocity_distribution(ctx, 4)


def velocity_distribution_n20(ctx) -> FigureResult:
    """Fig. 2.16: as Fig. 2.15 with N = 20."""
    return _velocity_distribution(ctx, 20)


def max_speed_relaxation(ctx) -> FigureResult:
    """Fig. 2.25: |v|max(t) (10 µs block maxima) for N = 16, 18, 20, 50 with the fit of eq. 2.15."""
    duration = 1000.0 if ctx.reduced else 10000.0
    chains = (16, 20) if ctx.reduced else (16, 18, 20, 50)
    fig, ax = new_figure(len(chains), 1, width=7.0, height=1.8, sharex=True)
    table, coefficients = {}, []
    for k, g in enumerate(chains):
        r = record(base_scene(**keys(grains=g, taper=0.0)), duration_us=duration, interval_us=0.2, series=("velocities",))
        s = r.series["velocities"]
        vmax = max_speed(s.values)
        block = 50  # 10 µs of 0.2 µs samples
        m = vmax.size // block
        t_b = s.t_us[: m * block].reshape(m, block).mean(axis=1)
        v_b = vmax[: m * block].reshape(m, block).max(axis=1)
        table["t_us"] = t_b
        table[f"vmax_m_s_N{g}"] = v_b
        ax[k, 0].plot(t_b, v_b, ".", ms=2)
        try:
            params = fit_relaxation(t_b, v_b)
            ax[k, 0].plot(t_b, relaxation_model(t_b, *params), "r-")
            coefficients += [Coefficient(f"N = {g}: eq. 2.15 {name}", p, None, "seed: fits poor (large scatter)")
                             for name, p in zip(("A (m/s)", "B (m/s)", "σ (µs)"), params)]
        except RuntimeError:
            coefficients.append(Coefficient(f"N = {g}: eq. 2.15 fit", np.nan, None, "failed; seed: fits poor (large scatter)"))
        ax[k, 0].set(ylabel="|v|max (m/s)", title=f"N = {g}")
    ax[-1, 0].set(xlabel="t (µs)")
    return FigureResult(fig, {"": table}, coefficients)
