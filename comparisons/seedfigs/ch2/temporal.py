"""Seed §2.3.1: the tail grain's kinetic energy in time (Fig. 2.4, 2.5).

The seed's SiC chains (KE_in = 0.0838 J), ω = 0.05 (the captions' 0.5 is a
misprint), N = 15 and 20, over 500 µs: the first arrival of the pulse and the
reverberations that follow.
"""
from __future__ import annotations

import numpy as np

from ..common import SEED_KE_IN_SIC, Coefficient, FigureResult, base_scene, keys, label, new_figure, on_grid, record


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
    return FigureResult(fig, {"": table}, [Coefficient("KE_in (J), SiC, r = 5 mm, 10 m/s", ke_in, SEED_KE_IN_SIC)])


def tail_energy_n15(ctx) -> FigureResult:
    """Fig. 2.4: KE(t) of the tail grain, N = 15, ω = 0.05 (the caption's 0.5 is a misprint), SiC."""
    return _tail_energy(ctx, 15)


def tail_energy_n20(ctx) -> FigureResult:
    """Fig. 2.5: as Fig. 2.4 with N = 20."""
    return _tail_energy(ctx, 20)
