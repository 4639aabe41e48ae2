"""Seed §2.3.1: the grains near the tail (Fig. 2.6, 2.7).

The N = 15 SiC chains of Fig. 2.4 (ω = 0.05), q = 0 and 0.1: displacement,
velocity and kinetic energy of grains 11–15 with the times the seed's text
reads off them (Fig. 2.6), and the net force m·a = F_(i−1,i) − F_(i,i+1) on the
head and tail grains (Fig. 2.7).
"""
from __future__ import annotations

import numpy as np

from discrete.analysis.forces import net_forces_kN, seed_force_ratio

from ..common import (SEED_KE_IN_SIC, Coefficient, FigureResult, about, base_scene, keys, label, new_figure, on_grid,
                      record, within)



#: The chains of Fig. 2.4 the seed takes apart in Fig. 2.6/2.7: N = 15, SiC, ω = 0.05.
TAIL_CHAIN = {"grains": 15, "restitution": 0.05, "material": "SiC"}
#: One series set for both figures: one compiled kernel serves every run.
TAIL_SERIES = ("positions", "velocities", "kinetic_energy", "contact_forces", "energy")
ONSET_M_S = 0.1        # a grain "responds" once |v| exceeds 1 % of the 10 m/s impact
SEED_RADII_MM = (1.74, 1.57, 1.41, 1.27, 1.14)   # grains 11–15, q = 0.1 (Fig. 2.6 caption)
MEASURABLE = 0.01      # a grain's KE is "measurable" above 1 % of KE_in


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


#: Times the seed's text reads off its Fig. 2.6 plots agree to ±1 µs, or ±0.5 µs where it gives a half µs.
PLOT_US, HALF_US = 1.0, 0.5
TEXT = "§2.3.1"


def _tail_grain_numbers(runs, passage, times) -> list[Coefficient]:
    """Fig. 2.6: the radii and the times the seed's text states, ours beside them."""
    mono, taper = runs[0.0], runs[0.1]
    c = [Coefficient("KE_in (J), SiC, r = 5 mm, 10 m/s", mono.observables.KE_in_J, SEED_KE_IN_SIC)]
    c += [Coefficient(f"r_{i + 1} (mm), q = 0.1", float(taper.chain.radii_mm[i]),
                      about(seed, 0.005, "Fig. 2.6 caption", "radii printed to 0.01 mm"))
          for i, seed in zip(range(10, 15), SEED_RADII_MM)]
    p0, p1 = (lambda i: passage[(0.0, i)]), (lambda i: passage[(0.1, i)])
    window = f"onset |v_11| > {ONSET_M_S:g} m/s; end |v_11| < {ONSET_M_S:g} m/s after the reflected pulse"
    c += [Coefficient("q = 0: grains 11–15 first receive the pulse at (µs)", p0(10)["onset"],
                      about(40.0, 5.0, TEXT, "'receive and reflect the propagating impulse between 40-120 µs', "
                                              "round numbers (to 10 µs)"), window),
          Coefficient("q = 0: ... and have reflected it by (µs)", p0(10)["end"],
                      about(120.0, 5.0, TEXT, "the same sentence")),
          Coefficient("q = 0: delay between neighbours' onsets (µs)", float(np.mean(np.diff(times["onset_us_q0"]))),
                      about(5.0, PLOT_US, TEXT, "'about 5 µs of compression for a given grain before it noticeably "
                                                "responds'")),
          Coefficient("q = 0: v_11 peak − onset of grain 13 (µs)", float(p0(10)["peak"] - p0(12)["onset"]),
                      about(0.0, PLOT_US, TEXT, "grain 11 peaks 'just about the time particle 13 starts to respond'")),
          Coefficient("q = 0: first KE peak of grain 13 (µs)", float(p0(12)["peak"]),
                      about(62.5, HALF_US, TEXT, "'the peak KE of particle 13 occuring at 62.5 µs'")),
          Coefficient("q = 0: first KE peak of the tail grain 15 (µs)", float(p0(14)["peak"])),
          Coefficient("q = 0: tail grain rebounds (v = 0) at (µs)", float(p0(14)["reverse"]))]
    energy = mono.series["energy"]
    t, kinetic, potential = energy.t_us, energy.column("KE_J"), energy.column("PE_J")
    lo, hi = p0(10)["onset"], p0(10)["end"] if np.isfinite(p0(10)["end"]) else t[-1]
    inside = np.flatnonzero((t >= lo) & (t <= hi))
    j = inside[np.argmax(potential[inside])]
    total = kinetic[j] + potential[j]
    first = min(range(10, 15), key=lambda i: p0(i)["reverse"])
    c += [Coefficient("q = 0: system PE maximum at (µs)", float(t[j]),
                      about(77.0, PLOT_US, TEXT, "'at approximately 77 µs, nearly all energy is briefly stored as "
                                                 "elastic potential energy'")),
          Coefficient("q = 0: PE/(KE + PE) there", float(potential[j] / total),
                      within(0.95, 1.0, TEXT, "'nearly all energy', read as ≥ 95 %")),
          Coefficient("q = 0: first of grains 11–15 to reverse (grain number)", first + 1,
                      about(14, 0, TEXT, "'the fourteenth grain is the first particle to reverse direction'")),
          Coefficient("q = 0: ... and the time it reverses (µs)", p0(first)["reverse"], None,
                      "seed: while the tail grain is still compressing the wall")]
    c += [Coefficient("q = 0.1: grains 11–15 first receive the pulse at (µs)", p1(10)["onset"]),
          Coefficient("q = 0.1: ... and have reflected it by (µs)", p1(10)["end"], None,
                      "as for q = 0; later motion is noise"),
          Coefficient("q = 0.1: grain 11 accelerates (onset, µs)", float(p1(10)["onset"]),
                      about(25.0, PLOT_US, TEXT, "'particle 11 accelerates at about 25 µs'")),
          Coefficient("q = 0.1: grain 11 compresses grain 12 before it moves (µs)",
                      float(p1(11)["onset"] - p1(10)["onset"]),
                      about(2.0, PLOT_US, TEXT, "'compresses particle 12 for nearly 2 µs before it starts to move'"),
                      "difference of the onsets"),
          Coefficient("q = 0.1: grain 11 slows down (its v peak, µs)", float(p1(10)["peak"]),
                      about(28.0, PLOT_US, TEXT, "'particle 11 slows down at about 28 µs'")),
          Coefficient("q = 0.1: first KE peak of the tail grain 15 (µs)", float(p1(14)["peak"])),
          Coefficient("q = 0.1: tail grain rebounds (v = 0) at (µs)", float(p1(14)["reverse"]),
                      about(32.5, HALF_US, TEXT, "'the tail particle rebounds at about 32.5 µs'")),
          Coefficient("onset of grain 11, q = 0.1 / q = 0", float(p1(10)["onset"] / p0(10)["onset"]),
                      about(0.5, 0.1, TEXT, "'in about half the time as the monodisperse case', read as 0.4–0.6")),
          Coefficient("tail rebound time, q = 0.1 / q = 0", float(p1(14)["reverse"] / p0(14)["reverse"]),
                      about(0.5, 0.1, TEXT, "'about half the time', read as 0.4–0.6"))]
    # "All particles shown have a measurable amount of energy when the tail particle rebounds ... which is
    # absent in the monodisperse chain": grains 11–14 (the tail grain itself is at rest as it rebounds)
    for q, r in runs.items():
        s, at = r.series["kinetic_energy"], passage[(q, 14)]["reverse"]
        ke = s.values[np.searchsorted(s.t_us, at), 10:14] / r.observables.KE_in_J
        if q == 0.0:
            c.append(Coefficient("q = 0: largest KE_i/KE_in of grains 11–14 at the tail rebound", float(ke.max()),
                                 within(0.0, MEASURABLE, TEXT, f"'absent in the monodisperse chain': < {MEASURABLE:g}")))
        else:
            c.append(Coefficient(f"q = {label(q)}: smallest KE_i/KE_in of grains 11–14 at the tail rebound",
                                 float(ke.min()), within(MEASURABLE, 1.0, TEXT,
                                                         f"'all particles shown have a measurable amount of energy': "
                                                         f"≥ {MEASURABLE:g}")))
    ratio = times["vmax_m_s_q0.1"] / times["vmax_m_s_q0"]
    c.append(Coefficient("max v of grains 11–15, q = 0.1 / q = 0: largest over the grains", float(ratio.max()),
                         about(3.0, 0.5, "Fig. 2.6 caption", "'velocities are higher (up to a factor of 3 in the plots)'"),
                         "per grain 11–15: " + ", ".join(f"{x:.2f}" for x in ratio),
                         mismatch="ours grows from 3.2 (grain 11) to 4.6 (tail grain 15); the seed's 3 is read off its "
                                  "plots, whose panels may not show the tail grain's peak; the test checks the ratio "
                                  "exceeds 1 and grows towards the tail, as a taper that speeds the grains up must"))
    return c


def head_tail_forces(ctx) -> FigureResult:
    """Fig. 2.7: net force on the head and tail grains, N = 15, ω = 0.05 (the caption's 0.5 is a misprint), SiC.

    + = towards the tail; the seed plots the opposite ("negative forces imply
    acceleration towards the smaller end"). The CSV adds the tail-wall force.
    The coefficients put the seed's F_out (the first peak of the tail grain's net
    force into the wall, discrete/analysis/forces.py) beside the wall's.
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
        net = net_forces_kN(forces.values)
        head, tail = on_grid(t_grid, forces.t_us, net[:, 0]), on_grid(t_grid, forces.t_us, net[:, -1])
        table[f"F_head_kN_q{label(q)}"], table[f"F_tail_kN_q{label(q)}"] = head, tail
        table[f"F_tail_wall_kN_q{label(q)}"] = on_grid(t_grid, forces.t_us, forces.column(f"F_{grains}_tailwall_kN"))
        ax[k, 0].plot(t_grid, head, lw=0.6)
        ax[k, 1].plot(t_grid, tail, lw=0.6)
        ax[k, 0].set(ylabel="F (kN)", title=f"head grain 1, q = {label(q)}")
        ax[k, 1].set(title=f"tail grain 15, q = {label(q)}")
        o = r.observables
        seed_ratio = seed_force_ratio(forces.values, forces.t_us)
        coefficients += [
            Coefficient(f"q = {label(q)}: first peak of the tail-wall force F_out_kN", np.nan if o.F_out_kN is None
                        else o.F_out_kN, None, "" if o.t_F_out_us is None else f"at {o.t_F_out_us:.2f} µs"),
            Coefficient(f"q = {label(q)}: the seed's F_out, first peak of the net force on the tail grain (kN)",
                        seed_ratio["F_tail_net_kN"], None, f"at {seed_ratio['t_F_tail_net_us']:.2f} µs "
                        "(0.02 µs samples; §2.3.2)"),
            Coefficient(f"q = {label(q)}: the seed's F_N = F_tail_net/F_head_net", seed_ratio["F_N"], None,
                        f"head grain's first net-force peak {seed_ratio['F_head_net_kN']:.4g} kN; ω = 0.05")]
    ax[-1, 0].set(xlabel="t (µs)")
    ax[-1, 1].set(xlabel="t (µs)")
    return FigureResult(fig, {"": table}, coefficients)
