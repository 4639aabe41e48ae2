"""``taperchain run --out DIR --plot``: one picture of a run's recorded series.

Panels appear only for what the scene recorded: the head-grain velocity
(always), the kinetic-energy landscape grain × time (``kinetic_energy``),
the energy partition KE/E, PE/E (``energy``) and the tail-wall force
(``contact_forces``). The first-peak times are marked. Matplotlib's Agg
canvas, no pyplot, no display.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np


def plot_overview(result, path: str | Path) -> None:
    """Write the overview PNG of a recorded :class:`discrete.solver.Result`."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    s = result.series
    t = s["t_us"]
    panels = ["head"] + [p for p, key in (("landscape", "ke_J"), ("energy", "system_ke_J"), ("force", "force_kN"))
                         if key in s]
    fig = Figure(figsize=(7.5, 2.2 * len(panels)), layout="constrained")
    axes = np.atleast_1d(fig.subplots(len(panels), 1, sharex=True))
    for ax, panel in zip(axes, panels):
        if panel == "head":
            ax.plot(t, s["head_v_m_s"], lw=0.9)
            ax.set_ylabel("head v (m/s)")
        elif panel == "landscape":
            ke = s["ke_J"] / result.KE_in_J
            ax.imshow(ke.T, aspect="auto", origin="lower", cmap="magma", interpolation="nearest",
                      extent=(t[0], t[-1], 0.5, ke.shape[1] + 0.5), vmin=0.0, vmax=max(float(ke.max()), 1e-12))
            ax.set_ylabel("grain (KE/KE_in)")
        elif panel == "energy":
            e = result.KE_in_J
            ax.plot(t, s["system_ke_J"] / e, label="KE/E")
            ax.plot(t, s["system_pe_J"] / e, label="PE/E")
            ax.set_ylabel("energy / KE_in")
            ax.legend(fontsize=7, loc="upper right")
        else:
            ax.plot(t, s["force_kN"][:, -1], lw=0.9)
            ax.set_ylabel("tail-wall F (kN)")
        for when, style in ((result.t_peak_us, ":"), (result.t_F_out_us, "--")):
            if when is not None:
                ax.axvline(when, color="0.5", ls=style, lw=0.8)
    axes[-1].set_xlabel("t (µs)")
    c = result.scene.chain
    e_k = "n/a" if result.E_K is None else f"{result.E_K:.4f}"
    fig.suptitle(f"{c.kind} chain, N = {result.chain.grains}, q = {c.taper:g}, "
                 f"{result.scene.impact.velocity_m_s:g} m/s: E_K = {e_k} (dotted: tail KE peak, dashed: F_out peak)",
                 fontsize="small")
    fig.savefig(path, dpi=110)
