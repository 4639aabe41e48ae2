"""Seed §2.3.4: the virial theorem, for the whole chain and per grain (Fig. 2.17–2.21).

⟨KE⟩/E = n/(n + 2) (eq. 2.11) against N and n (Fig. 2.17, 2.18); each grain's
time-averaged KE against (n/(n + 2))/N (eq. 2.12) on the grid of Fig. 2.11
(Fig. 2.19–2.21).
"""
from __future__ import annotations

import numpy as np

from discrete.analysis import grain_average_upto, time_average, virial_kinetic_fraction, virial_per_grain

from ..common import Coefficient, FigureResult, about, base_scene, keys, label, long_table, new_figure, record, within
from .partition import GRID_N, GRID_Q, grid_runs

#: Time averages over ≥ 1000 µs reach n/(n + 2) to 1 % (tests/discrete/test_analysis.py), the seed's "agree".
VIRIAL_TOLERANCE = 0.01


def _virial_runs(ctx):
    """⟨KE⟩/E over runs of 2000 µs (1 % of n/(n+2) needs ~1000 µs for N = 10, tests/discrete/test_analysis.py)."""
    if ctx.reduced:
        grains, exponents, duration = (1, 3, 10), (2.0, 2.5, 4.0), 1000.0
    else:
        grains, exponents, duration = (1, 2, 3, 5, 8, 10, 14, 20), (2.0, 2.5, 3.0, 3.5, 4.0, 5.0), 2000.0
    mean = np.empty((len(exponents), len(grains)))
    for i, n in enumerate(exponents):
        for j, g in enumerate(grains):
            r = record(base_scene(**keys(grains=g, taper=0.0, exponent=n)), duration_us=duration, interval_us=0.5,
                       series=("energy",))
            s = r.series["energy"]
            mean[i, j] = time_average(s.column("KE_J"), s.t_us) / r.observables.KE_in_J
    return np.array(grains), np.array(exponents), mean


def virial_vs_grains(ctx) -> FigureResult:
    """Fig. 2.17: ⟨KE⟩/E versus N for several n (q = 0)."""
    grains, exponents, mean = ctx.memo("virial", lambda: _virial_runs(ctx))
    fig, ax = new_figure(1, 1, width=5.5, height=4.0)
    for i, n in enumerate(exponents):
        line = ax[0, 0].plot(grains, mean[i], "o-", label=f"n = {n:g}")[0]
        ax[0, 0].axhline(virial_kinetic_fraction(n), color=line.get_color(), ls="--", lw=0.7)
    ax[0, 0].set(xlabel="N", ylabel="⟨KE⟩/E")
    ax[0, 0].legend(fontsize="small")
    worst = float(np.max(np.abs(mean / virial_kinetic_fraction(exponents)[:, None] - 1.0)))
    return FigureResult(fig, {"": long_table(["n", "N"], [exponents, grains], {"mean_ke_over_E": mean})},
                        [Coefficient("max |⟨KE⟩/(n/(n+2)) − 1| over n, N", worst,
                                    within(0.0, VIRIAL_TOLERANCE, "§2.3.4, Fig. 2.17", "⟨KE⟩ 'is independent of N' and "
                                           "agrees with eq. 2.11; read as within 1 %", value=0.0))])


def virial_vs_exponent(ctx) -> FigureResult:
    """Fig. 2.18: ⟨KE⟩/E (mean over N) versus n with n/(n + 2) (eq. 2.11)."""
    grains, exponents, mean = ctx.memo("virial", lambda: _virial_runs(ctx))
    fig, ax = new_figure(1, 1, width=5.0, height=4.0)
    nn = np.linspace(exponents.min(), exponents.max(), 100)
    ax[0, 0].plot(np.repeat(exponents, grains.size), mean.ravel(), "o", mfc="none", label="simulation")
    ax[0, 0].plot(nn, virial_kinetic_fraction(nn), "--", label="n/(n + 2)")
    ax[0, 0].set(xlabel="n", ylabel="⟨KE⟩/E")
    ax[0, 0].legend()
    coefficients = [Coefficient(f"⟨KE⟩/E at n = {n:g} (mean over N)", float(mean[i].mean()),
                                about(virial_kinetic_fraction(n), VIRIAL_TOLERANCE * virial_kinetic_fraction(n),
                                      "eq. 2.11", "n/(n + 2), within 1 %" + ("; its text: 0.55" if n == 2.5 else "")))
                    for i, n in enumerate(exponents)]
    table = {"n": exponents, "mean_ke_over_E": mean.mean(axis=1), "virial": virial_kinetic_fraction(exponents)}
    return FigureResult(fig, {"": table}, coefficients)


def _grain_partition(ctx, stop_us: float) -> FigureResult:
    runs = ctx.memo("grid_runs", lambda: grid_runs(ctx))
    fig, ax = new_figure(len(GRID_Q), len(GRID_N), width=3.0, height=2.2)
    table = {"grain": np.arange(1, max(GRID_N) + 1)}
    spread = []
    for (n, q), r in runs.items():
        s = r.series["kinetic_energy"]
        avg = grain_average_upto(s.values, s.t_us, stop_us, r.observables.KE_in_J)
        a = ax[GRID_Q.index(q), GRID_N.index(n)]
        a.bar(np.arange(1, n + 1), avg)
        a.axhline(virial_per_grain(2.5, n), color="r")
        a.set(title=f"N = {n}, q = {label(q)}", xlabel="grain")
        padded = np.full(max(GRID_N), np.nan)
        padded[:n] = avg
        table[f"mean_ke_N{n}_q{label(q)}"] = padded
        spread.append(float(np.max(np.abs(avg / virial_per_grain(2.5, n) - 1.0))))
    r20 = runs[(20, 0.0)]
    s20 = r20.series["kinetic_energy"]
    worst_q0_n20 = float(np.max(np.abs(grain_average_upto(s20.values, s20.t_us, stop_us, 1.0)
                                       / r20.observables.KE_in_J / virial_per_grain(2.5, 20) - 1.0)))
    return FigureResult(fig, {"": table}, [
        Coefficient(f"max relative deviation from eq. 2.12, N = 20, q = 0, to {stop_us:g} µs", worst_q0_n20, None),
        Coefficient(f"max relative deviation from eq. 2.12 over the grid, to {stop_us:g} µs", max(spread), None,
                    "seed: short chains with large q do not share equally")])


def grain_partition_100(ctx) -> FigureResult:
    """Fig. 2.19: time-averaged KE per grain over 0–100 µs vs (n/(n+2))/N (eq. 2.12)."""
    return _grain_partition(ctx, 100.0)


def grain_partition_500(ctx) -> FigureResult:
    """Fig. 2.20: as Fig. 2.19 over 0–500 µs."""
    return _grain_partition(ctx, 500.0)


def grain_partition_1000(ctx) -> FigureResult:
    """Fig. 2.21: as Fig. 2.19 over 0–1000 µs."""
    return _grain_partition(ctx, 1000.0)
