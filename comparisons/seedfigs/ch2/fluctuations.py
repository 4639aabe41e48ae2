"""Seed §2.3.4: fluctuations of the system kinetic energy (Fig. 2.22–2.24).

F(t) = |KE(t) − ⟨KE⟩| (KE/E), its mean ⟨F⟩ over N × n, the fit of eq. 2.13 per
n and the seed's coefficient laws eq. 2.14. KE(t) is sampled as the seed did:
every Δt = 0.2 µs, N_Δt = 50 000 samples over 10⁴ µs (the time step is chosen
to divide 0.2 µs exactly).

Our ⟨F⟩ is not the seed's model: 1.8× it at n = 5, N = 100, 4× at n = 2.5 and
~10× at n = 2.5, N = 15–20, and for n = 2, N ≥ 15 the model goes negative.
The case N = 1 decides: one grain between two walls swings its KE/E between
1 and 0, so ⟨F⟩ ≈ 0.32 for any normalisation by E, and for n = 2 (harmonic,
KE/E = cos²ωt) exactly ⟨|cos²ωt − ½|⟩ = 1/π, which we reproduce; the seed's
model gives 0.13 there (docs/validation.md).
"""
from __future__ import annotations

import math

import numpy as np

from discrete.analysis import fit_fluctuation_decay, fluctuation, mean_fluctuation
from discrete.analysis import fluctuations as fl

from ..common import Coefficient, FigureResult, Seed, about, base_scene, keys, long_table, new_figure, on_grid, record


#: The seed's sampling of KE(t) for ⟨F⟩: Δt = 0.2 µs, N_Δt = 50 000 samples over 10⁴ µs (§2.3.4).
SAMPLE_US = 0.2
SOURCE = "eq. 2.13, 2.14 (§2.3.4)"
#: "The data is well-fitted by the model" (§2.3.4), read as within 25 %.
MODEL_TOLERANCE = 0.25
MISMATCH = ("ours follows eq. 2.13-2.14's definitions and is 1.8× (n = 5) to 4× (n = 2.5) the seed's model at "
            "N = 100 and ~10× at n = 2.5, N = 15-20; at N = 1, where ⟨F⟩ is known exactly (1/π for n = 2), ours "
            "agrees and the model (0.13) does not; docs/validation.md")


def sampled_scene(scene):
    """``scene`` with the automatic time step shortened so that a whole number of steps makes 0.2 µs.

    Then the record's spacing is exactly SAMPLE_US and 10⁴ µs hold exactly the
    seed's 50 000 samples (the discrete solver rounds the interval to whole steps).
    """
    from discrete.problem import problem_of

    per_sample = math.ceil(SAMPLE_US / problem_of(scene).dt_us - 1e-9)
    return scene.replace(**{"run.timestep_us": SAMPLE_US / per_sample})


def kinetic_fraction_samples(scene, duration_us: float) -> tuple[np.ndarray, np.ndarray]:
    """(t_us, KE/E) sampled every SAMPLE_US from SAMPLE_US to ``duration_us`` (the seed's i = Δt … N_Δt)."""
    r = record(sampled_scene(scene), duration_us=duration_us, interval_us=SAMPLE_US, series=("energy",))
    s = r.series["energy"]
    return s.t_us[1:], s.column("KE_J")[1:] / r.observables.KE_in_J


def _fluctuation_runs(ctx):
    """⟨F⟩ on N × n (q = 0) from runs of 10⁴ µs sampled every 0.2 µs (the seed's), and F(t) of the longest chain."""
    if ctx.reduced:
        grains, exponents, duration = (1, 2, 3, 5, 8, 12, 20), (2.5, 3.0, 3.5, 4.0, 5.0), 1000.0
    else:
        grains = (1, 2, 3, 4, 5, 6, 8, 10, 12, 15, 20, 30, 40, 50, 70, 100)
        exponents, duration = (2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0), 10000.0
    mean_f = np.empty((len(exponents), len(grains)))
    traces = {}
    for i, n in enumerate(exponents):
        for j, g in enumerate(grains):
            t, ke = kinetic_fraction_samples(base_scene(**keys(grains=g, taper=0.0, exponent=n)), duration)
            mean_f[i, j] = mean_fluctuation(ke)
            if g == grains[-1]:
                traces[n] = (t, fluctuation(ke))
    return np.array(grains), np.array(exponents), mean_f, traces


def _model_seed(n: float, grains: int) -> Seed:
    model = float(fl.seed_mean_fluctuation(n, grains))
    return about(model, MODEL_TOLERANCE * abs(model), SOURCE, "the seed's model, read as within 25 %")


def fluctuations_in_time(ctx) -> FigureResult:
    """Fig. 2.22: F(t) = |KE(t) − ⟨KE⟩| for the longest chain (N = 100; reduced 20), q = 0."""
    grains, exponents, mean_f, traces = ctx.memo("fluct", lambda: _fluctuation_runs(ctx))
    fig, ax = new_figure(len(exponents), 1, width=7.0, height=1.5, sharex=True)
    t_end = min(t[-1] for t, _ in traces.values())
    t_grid = np.arange(0.0, t_end, 1.0)
    table = {"t_us": t_grid}
    for k, n in enumerate(exponents):
        t, f = traces[n]
        ax[k, 0].plot(t, f, lw=0.4)
        ax[k, 0].set(ylabel="F", title=f"n = {n:g}, N = {grains[-1]}")
        table[f"F_n{n:g}"] = on_grid(t_grid, t, f)
    ax[-1, 0].set(xlabel="t (µs)")
    coefficients = [Coefficient(f"⟨F⟩(n = {n:g}, N = {grains[-1]})", float(mean_f[k, -1]),
                                _model_seed(n, grains[-1]), f"{traces[n][0].size} samples every {SAMPLE_US:g} µs",
                                mismatch=MISMATCH)
                    for k, n in enumerate(exponents)]
    if grains[0] == 1 and 2.0 in exponents:
        coefficients.append(Coefficient("⟨F⟩(n = 2, N = 1)", float(mean_f[list(exponents).index(2.0), 0]), None,
                                        f"exact 1/π = {1 / math.pi:.6f}; the seed's model gives "
                                        f"{float(fl.seed_mean_fluctuation(2.0, 1)):.4f}"))
    return FigureResult(fig, {"": table}, coefficients)


def _fit_all(grains, exponents, mean_f):
    fits = []
    for i in range(len(exponents)):
        try:
            fits.append(fit_fluctuation_decay(grains, mean_f[i]))
        except RuntimeError:
            fits.append((np.nan, np.nan, np.nan))
    return np.array(fits)


#: The seed's fit parameters (eq. 2.14) carry "narrow 95 % confidence intervals" it does not print: read as ±10 %.
FIT_TOLERANCE = 0.10
FIT_MISMATCH = "fitted to our ⟨F⟩, which is not the seed's (Fig. 2.22's mismatch)"


def _fit_seed(value: float) -> Seed:
    return about(value, FIT_TOLERANCE * abs(value), "eq. 2.14", "±10 %")


def fluctuation_fits(ctx) -> FigureResult:
    """Fig. 2.23: ⟨F⟩(N) per n with eq. 2.13; A(n), k(n), B(n) with the forms of eq. 2.14."""
    grains, exponents, mean_f, _ = ctx.memo("fluct", lambda: _fluctuation_runs(ctx))
    fits = _fit_all(grains, exponents, mean_f)
    fig, ax = new_figure(2, 2, width=4.2, height=3.2)
    nn = np.linspace(exponents.min(), exponents.max(), 100)
    dense = np.linspace(grains.min(), grains.max(), 200)
    for i, n in enumerate(exponents):
        line = ax[0, 0].plot(grains, mean_f[i], "o", ms=3, label=f"n = {n:g}")[0]
        if np.isfinite(fits[i]).all():
            ax[0, 0].plot(dense, fl.fluctuation_model(dense, *fits[i]), "--", color=line.get_color(), lw=0.8)
    ax[0, 0].set(xlabel="N", ylabel="⟨F⟩", title="(a)")
    ax[0, 0].legend(fontsize="x-small")
    use = (exponents >= 2.5) & np.isfinite(fits).all(axis=1)   # the seed's model range n ≥ 2.5
    coefficients = [Coefficient("⟨k⟩ (mean over n ≥ 2.5)", float(np.mean(fits[use, 1])),
                                about(fl.SEED_K, 0.05, "§2.3.4", "'its mean value, ⟨k⟩ ∼ 0.3'"), mismatch=FIT_MISMATCH)]
    ax[0, 1].plot(exponents, fits[:, 1], "o")
    ax[0, 1].axhline(fl.SEED_K, ls="--", color="gray", label="seed ⟨k⟩ = 0.3")
    ax[0, 1].set(xlabel="n", ylabel="k", title="(b)")
    ax[0, 1].legend(fontsize="small")
    ax[1, 0].plot(exponents, fits[:, 0], "o")
    ax[1, 0].plot(nn, fl.seed_fluctuation_amplitude(nn), ":", color="gray", label="seed eq. 2.14")
    ax[1, 0].set(xlabel="n", ylabel="A", title="(c)")
    ax[1, 1].plot(exponents, fits[:, 2], "o")
    ax[1, 1].plot(nn, fl.seed_fluctuation_plateau(nn), ":", color="gray", label="seed eq. 2.14")
    ax[1, 1].set(xlabel="n", ylabel="B", title="(d)")
    try:
        alpha, beta, gamma = fl.fit_exponential_plateau(exponents[use], fits[use, 0], p0=fl.SEED_A)
        ax[1, 0].plot(nn, fl.exponential_plateau(nn, alpha, beta, gamma), "--", label="fit")
        coefficients += [Coefficient(f"A(n): {name}", p, _fit_seed(s), mismatch=FIT_MISMATCH)
                         for name, p, s in zip(("α", "β", "γ"), (alpha, beta, gamma), fl.SEED_A)]
    except (RuntimeError, TypeError) as exc:
        coefficients.append(Coefficient("A(n) fit", np.nan, None, f"failed ({exc})"))
    try:
        if use.sum() < 5:
            raise TypeError(f"{use.sum()} values of n for 4 parameters")
        params = fl.fit_sigmoid(exponents[use], fits[use, 2])
        ax[1, 1].plot(nn, fl.sigmoid(nn, *params), "--", label="fit")
        coefficients += [Coefficient(f"B(n): {name}", p, _fit_seed(s), mismatch=FIT_MISMATCH)
                         for name, p, s in zip(("bottom", "top", "n½", "width"), params, fl.SEED_B)]
    except (RuntimeError, TypeError) as exc:
        coefficients.append(Coefficient("B(n) fit", np.nan, None, f"not made ({exc})"))
    ax[1, 0].legend(fontsize="small")
    ax[1, 1].legend(fontsize="small")
    table = long_table(["n", "N"], [exponents, grains], {"mean_F": mean_f})
    fit_table = {"n": exponents, "A": fits[:, 0], "k": fits[:, 1], "B": fits[:, 2]}
    return FigureResult(fig, {"": table, "fits": fit_table}, coefficients)


def fluctuation_model(ctx) -> FigureResult:
    """Fig. 2.24: ⟨F⟩ versus n for several N, with our fit (eq. 2.13 per n) and the seed's model."""
    grains, exponents, mean_f, _ = ctx.memo("fluct", lambda: _fluctuation_runs(ctx))
    shown = [g for g in (1, 3, 10, 20, 50, 100) if g in grains] or list(grains[:4])
    fig, ax = new_figure(1, len(shown), width=3.0, height=2.8, sharey=True)
    nn = np.linspace(2.5, exponents.max(), 60)
    fits = _fit_all(grains, exponents, mean_f)
    for k, g in enumerate(shown):
        j = list(grains).index(g)
        ax[0, k].plot(exponents, mean_f[:, j], "o", label="simulation")
        ax[0, k].plot(nn, fl.seed_mean_fluctuation(nn, g), "--", label="seed model")
        ax[0, k].plot(exponents, fl.fluctuation_model(g, fits[:, 0], fits[:, 1], fits[:, 2]), "x", label="eq. 2.13 fit")
        ax[0, k].set(xlabel="n", title=f"N = {g}")
    ax[0, 0].set(ylabel="⟨F⟩")
    ax[0, 0].legend(fontsize="x-small")
    rms = float(np.sqrt(np.mean([(mean_f[i, j] - fl.seed_mean_fluctuation(n, g)) ** 2
                                 for i, n in enumerate(exponents) if n >= 2.5 for j, g in enumerate(grains)])))
    table = long_table(["n", "N"], [exponents, grains], {"mean_F": mean_f,
                                                         "seed_model": fl.seed_mean_fluctuation(*np.meshgrid(exponents, grains, indexing="ij"))})
    coefficients = [Coefficient("rms(⟨F⟩ − seed model), n ≥ 2.5", rms, None, "over the N × n grid")]
    coefficients += [Coefficient(f"⟨F⟩/seed model at n = {n:g}, N = {g}", float(mean_f[i, j] / fl.seed_mean_fluctuation(n, g)),
                                 about(1.0, MODEL_TOLERANCE, SOURCE, "the seed's model, read as within 25 %"), mismatch=MISMATCH)
                     for i, n in enumerate(exponents) if n in (2.5, 5.0) for j, g in enumerate(grains) if g == grains[-1]]
    return FigureResult(fig, {"": table}, coefficients)
