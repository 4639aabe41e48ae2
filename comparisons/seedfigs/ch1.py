"""Chapter 1 of the seed: the reduced problems (§1.4).

- 1.2 phase space of ẍ + x^(n−1) = 0 from the first integral (eq. 1.8);
- 1.3 one grain between elastic walls, n = 2 and 2.5: KE, phase space, force;
- 1.4 half period versus speed for several n, fitted by T/2 = A(n)·v^(−x(n))
  (eq. 1.10), beside the exact quarter-period integral (eq. 1.9);
- 1.5 x(n) and A(n) with the seed's fitting forms (x = (n − 2)/n,
  A = α·exp(−βn) + γ, eq. 1.11);
- 1.6, 1.8 two grains between walls: velocity and position phase spaces and
  the overlap over the first 120 µs (1.7 is a cartoon, not a computation).
"""
from __future__ import annotations

import numpy as np

from discrete.analysis import fit_power_law, half_period_exact_us, half_periods_us
from discrete.analysis.fluctuations import exponential_plateau, fit_exponential_plateau

from taperchain.model.scene import chain_of

from .common import Coefficient, FigureResult, about, base_scene, keys, new_figure, record, within

#: x(n) = (n − 2)/n is exact (eq. 1.9); our fit of four speeds reproduces it to round-off, so a
#: tolerance of 1e-4 still catches a wrong exponent or a mis-measured half period.
X_TOLERANCE = 1e-4


def phase_space_analytic(ctx) -> FigureResult:
    """Fig. 1.2: ẋ = ±√(v0² − (2/n)|x|ⁿ) for n = 2, 2.5 (arbitrary units)."""
    fig, ax = new_figure(1, 2)
    columns = {}
    for k, n in enumerate((2.0, 2.5)):
        for v0 in (0.25, 0.5, 1.0, 1.5):
            x_m = (n * v0**2 / 2.0) ** (1.0 / n)
            x = x_m * np.sin(np.linspace(-np.pi / 2, np.pi / 2, 201))
            v = np.sqrt(np.clip(v0**2 - 2.0 / n * np.abs(x) ** n, 0.0, None))
            ax[0, k].plot(np.concatenate((x, x[::-1])), np.concatenate((v, -v[::-1])), label=f"v0 = {v0:g}")
            columns[f"x_n{n:g}_v{v0:g}"], columns[f"xdot_n{n:g}_v{v0:g}"] = x, v
        ax[0, k].set(title=f"n = {n:g}", xlabel="x", ylabel="ẋ")
        ax[0, k].legend(fontsize="small")
    return FigureResult(fig, {"": columns})


def single_grain(ctx) -> FigureResult:
    """Fig. 1.3: one grain between elastic walls at 10 m/s, n = 2 and 2.5."""
    fig, ax = new_figure(1, 3)
    tables, coefficients, periods = {}, [], {}
    for n in (2.0, 2.5):
        scene = base_scene(**keys(grains=1, exponent=n))
        chain_probe = chain_of(scene)
        a = chain_probe.wall_strength("tail")
        half = half_period_exact_us(chain_probe.masses_mg[0], a, 0.01, n)
        result = record(scene, duration_us=3.0 * 2.0 * half, interval_us=half / 400.0,
                        series=("positions", "velocities", "kinetic_energy"))
        t = result.series["positions"].t_us
        u = result.series["positions"].values[:, 0] - result.chain.centres_mm[0]
        v = result.series["velocities"].values[:, 0]
        force = n * a * np.abs(u) ** (n - 1.0) * -np.sign(u)
        ke = result.series["kinetic_energy"].values[:, 0] / result.observables.KE_in_J
        ax[0, 0].plot(t, ke, label=f"n = {n:g}")
        ax[0, 1].plot(u, v, label=f"n = {n:g}")
        ax[0, 2].plot(u, force, label=f"n = {n:g}")
        tables[f"n{n:g}"] = {"t_us": t, "u_mm": u, "v_m_s": v, "ke_over_ke_in": ke, "F_kN": force}
        periods[n] = float(2.0 * half_periods_us(t, u).mean())
        coefficients.append(Coefficient(f"T (n = {n:g}, 10 m/s) µs", periods[n], None,
                                        f"exact eq. 1.9: {2.0 * half:.4g} µs"))
    coefficients.append(Coefficient("T(n = 2.5)/T(n = 2), 10 m/s", periods[2.5] / periods[2.0],
                                    within(1.0, np.inf, "§1.4.1, Fig. 1.3(a)", "'in the anharmonic case the period is longer'")))
    ax[0, 0].set(xlabel="t (µs)", ylabel="KE/KE_in", title="(a)")
    ax[0, 1].set(xlabel="u (mm)", ylabel="v (m/s)", title="(b)")
    ax[0, 2].set(xlabel="u (mm)", ylabel="F (kN)", title="(c)")
    for a_ in ax[0]:
        a_.legend(fontsize="small")
    return FigureResult(fig, {"": tables["n2.5"], "n2": tables["n2"]}, coefficients)


def _half_period_data(ctx):
    """Rows (n, v in mm/µs, measured T/2, exact T/2) on the grid n × v (Fig. 1.4 and 1.5).

    Speeds in mm/µs, the seed's units: then A(n) decays with n as the seed
    says (in m/s it would grow, A scaling by 1000^x(n)).
    """
    if ctx.reduced:
        exponents, speeds = (2.0, 2.5, 3.0, 4.0), (2.0, 10.0, 50.0)
    else:
        exponents, speeds = (2.0, 2.25, 2.5, 3.0, 3.5, 4.0, 5.0), (1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0)
    rows = []
    for n in exponents:
        for v in speeds:
            scene = base_scene(**keys(grains=1, exponent=n, velocity=v))
            probe = chain_of(scene)
            exact = half_period_exact_us(probe.masses_mg[0], probe.wall_strength("tail"), v / 1000.0, n)
            result = record(scene, duration_us=4.2 * exact, interval_us=exact / 1000.0, series=("positions",))
            positions = result.series["positions"]
            u = positions.values[:, 0] - result.chain.centres_mm[0]
            rows.append((n, v / 1000.0, float(half_periods_us(positions.t_us, u)[:4].mean()), exact))
    return np.array(rows)


def half_period_vs_speed(ctx) -> FigureResult:
    """Fig. 1.4: T/2 versus v for several n with the fits T/2 = A·v^(−x)."""
    data = ctx.memo("half_periods", lambda: _half_period_data(ctx))
    fig, ax = new_figure(1, 1, width=5.0, height=4.0)
    coefficients = []
    for n in np.unique(data[:, 0]):
        d = data[data[:, 0] == n]
        amplitude, x = fit_power_law(d[:, 1], d[:, 2])
        line = ax[0, 0].loglog(d[:, 1], d[:, 2], "o", label=f"n = {n:g}")[0]
        v = np.geomspace(d[:, 1].min(), d[:, 1].max(), 50)
        ax[0, 0].loglog(v, amplitude * v**-x, "--", color=line.get_color())
        coefficients.append(Coefficient(f"x(n = {n:g})", x, about((n - 2.0) / n, X_TOLERANCE, "eq. 1.10, 1.11",
                                                                  "x = (n − 2)/n")))
    ax[0, 0].set(xlabel="v_i (mm/µs)", ylabel="T/2 (µs)", title="half period, one grain between walls")
    ax[0, 0].legend(fontsize="small")
    table = {"n": data[:, 0], "v_mm_us": data[:, 1], "half_period_us": data[:, 2], "half_period_exact_us": data[:, 3]}
    return FigureResult(fig, {"": table}, coefficients)


def half_period_coefficients(ctx) -> FigureResult:
    """Fig. 1.5: x(n) and A(n) from the fits of Fig. 1.4; A(n) = α·exp(−βn) + γ."""
    data = ctx.memo("half_periods", lambda: _half_period_data(ctx))
    exponents = np.unique(data[:, 0])
    fits = np.array([fit_power_law(data[data[:, 0] == n, 1], data[data[:, 0] == n, 2]) for n in exponents])
    alpha, beta, gamma = fit_exponential_plateau(exponents, fits[:, 0], p0=(fits[0, 0] * np.exp(2.0), 1.0, fits[-1, 0]))
    fig, ax = new_figure(1, 2)
    nn = np.linspace(exponents.min(), exponents.max(), 100)
    ax[0, 0].plot(exponents, fits[:, 1], "o", label="fit of Fig. 1.4")
    ax[0, 0].plot(nn, (nn - 2.0) / nn, "--", label="(n − 2)/n")
    ax[0, 0].set(xlabel="n", ylabel="x(n)")
    ax[0, 1].plot(exponents, fits[:, 0], "o", label="fit of Fig. 1.4")
    ax[0, 1].plot(nn, exponential_plateau(nn, alpha, beta, gamma), "--", label="α·exp(−βn) + γ")
    ax[0, 1].set(xlabel="n", ylabel="A(n) (µs·(mm/µs)^x)")
    for a_ in ax[0]:
        a_.legend(fontsize="small")
    worst = float(np.max(np.abs(fits[:, 1] - (exponents - 2.0) / exponents)))
    coefficients = [Coefficient("α (A(n), v in mm/µs, T in µs)", alpha, None, "seed prints it only in its Fig. 1.5"),
                    Coefficient("β", beta, None, "seed prints it only in its Fig. 1.5"),
                    Coefficient("γ", gamma, None, "seed prints it only in its Fig. 1.5"),
                    Coefficient("max |x(n) − (n − 2)/n|", worst, within(0.0, X_TOLERANCE, "eq. 1.11", "x = (n − 2)/n",
                                                                       value=0.0))]
    table = {"n": exponents, "A": fits[:, 0], "x": fits[:, 1], "x_theory": (exponents - 2.0) / exponents}
    return FigureResult(fig, {"": table}, coefficients)


def _two_grains(ctx):
    return record(base_scene(**keys(grains=2, taper=0.0)), duration_us=120.0, interval_us=0.02,
                  series=("positions", "velocities", "contact_forces"))


def two_grain_phase_space(ctx) -> FigureResult:
    """Fig. 1.6: velocity and position phase spaces of two grains, first 120 µs."""
    result = ctx.memo("two_grains", lambda: _two_grains(ctx))
    t = result.series["positions"].t_us
    u = result.series["positions"].values - result.chain.centres_mm[None, :]
    v = result.series["velocities"].values
    fig, ax = new_figure(1, 2, width=4.5, height=4.0)
    ax[0, 0].plot(v[:, 0], v[:, 1], lw=0.8)
    ax[0, 0].set(xlabel="v_head (m/s)", ylabel="v_tail (m/s)", title="(a) velocity")
    ax[0, 1].plot(u[:, 0], u[:, 1], lw=0.8)
    ax[0, 1].set(xlabel="u_head (mm)", ylabel="u_tail (mm)", title="(b) position")
    table = {"t_us": t, "v_head_m_s": v[:, 0], "v_tail_m_s": v[:, 1], "u_head_mm": u[:, 0], "u_tail_mm": u[:, 1]}
    return FigureResult(fig, {"": table}, [Coefficient("max |v_tail| (m/s)", float(np.abs(v[:, 1]).max()), None)])


def two_grain_overlap(ctx) -> FigureResult:
    """Fig. 1.8: overlap of the two grains as a percentage of R₁ + R₂ = 10 mm."""
    result = ctx.memo("two_grains", lambda: _two_grains(ctx))
    t = result.series["positions"].t_us
    u = result.series["positions"].values - result.chain.centres_mm[None, :]
    overlap_pct = 100.0 * (u[:, 0] - u[:, 1]) / float(result.chain.radii_mm.sum())
    fig, ax = new_figure(1, 1, width=6.0)
    ax[0, 0].plot(t, overlap_pct)
    ax[0, 0].axhline(0.0, color="k", lw=0.5)
    ax[0, 0].set(xlabel="t (µs)", ylabel="δ/(R₁+R₂) (%)")
    closed = overlap_pct > 0
    openings = int(np.count_nonzero(closed[:-1] & ~closed[1:]))
    coefficients = [Coefficient("max δ/(R₁+R₂) (%)", float(overlap_pct.max()), None),
                    Coefficient("losses of contact in 120 µs", openings, None, "seed: at G, J and the start of F")]
    return FigureResult(fig, {"": {"t_us": t, "overlap_percent": overlap_pct}}, coefficients)
