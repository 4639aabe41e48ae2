"""Chapter 2 of the seed: the simple tapered chain (STC).

Hard-sphere surfaces (Fig. 2.2, 2.3, 2.10), temporal behaviour (2.4, 2.5),
the grains near the tail (2.6, 2.7), E_K and F_N surfaces (2.8, 2.9), energy
partition (2.11–2.14), velocity distributions (2.15, 2.16), the virial
theorem (2.17–2.21), fluctuations (2.22–2.24), the |v|max relaxation (2.25)
and the E_K(ω, q) model (2.26).
Grains are numbered from the head (1 = impacted end) in every figure; the
seed numbers Fig. 2.15/2.16 from the tail.
"""
from __future__ import annotations

import logging

import numpy as np

from discrete.analysis import (energy_partition as partition, fit_fluctuation_decay, fit_gaussian, fit_relaxation,
                               fluctuation, grain_average_upto, max_speed, mean_fluctuation, snapshot,
                               time_average, velocity_histogram, virial_kinetic_fraction, virial_per_grain)
from discrete.analysis import fluctuations as fl
from discrete.analysis import weibull
from discrete.analysis.distributions import gaussian, relaxation_model
from discrete.analysis.surfaces import surface

from .common import Coefficient, FigureResult, base_scene, keys, label, new_figure, on_grid, record

log = logging.getLogger(__name__)

GRID_N = (3, 8, 14, 20)          # Fig. 2.11, 2.19–2.21
GRID_Q = (0.0, 0.05, 0.1)


def _surface_axes(ctx):
    if ctx.reduced:
        return [3, 5, 8, 12, 20], [0.0, 0.05, 0.1], [0.0, 0.1]
    return list(range(3, 21)), [k / 100 for k in range(11)], [0.0, 0.05, 0.1]


def _pcolor(ax, x, y, z, *, xlabel, ylabel, title, cmap="viridis", **kw):
    mesh = ax.pcolormesh(x, y, z, shading="nearest", cmap=cmap, **kw)
    ax.figure.colorbar(mesh, ax=ax)
    ax.set(xlabel=xlabel, ylabel=ylabel, title=title)


def _long_table(names, axes, values: dict) -> dict:
    """A grid as a long table: one column per axis, one per quantity."""
    grids = np.meshgrid(*axes, indexing="ij")
    table = {n: g.ravel() for n, g in zip(names, grids)}
    table.update({k: np.asarray(v).ravel() for k, v in values.items()})
    return table


# ------------------------------------------------------------------ hard spheres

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
        _pcolor(ax[0, k], tapers, grains, e_k, xlabel="q", ylabel="N", title=f"E_L = {loss:g}", vmin=0, vmax=1)
    e20 = float(hardsphere.simple_lossless(20, 0.1))
    return FigureResult(fig, {"": _long_table(["N", "q"], [grains, tapers], values)},
                        [Coefficient("E_K(N=20, q=0.1, E_L=0) hard sphere", e20, None, "eq. 2.7")])


def hard_sphere_reversed(ctx) -> FigureResult:
    """Fig. 2.3: lossless hard-sphere E_K(N, q) with the impulse at the small end."""
    from discrete import hardsphere

    grains, tapers = np.arange(3, 21), np.linspace(0.0, 0.1, 21)
    n_grid, q_grid = np.meshgrid(grains, tapers, indexing="ij")
    e_k = hardsphere.simple_lossless(n_grid, q_grid, small_end=True)
    fig, ax = new_figure(1, 1, width=5.0, height=4.0)
    _pcolor(ax[0, 0], tapers, grains, e_k, xlabel="q", ylabel="N", title="impulse at the small end")
    return FigureResult(fig, {"": _long_table(["N", "q"], [grains, tapers], {"E_K": e_k})},
                        [Coefficient("E_K(N=20, q=0.1) reversed", float(e_k[-1, -1]), None)])


# ------------------------------------------------------------------ surfaces

def _stc_surface(ctx):
    grains, tapers, omegas = _surface_axes(ctx)
    return grains, tapers, omegas, surface(base_scene(), {"contact.restitution": omegas, "chain.grains": grains,
                                                          "chain.taper": tapers})


def _surface_figure(ctx, quantity: str, title: str) -> FigureResult:
    grains, tapers, omegas, data = ctx.memo("stc_surface", lambda: _stc_surface(ctx))
    fig, ax = new_figure(1, len(omegas))
    for k, w in enumerate(omegas):
        _pcolor(ax[0, k], tapers, grains, data[quantity][k], xlabel="q", ylabel="N", title=f"{title}, ω = {w:g}")
    table = _long_table(["omega", "N", "q"], [omegas, grains, tapers], {q: data[q] for q in ("E_K", "F_out_kN", "F_N")})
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
    _pcolor(ax[0, 0], tapers, grains, diff, xlabel="q", ylabel="N", title="E_K hard sphere − numerical", cmap="coolwarm")
    table = _long_table(["N", "q"], [grains, tapers], {"E_K_hard_sphere": hs, "E_K_numerical": data["E_K"][0], "difference": diff})
    return FigureResult(fig, {"": table}, [Coefficient("max |difference|", float(np.abs(diff).max()), None)])


# ------------------------------------------------------------------ temporal behaviour

def _tail_energy(ctx, grains: int) -> FigureResult:
    tapers = (0.0, 0.1) if ctx.reduced else (0.0, 0.02, 0.04, 0.06, 0.08, 0.1)
    fig, ax = new_figure(len(tapers), 1, width=7.0, height=1.6)
    t_grid = np.arange(0.0, 500.0, 0.2)
    table = {"t_us": t_grid}
    ke_in = None
    for k, q in enumerate(tapers):
        scene = base_scene(**keys(grains=grains, taper=q, restitution=0.05, material="SiC"))
        r = record(scene, duration_us=500.0, interval_us=0.2, series=("kinetic_energy",))
        ke_series = r.series["kinetic_energy"]
        ke = on_grid(t_grid, ke_series.t_us, ke_series.values[:, -1])
        ke_in = r.observables.KE_in_J
        table[f"ke_tail_J_q{label(q)}"] = ke
        ax[k, 0].plot(t_grid, ke, lw=0.7)
        ax[k, 0].set(ylabel="KE (J)", title=f"q = {label(q)}")
    ax[-1, 0].set(xlabel="t (µs)")
    return FigureResult(fig, {"": table}, [Coefficient("KE_in (J), SiC, r = 5 mm, 10 m/s", ke_in, 0.0838)])


def tail_energy_n15(ctx) -> FigureResult:
    """Fig. 2.4: KE(t) of the tail grain, N = 15, ω = 0.05 (the caption's 0.5 is a misprint), SiC."""
    return _tail_energy(ctx, 15)


def tail_energy_n20(ctx) -> FigureResult:
    """Fig. 2.5: as Fig. 2.4 with N = 20."""
    return _tail_energy(ctx, 20)


# ------------------------------------------------------------------ grains near the tail (Fig. 2.6, 2.7)

#: The chains of Fig. 2.4 the seed takes apart in Fig. 2.6/2.7: N = 15, SiC, ω = 0.05.
TAIL_CHAIN = {"grains": 15, "restitution": 0.05, "material": "SiC"}
#: One series set for both figures: one compiled kernel serves every run.
TAIL_SERIES = ("positions", "velocities", "kinetic_energy", "contact_forces", "energy")
ONSET_M_S = 0.1        # a grain "responds" once |v| exceeds 1 % of the 10 m/s impact
SEED_RADII_MM = (1.74, 1.57, 1.41, 1.27, 1.14)   # grains 11–15, q = 0.1 (Fig. 2.6 caption)


def _tail_chain_run(ctx, q: float, duration_us: float):
    """The N = 15 chain of Fig. 2.4 with taper ``q``, sampled every 0.02 µs (runs shared by Fig. 2.6 and 2.7)."""
    scene = base_scene(**keys(taper=q, **TAIL_CHAIN))
    return ctx.memo(("tail_chain", q, duration_us),
                    lambda: record(scene, duration_us=duration_us, interval_us=0.02, series=TAIL_SERIES))


def _first_passage(t_us: np.ndarray, v_m_s: np.ndarray) -> dict:
    """Times (µs) of one grain's first passage of the pulse, from its velocity (+ = towards the tail).

    onset: |v| first exceeds ONSET_M_S; peak: the first velocity maximum (the
    first KE peak); reverse: v first turns ≤ 0 after the onset (the grain
    rebounds); end: after the first velocity minimum below −10·ONSET_M_S
    (the reflected pulse), |v| is back below ONSET_M_S (NaN if not in the run).
    """
    from scipy.signal import find_peaks

    start = int(np.argmax(np.abs(v_m_s) > ONSET_M_S))
    rev = start + int(np.argmax(v_m_s[start:] <= 0.0))
    peak = start + int(np.argmax(v_m_s[start:rev]))
    back = find_peaks(-v_m_s[rev:], height=10.0 * ONSET_M_S)[0]
    quiet = np.flatnonzero(np.abs(v_m_s[rev + back[0]:]) < ONSET_M_S) if back.size else np.empty(0, int)
    end = t_us[rev + back[0] + quiet[0]] if quiet.size else np.nan
    return {"onset": t_us[start], "peak": t_us[peak], "reverse": t_us[rev], "end": end}


def tail_grains(ctx) -> FigureResult:
    """Fig. 2.6: displacement, velocity and KE of grains 11–15, N = 15, q = 0 (a–c) and 0.1 (d–f).

    SiC, ω = 0.05 (the chains of Fig. 2.4). Displacements u = z − z₀ from the
    initial centres z₀ (the seed's "absolute positions" are z₀ + u; z₀ is in
    fig2_6_times.csv with the measured times).
    Signs: + = towards the tail; the seed plots the opposite ("negative
    velocities and displacement imply motion towards the end of the chain").
    """
    tapers, windows = (0.0, 0.1), ((30.0, 130.0), (15.0, 65.0))   # the seed's q = 0.1 panels run past reflection
    grains = range(10, 15)
    fig, ax = new_figure(3, 2, width=4.2, height=2.2)
    runs = {q: _tail_chain_run(ctx, q, 150.0) for q in tapers}
    t_grid = np.arange(0.0, 150.0, 0.05)         # runs differ in their step, hence in their sampling
    table, times = {"t_us": t_grid}, {"grain": np.arange(11, 16)}
    passage = {}
    for k, (q, (lo, hi)) in enumerate(zip(tapers, windows)):
        r = runs[q]
        t = r.series["positions"].t_us
        v, ke = r.series["velocities"].values, r.series["kinetic_energy"].values
        show = (t >= lo) & (t <= hi)
        u_um = 1000.0 * (r.series["positions"].values - r.chain.centres_mm[None, :])
        for i in grains:
            name = f"grain{i + 1}_q{label(q)}"
            for column, values in (("u_um", u_um[:, i]), ("v_m_s", v[:, i]), ("ke_J", ke[:, i])):
                table[f"{column}_{name}"] = on_grid(t_grid, t, values)
            for a, y in zip(ax[:, k], (u_um[:, i], v[:, i], ke[:, i])):
                a.plot(t[show], y[show], lw=0.8, label=f"{i + 1}")
            passage[(q, i)] = _first_passage(t, v[:, i])
        for what in ("onset", "peak", "reverse", "end"):
            times[f"{what}_us_q{label(q)}"] = np.array([passage[(q, i)][what] for i in grains])
        times[f"radius_mm_q{label(q)}"] = r.chain.radii_mm[10:15]
        times[f"z0_mm_q{label(q)}"] = r.chain.centres_mm[10:15]
        times[f"vmax_m_s_q{label(q)}"] = v[:, 10:15].max(axis=0)
        letters = "abc" if k == 0 else "def"
        for a, ylabel, letter in zip(ax[:, k], ("u (µm)", "v (m/s)", "KE (J)"), letters):
            a.set(ylabel=ylabel, title=f"({letter}) q = {label(q)}")
        ax[-1, k].set(xlabel="t (µs)")
    ax[0, 0].legend(fontsize="x-small", title="grain", ncols=5)
    return FigureResult(fig, {"": table, "times": times}, _tail_grain_numbers(runs, passage, times))


def _tail_grain_numbers(runs, passage, times) -> list[Coefficient]:
    """Fig. 2.6: the radii and the times the seed's text states, ours beside them."""
    mono, taper = runs[0.0], runs[0.1]
    c = [Coefficient("KE_in (J), SiC, r = 5 mm, 10 m/s", mono.observables.KE_in_J, 0.0838)]
    c += [Coefficient(f"r_{i + 1} (mm), q = 0.1", float(taper.chain.radii_mm[i]), seed)
          for i, seed in zip(range(10, 15), SEED_RADII_MM)]
    p0, p1 = (lambda i: passage[(0.0, i)]), (lambda i: passage[(0.1, i)])
    c += [Coefficient("q = 0: grains 11–15 receive and reflect the pulse (µs)",
                      f"{p0(10)['onset']:.1f}–{p0(10)['end']:.1f}", "40–120",
                      f"onset |v_11| > {ONSET_M_S:g} m/s; end |v_11| < {ONSET_M_S:g} m/s after the reflected pulse"),
          Coefficient("q = 0: delay between neighbours' onsets (µs)", float(np.mean(np.diff(times["onset_us_q0"]))), 5.0,
                      "seed: 'about 5 µs of compression before it responds'"),
          Coefficient("q = 0: v_11 peak − onset of grain 13 (µs)", float(p0(10)["peak"] - p0(12)["onset"]), 0.0,
                      "seed: grain 11 peaks 'just about the time particle 13 starts to respond'"),
          Coefficient("q = 0: first KE peak of grain 13 (µs)", float(p0(12)["peak"]), 62.5),
          Coefficient("q = 0: first KE peak of the tail grain 15 (µs)", float(p0(14)["peak"]), None),
          Coefficient("q = 0: tail grain rebounds (v = 0) at (µs)", float(p0(14)["reverse"]), None)]
    energy = mono.series["energy"]
    t, kinetic, potential = energy.t_us, energy.column("KE_J"), energy.column("PE_J")
    lo, hi = p0(10)["onset"], p0(10)["end"] if np.isfinite(p0(10)["end"]) else t[-1]
    inside = np.flatnonzero((t >= lo) & (t <= hi))
    j = inside[np.argmax(potential[inside])]
    total = kinetic[j] + potential[j]
    first = min(range(10, 15), key=lambda i: p0(i)["reverse"])
    c += [Coefficient("q = 0: system PE maximum at (µs)", float(t[j]), 77.0,
                      "seed: 'nearly all energy is briefly stored as elastic potential energy'"),
          Coefficient("q = 0: PE/(KE + PE) there", float(potential[j] / total), "nearly 1"),
          Coefficient("q = 0: first of grains 11–15 to reverse", f"grain {first + 1} at {p0(first)['reverse']:.2f} µs",
                      "grain 14", "seed: while the tail grain is still compressing the wall")]
    c += [Coefficient("q = 0.1: grains 11–15 receive and reflect the pulse (µs)",
                      f"{p1(10)['onset']:.1f}–{p1(10)['end']:.1f}", None, "as for q = 0; later motion is noise"),
          Coefficient("q = 0.1: grain 11 accelerates (onset, µs)", float(p1(10)["onset"]), 25.0),
          Coefficient("q = 0.1: grain 11 compresses grain 12 before it moves (µs)",
                      float(p1(11)["onset"] - p1(10)["onset"]), "nearly 2", "difference of the onsets"),
          Coefficient("q = 0.1: grain 11 slows down (its v peak, µs)", float(p1(10)["peak"]), 28.0),
          Coefficient("q = 0.1: first KE peak of the tail grain 15 (µs)", float(p1(14)["peak"]), None),
          Coefficient("q = 0.1: tail grain rebounds (v = 0) at (µs)", float(p1(14)["reverse"]), 32.5),
          Coefficient("onset of grain 11, q = 0.1 / q = 0", float(p1(10)["onset"] / p0(10)["onset"]), 0.5,
                      "seed: 'in about half the time as the monodisperse case'"),
          Coefficient("tail rebound time, q = 0.1 / q = 0", float(p1(14)["reverse"] / p0(14)["reverse"]), 0.5,
                      "seed: 'about half the time'")]
    for q, r in runs.items():
        s, at = r.series["kinetic_energy"], passage[(q, 14)]["reverse"]
        ke = s.values[np.searchsorted(s.t_us, at), 10:15] / r.observables.KE_in_J
        c.append(Coefficient(f"q = {label(q)}: KE_i/KE_in of grains 11–15 at the tail rebound",
                             ", ".join(f"{x:.3f}" for x in ke), None,
                             "seed: all measurable for q = 0.1, 'absent in the monodisperse chain'"))
    ratio = times["vmax_m_s_q0.1"] / times["vmax_m_s_q0"]
    c.append(Coefficient("max v of grains 11–15, q = 0.1 / q = 0", ", ".join(f"{x:.2f}" for x in ratio), "up to 3",
                         "seed: 'velocities are higher (up to a factor of 3 in the plots)'"))
    return c


def _net_force_kN(force_kN: np.ndarray, grain: int) -> np.ndarray:
    """Net contact force on ``grain`` (kN, + = towards the tail) from the recorded (rows × N+1) forces.

    ``contact_forces`` columns in chain order: head wall, pairs (1, 2) … (N−1, N),
    tail wall; grain i sits between columns i and i+1, so F_i = F_(i−1,i) − F_(i,i+1).
    """
    return force_kN[:, grain] - force_kN[:, grain + 1]


def head_tail_forces(ctx) -> FigureResult:
    """Fig. 2.7: net force on the head and tail grains, N = 15, ω = 0.05 (the caption's 0.5 is a misprint), SiC.

    + = towards the tail; the seed plots the opposite ("negative forces imply
    acceleration towards the smaller end"). The CSV adds the tail-wall force.
    """
    tapers = (0.0, 0.1) if ctx.reduced else (0.0, 0.02, 0.04, 0.06, 0.08, 0.1)
    duration = 150.0 if ctx.reduced else 500.0
    fig, ax = new_figure(len(tapers), 2, width=4.2, height=1.6, sharex=True)
    t_grid = np.arange(0.0, duration, 0.05)
    table, coefficients = {"t_us": t_grid}, []
    for k, q in enumerate(tapers):
        r = _tail_chain_run(ctx, q, duration)
        forces = r.series["contact_forces"]
        grains = r.chain.grains
        head = on_grid(t_grid, forces.t_us, _net_force_kN(forces.values, 0))
        tail = on_grid(t_grid, forces.t_us, _net_force_kN(forces.values, grains - 1))
        table[f"F_head_kN_q{label(q)}"], table[f"F_tail_kN_q{label(q)}"] = head, tail
        table[f"F_tail_wall_kN_q{label(q)}"] = on_grid(t_grid, forces.t_us, forces.column(f"F_{grains}_tailwall_kN"))
        ax[k, 0].plot(t_grid, head, lw=0.6)
        ax[k, 1].plot(t_grid, tail, lw=0.6)
        ax[k, 0].set(ylabel="F (kN)", title=f"head grain 1, q = {label(q)}")
        ax[k, 1].set(title=f"tail grain 15, q = {label(q)}")
        o = r.observables
        first = "not reached" if o.F_out_kN is None else f"{o.F_out_kN:.4g} at {o.t_F_out_us:.2f}"
        coefficients.append(Coefficient(f"q = {label(q)}: first peak of the tail-wall force F_out (kN) at t (µs)",
                                        first, None))
    ax[-1, 0].set(xlabel="t (µs)")
    ax[-1, 1].set(xlabel="t (µs)")
    return FigureResult(fig, {"": table}, coefficients)


# ------------------------------------------------------------------ energy partition

def _grid_runs(ctx):
    """The N × q grid of Fig. 2.11 and 2.19–2.21, 1000 µs each, sampled every 0.5 µs."""
    return {(n, q): record(base_scene(**keys(grains=n, taper=q)), duration_us=1000.0, interval_us=0.5)
            for n in GRID_N for q in GRID_Q}


def energy_partition(ctx) -> FigureResult:
    """Fig. 2.11: KE/E and PE/E of the whole chain, first 200 µs (a fifth of the run)."""
    runs = ctx.memo("grid_runs", lambda: _grid_runs(ctx))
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
    s = r.series["energy"]
    mean_ke = float(time_average(s.column("KE_J"), s.t_us, start_us=50.0, stop_us=200.0) / r.observables.KE_in_J)
    coefficients.append(Coefficient("⟨KE⟩/E, N = 20, q = 0, 50–200 µs", mean_ke, "0.55–0.57", "seed: 55–57 % kinetic"))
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
    return FigureResult(fig, {"": table}, [Coefficient("recurrence time τ (µs), first cycle", recurrence, "just under 80"),
                         Coefficient("τ of the following cycles (µs)", ", ".join(f"{c:.1f}" for c in cycles[1:6]), None,
                                     "seed: decreases slightly with every cycle")])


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
            coefficients.append(Coefficient("pulse speed, N = 20, q = 0 (mm/µs)", _arrival_speed(first, t_peak), 1.0,
                                            "seed: 'approximately 1 mm/µs'"))
    ax[-1, 0].set(xlabel="t (µs)")
    return FigureResult(fig, {"": {k: np.concatenate(v) for k, v in rows.items()}}, coefficients)


# ------------------------------------------------------------------ velocity distributions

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


# ------------------------------------------------------------------ virial theorem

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
    return FigureResult(fig, {"": _long_table(["n", "N"], [exponents, grains], {"mean_ke_over_E": mean})},
                        [Coefficient("max |⟨KE⟩/(n/(n+2)) − 1| over n, N", worst, 0.0, "seed: independent of N")])


def virial_vs_exponent(ctx) -> FigureResult:
    """Fig. 2.18: ⟨KE⟩/E (mean over N) versus n with n/(n + 2) (eq. 2.11)."""
    grains, exponents, mean = ctx.memo("virial", lambda: _virial_runs(ctx))
    fig, ax = new_figure(1, 1, width=5.0, height=4.0)
    nn = np.linspace(exponents.min(), exponents.max(), 100)
    ax[0, 0].plot(np.repeat(exponents, grains.size), mean.ravel(), "o", mfc="none", label="simulation")
    ax[0, 0].plot(nn, virial_kinetic_fraction(nn), "--", label="n/(n + 2)")
    ax[0, 0].set(xlabel="n", ylabel="⟨KE⟩/E")
    ax[0, 0].legend()
    coefficients = [Coefficient(f"⟨KE⟩/E at n = {n:g} (mean over N)", float(mean[i].mean()), virial_kinetic_fraction(n),
                                "seed: eq. 2.11" + ("; its text: 0.55" if n == 2.5 else ""))
                    for i, n in enumerate(exponents)]
    table = {"n": exponents, "mean_ke_over_E": mean.mean(axis=1), "virial": virial_kinetic_fraction(exponents)}
    return FigureResult(fig, {"": table}, coefficients)


def _grain_partition(ctx, stop_us: float) -> FigureResult:
    runs = ctx.memo("grid_runs", lambda: _grid_runs(ctx))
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


# ------------------------------------------------------------------ fluctuations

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
            r = record(base_scene(**keys(grains=g, taper=0.0, exponent=n)), duration_us=duration, interval_us=0.2,
                       series=("energy",))
            s = r.series["energy"]
            ke = s.column("KE_J") / r.observables.KE_in_J
            mean_f[i, j] = mean_fluctuation(ke)
            if g == grains[-1]:
                traces[n] = (s.t_us, fluctuation(ke))
    return np.array(grains), np.array(exponents), mean_f, traces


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
    return FigureResult(fig, {"": table}, [Coefficient(f"⟨F⟩(n = {n:g}, N = {grains[-1]})", float(mean_f[k, -1]),
                                                       float(fl.seed_mean_fluctuation(n, grains[-1])), "seed eq. 2.13/2.14")
                                           for k, n in enumerate(exponents)])


def _fit_all(grains, exponents, mean_f):
    fits = []
    for i in range(len(exponents)):
        try:
            fits.append(fit_fluctuation_decay(grains, mean_f[i]))
        except RuntimeError:
            fits.append((np.nan, np.nan, np.nan))
    return np.array(fits)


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
    coefficients = [Coefficient("⟨k⟩ (mean over n ≥ 2.5)", float(np.mean(fits[use, 1])), fl.SEED_K)]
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
        coefficients += [Coefficient("A(n): α", alpha, fl.SEED_A[0]), Coefficient("A(n): β", beta, fl.SEED_A[1]),
                         Coefficient("A(n): γ", gamma, fl.SEED_A[2])]
    except (RuntimeError, TypeError) as exc:
        coefficients.append(Coefficient("A(n) fit", f"failed ({exc})", "0.2052·exp(−0.1898n) + 0.04246"))
    try:
        if use.sum() < 5:
            raise TypeError(f"{use.sum()} values of n for 4 parameters")
        params = fl.fit_sigmoid(exponents[use], fits[use, 2])
        ax[1, 1].plot(nn, fl.sigmoid(nn, *params), "--", label="fit")
        coefficients += [Coefficient(f"B(n): {name}", p, s)
                         for name, p, s in zip(("bottom", "top", "n½", "width"), params, fl.SEED_B)]
    except (RuntimeError, TypeError) as exc:
        coefficients.append(Coefficient("B(n) fit", f"not made ({exc})", "sigmoid of eq. 2.14"))
    ax[1, 0].legend(fontsize="small")
    ax[1, 1].legend(fontsize="small")
    table = _long_table(["n", "N"], [exponents, grains], {"mean_F": mean_f})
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
    table = _long_table(["n", "N"], [exponents, grains], {"mean_F": mean_f,
                                                         "seed_model": fl.seed_mean_fluctuation(*np.meshgrid(exponents, grains, indexing="ij"))})
    return FigureResult(fig, {"": table}, [Coefficient("rms(⟨F⟩ − seed model), n ≥ 2.5", rms, 0.0)])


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
            coefficients.append(Coefficient(f"N = {g}: A, B (m/s), σ (µs)", ", ".join(f"{p:.4g}" for p in params), None,
                                            "seed: fits poor (large scatter)"))
        except RuntimeError:
            coefficients.append(Coefficient(f"N = {g}: eq. 2.15 fit", "failed", None, "seed: fits poor (large scatter)"))
        ax[k, 0].set(ylabel="|v|max (m/s)", title=f"N = {g}")
    ax[-1, 0].set(xlabel="t (µs)")
    return FigureResult(fig, {"": table}, coefficients)


# ------------------------------------------------------------------ E_K(ω, q) model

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
        _pcolor(a, omegas, q_pct, z, xlabel="ω", ylabel="q (%)", title=title, vmin=0.0, vmax=float(e_k.max()))
    _pcolor(ax[0, 3], omegas, q_pct, seed - e_k, xlabel="ω", ylabel="q (%)", title="seed model − simulation", cmap="coolwarm")
    coefficients = [Coefficient("A = E_K(N=20, q=0, ω=0)", prefactor, weibull.SEED_A)]
    powers = range(len(b_poly) - 1, -1, -1)
    coefficients += [Coefficient(f"B: coefficient of q^{p}", float(b), s) for p, b, s in zip(powers, b_poly, weibull.SEED_B)]
    coefficients += [Coefficient(f"D: coefficient of q^{p}", float(d), s) for p, d, s in zip(powers, d_poly, weibull.SEED_D)]
    coefficients += [Coefficient("max |our fit − simulation|", float(np.abs(ours - e_k).max()), None),
                     Coefficient("max |seed eq. 2.17 − simulation|", float(np.abs(seed - e_k).max()), None,
                                 "q in per cent, ω as a fraction")]
    table = _long_table(["q_percent", "omega"], [q_pct, omegas], {"E_K": e_k, "E_K_fit": ours, "E_K_seed_model": seed})
    return FigureResult(fig, {"": table}, coefficients)
