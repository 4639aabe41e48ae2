"""Seed §2.3.3: how the chain partitions its energy (Fig. 2.11–2.14).

System KE/E and PE/E in time on an N × q grid (Fig. 2.11), the three-grain
recurrence (Fig. 2.12), the kinetic energy per grain at 52 µs (Fig. 2.13) and
the grain × time landscape of N = 20 (Fig. 2.14).
"""
from __future__ import annotations

import numpy as np

from discrete.analysis import energy_partition as partition
from discrete.analysis import snapshot, time_average
from discrete.analysis.energy import transit_window_us

from ..common import Coefficient, FigureResult, about, base_scene, keys, label, new_figure, on_grid, record, within

GRID_N = (3, 8, 14, 20)          # Fig. 2.11, 2.19–2.21
GRID_Q = (0.0, 0.05, 0.1)
GRID_SERIES = ("energy", "velocities", "kinetic_energy", "contact_forces")
#: §2.3.3 on Fig. 2.11(d): "energy is partitioned into 55-57% kinetic and 45-43% potential".
SEED_PARTITION = ("§2.3.3, Fig. 2.11(d)", "'energy is partitioned into 55-57% kinetic and 45-43% potential'")


def grid_runs(ctx):
    """The N × q grid of Fig. 2.11 and 2.19–2.21, 1000 µs each, sampled every 0.5 µs."""
    return {(n, q): record(base_scene(**keys(grains=n, taper=q)), duration_us=1000.0, interval_us=0.5,
                           series=GRID_SERIES)
            for n in GRID_N for q in GRID_Q}


def transit_partition(run) -> dict:
    """KE/E of ``run`` during the pulse's transit (:func:`transit_window_us`): window, mean, band."""
    energy, ke, forces = run.series["energy"], run.series["kinetic_energy"], run.series["contact_forces"]
    start, stop = transit_window_us(ke.t_us, ke.values, forces.column(forces.columns[-1]), run.observables.F_out_kN)
    fraction = energy.column("KE_J") / run.observables.KE_in_J
    inside = (energy.t_us >= start) & (energy.t_us <= stop)
    return {"start_us": start, "stop_us": stop,
            "mean": float(time_average(fraction, energy.t_us, start_us=start, stop_us=stop)),
            "low": float(fraction[inside].min()), "high": float(fraction[inside].max())}


def energy_partition(ctx) -> FigureResult:
    """Fig. 2.11: KE/E and PE/E of the whole chain, first 200 µs (a fifth of the run).

    The seed's 55–57 % kinetic for N = 20, q = 0 (panel d) is the partition of
    the travelling wave: KE/E is averaged (and its band taken) over the pulse's
    transit, from the solitary wave's formation to its arrival at the tail wall
    (:func:`discrete.analysis.energy.transit_window_us`); the wall's reflection
    that follows (KE/E down to 0.01 near 190 µs) is not part of it.
    """
    runs = ctx.memo("grid_runs", lambda: grid_runs(ctx))
    t_grid = np.arange(0.0, 200.0, 0.5)
    fig, ax = new_figure(len(GRID_Q), len(GRID_N), width=3.2, height=2.2, sharey=True)
    table = {"t_us": t_grid}
    coefficients = []
    for (n, q), r in runs.items():
        s = r.series["energy"]
        ke, pe = partition(s.column("KE_J"), s.column("PE_J"), r.observables.KE_in_J)
        ke_g, pe_g = on_grid(t_grid, s.t_us, ke), on_grid(t_grid, s.t_us, pe)
        a = ax[GRID_Q.index(q), GRID_N.index(n)]
        a.plot(t_grid, ke_g, lw=0.7, label="KE")
        a.plot(t_grid, pe_g, lw=0.7, label="PE")
        a.set(title=f"N = {n}, q = {label(q)}", xlabel="t (µs)")
        table[f"ke_N{n}_q{label(q)}"], table[f"pe_N{n}_q{label(q)}"] = ke_g, pe_g
    ax[0, 0].legend(fontsize="small")
    r = runs[(20, 0.0)]
    transit = transit_partition(r)
    window = f"transit {transit['start_us']:.1f}–{transit['stop_us']:.1f} µs"
    ax[GRID_Q.index(0.0), GRID_N.index(20)].axvspan(transit["start_us"], transit["stop_us"], color="0.9", zorder=0,
                                                     label="transit")
    s = r.series["energy"]
    with_wall = float(time_average(s.column("KE_J"), s.t_us, start_us=50.0, stop_us=200.0) / r.observables.KE_in_J)
    coefficients += [
        Coefficient("N = 20, q = 0: ⟨KE⟩/E over the transit", transit["mean"], within(0.55, 0.57, *SEED_PARTITION), window),
        Coefficient("N = 20, q = 0: lowest KE/E over the transit", transit["low"],
                    about(0.55, 0.01, SEED_PARTITION[0], "55 %, to the whole per cent"), window),
        Coefficient("N = 20, q = 0: highest KE/E over the transit", transit["high"],
                    about(0.57, 0.01, SEED_PARTITION[0], "57 %, to the whole per cent"), window),
        Coefficient("N = 20, q = 0: transit starts (µs)", transit["start_us"], None,
                    "first KE peak of grain 6: the solitary wave has formed"),
        Coefficient("N = 20, q = 0: transit ends (µs)", transit["stop_us"], None,
                    "the tail-wall force reaches 1 % of its first peak"),
        Coefficient("N = 20, q = 0: ⟨KE⟩/E over 50–200 µs", with_wall, None,
                    "includes the tail wall's reflection (KE/E → 0.01): not the seed's partition")]
    return FigureResult(fig, {"": table}, coefficients)


def three_grain_energies(ctx) -> FigureResult:
    """Fig. 2.12: KE of each grain of N = 3, q = 0.05 over time; recurrence time."""
    r = record(base_scene(**keys(grains=3, taper=0.05)), duration_us=400.0, interval_us=0.1, series=("kinetic_energy",))
    t, ke = r.series["kinetic_energy"].t_us, r.series["kinetic_energy"].values / r.observables.KE_in_J
    fig, ax = new_figure(1, 1, width=7.0)
    for i in range(3):
        ax[0, 0].plot(t, ke[:, i], lw=0.8, label=f"E_{i + 1}")
    ax[0, 0].set(xlabel="t (µs)", ylabel="KE_i/KE_in")
    ax[0, 0].legend()
    # E_1 comes back near 1 twice per cycle (a close pair of peaks); the
    # recurrence time is the spacing of every second return.
    from scipy.signal import find_peaks

    returns = t[find_peaks(ke[:, 0], height=0.5)[0]]
    cycles = returns[2:] - returns[:-2]
    recurrence = float(cycles[0]) if cycles.size else float("nan")
    table = {"t_us": t, **{f"ke{i + 1}_over_ke_in": ke[:, i] for i in range(3)}}
    successive = cycles[::2][:6]     # cycles[k] spans returns k … k+2: every second one is the next cycle
    drift = float(np.polyfit(np.arange(successive.size), successive, 1)[0]) if successive.size > 1 else float("nan")
    source = "§2.3.3, Fig. 2.12"
    return FigureResult(fig, {"": table}, [
        Coefficient("recurrence time τ (µs), first cycle", recurrence,
                    within(75.0, 80.0, source, "'just under 80 µs', read as 75–80", value=80.0)),
        Coefficient("change of τ per cycle over the first cycles (µs)", drift,
                    within(-np.inf, 0.0, source, "'decreases slightly with every cycle'"),
                    "τ = " + ", ".join(f"{c:.2f}" for c in successive),
                    mismatch="ours fluctuates by under 1 µs from cycle to cycle (79.0–79.7 µs over 400 µs) with no "
                             "steady decrease; the test checks every cycle stays just under 80 µs")])


def energy_per_grain(ctx) -> FigureResult:
    """Fig. 2.13: KE per grain at t = 52 µs, N = 15, q = 0, 0.05, 0.1."""
    fig, ax = new_figure(1, len(GRID_Q), sharey=True)
    table = {"grain": np.arange(1, 16)}
    for k, q in enumerate(GRID_Q):
        r = record(base_scene(**keys(grains=15, taper=q)), duration_us=60.0, interval_us=0.05, series=("kinetic_energy",))
        s = r.series["kinetic_energy"]
        ke = snapshot(s.values, s.t_us, 52.0) / r.observables.KE_in_J
        ax[0, k].bar(table["grain"], ke)
        ax[0, k].set(title=f"q = {label(q)}", xlabel="grain (1 = head)", ylabel="KE_i/KE_in")
        table[f"ke_over_ke_in_q{label(q)}"] = ke
    return FigureResult(fig, {"": table})


def _arrival_speed(result, t_tail_us: float | None) -> float:
    """Pulse speed (mm/µs) from the first KE maxima of grains 5 … N−1 against their positions.

    Maxima are taken up to ``t_tail_us``, the tail grain's first KE peak (the run's end if None).
    """
    s = result.series["kinetic_energy"]
    ke, t, z0 = s.values, s.t_us, result.chain.centres_mm
    t_tail = t_tail_us if t_tail_us is not None else t[-1]
    first = t <= t_tail
    arrivals = t[first][np.argmax(ke[first], axis=0)]
    return float(np.polyfit(arrivals[4:-1], z0[4:-1], 1)[0])


def energy_landscape(ctx) -> FigureResult:
    """Fig. 2.14: KE landscape (grain × time) for N = 20 and several q, to 1000 µs."""
    from taperchain.solvers import solve

    tapers = (0.0, 0.1) if ctx.reduced else (0.0, 0.02, 0.04, 0.06, 0.08, 0.1)
    duration = 300.0 if ctx.reduced else 1000.0
    t_grid = np.arange(0.0, duration, 1.0)
    fig, ax = new_figure(len(tapers), 1, width=8.0, height=1.8)
    rows = {"t_us": [], "grain": [], "q": [], "ke_over_ke_in": []}
    coefficients = []
    for k, q in enumerate(tapers):
        scene = base_scene(**keys(grains=20, taper=q))
        r = record(scene, duration_us=duration, interval_us=0.1, series=("kinetic_energy",))
        ke = on_grid(t_grid, r.series["kinetic_energy"].t_us, r.series["kinetic_energy"].values) / r.observables.KE_in_J
        ax[k, 0].imshow(ke.T, aspect="auto", origin="lower", extent=(0, duration, 0.5, 20.5),
                        vmax=0.2 * float(ke.max()), cmap="magma")   # magnified ×5 to show back-scattering
        ax[k, 0].set(ylabel="grain", title=f"q = {label(q)}")
        rows["t_us"].append(np.repeat(t_grid, 20))
        rows["grain"].append(np.tile(np.arange(1, 21), t_grid.size))
        rows["q"].append(np.full(t_grid.size * 20, q))
        rows["ke_over_ke_in"].append(ke.ravel())
        if q == 0.0:
            t_peak = solve(scene).observables.t_peak_us
            first = record(scene, duration_us=t_peak + 1.0, interval_us=0.01, series=("kinetic_energy",))
            coefficients.append(Coefficient("pulse speed, N = 20, q = 0 (mm/µs)", _arrival_speed(first, t_peak),
                                            about(1.0, 0.1, "§2.3.3, Fig. 2.14",
                                                  "'the SW velocity is approximately, 1 mm/µs', read as ±10 %")))
    ax[-1, 0].set(xlabel="t (µs)")
    return FigureResult(fig, {"": {k: np.concatenate(v) for k, v in rows.items()}}, coefficients)
