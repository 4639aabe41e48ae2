"""Chapter 3 of the seed and its Appendix D: the decorated tapered chain (DTC).

- 3.2 hard-sphere E_K(N, q_d) for several f (eq. 3.25);
- 3.3 numerical E_K(N, q_d) for the same f (first peak of the tail grain);
- 3.4, D.1–D.10 kinetic energy per grain of N = 15 DTCs, q_d ∈ {0, 0.05, 0.1}
  × f ∈ {1.0, 0.7, 0.3}, at 52 µs and at 10, 20, …, 100 µs, each panel with
  the system KE(t) as an inset (the black dot marks the snapshot time).
"""
from __future__ import annotations

import numpy as np

from discrete.analysis import snapshot
from discrete.analysis.surfaces import surface

from .common import Coefficient, FigureResult, about, base_scene, keys, label, new_figure, record

SNAPSHOT_Q = (0.0, 0.05, 0.1)
SNAPSHOT_F = (1.0, 0.7, 0.3)


def _decorated_axes(ctx):
    if ctx.reduced:
        return [3, 5, 9, 15], [0.0, 0.05, 0.1], [0.3, 0.7, 1.0]
    return list(range(3, 22, 2)), [k / 100 for k in range(11)], [0.3, 0.5, 0.7, 0.9, 1.0]


def _panels(ax, interstitials, tapers, grains, values, title):
    for k, f in enumerate(interstitials):
        mesh = ax[0, k].pcolormesh(tapers, grains, values[k], shading="nearest", vmin=0.0, vmax=1.0)
        ax[0, k].set(xlabel="q_d", ylabel="N", title=f"{title}, f = {f:g}")
    ax[0, -1].figure.colorbar(mesh, ax=ax[0, -1])


def _long(interstitials, grains, tapers, values):
    ff, nn, qq = np.meshgrid(interstitials, grains, tapers, indexing="ij")
    return {"f": ff.ravel(), "N": nn.ravel(), "q_d": qq.ravel(), **{k: np.asarray(v).ravel() for k, v in values.items()}}


def _hard_sphere(grains, tapers, interstitials):
    from discrete import hardsphere

    return np.array([[[float(hardsphere.decorated(n, q, f)) for q in tapers] for n in grains] for f in interstitials])


def hard_sphere_decorated(ctx) -> FigureResult:
    """Fig. 3.2: hard-sphere E_K of the DTC (eq. 3.25) over N × q_d for several f."""
    grains, tapers, interstitials = _decorated_axes(ctx)
    e_k = _hard_sphere(grains, tapers, interstitials)
    fig, ax = new_figure(1, len(interstitials), width=3.3, height=3.0)
    _panels(ax, interstitials, tapers, grains, e_k, "hard sphere")
    value = float(_hard_sphere([5], [0.1], [0.3])[0, 0, 0])
    return FigureResult(fig, {"": _long(interstitials, grains, tapers, {"E_K": e_k})},
                        [Coefficient("E_K hard sphere (f=0.3, N=5, q_d=0.1)", value, None,
                                     "seed: HSA 'grossly exaggerates' the mitigation")])


def decorated_surfaces(ctx) -> FigureResult:
    """Fig. 3.3: numerical E_K of the DTC over N × q_d for several f (the CSV adds F_N and F_N_wall, as Fig. 2.9)."""
    grains, tapers, interstitials = _decorated_axes(ctx)
    base = base_scene(**keys(kind="decorated", grains=5))
    data = surface(base, {"chain.interstitial": interstitials, "chain.grains": grains, "chain.taper": tapers},
                   net_forces=True)
    fig, ax = new_figure(1, len(interstitials), width=3.3, height=3.0)
    _panels(ax, interstitials, tapers, grains, data["E_K"], "numerical")
    point = surface(base, {"chain.interstitial": [0.3], "chain.grains": [5], "chain.taper": [0.1]})["E_K"].item()
    hs = _hard_sphere(grains, tapers, interstitials)
    return FigureResult(fig, {"": _long(interstitials, grains, tapers, {"E_K": data["E_K"], "F_N": data["F_N"],
                                                                       "F_N_wall": data["F_N_wall"],
                                                                       "E_K_hard_sphere": hs})},
                        [Coefficient("E_K(f=0.3, N=5, q_d=0.1)", point,
                                     about(0.10, 0.01, "§3.3.1", "'about 10 %', read as 9–11 %")),
                         Coefficient("share of grid points with f ≤ 0.7 where numerical E_K > hard sphere",
                                     float(np.mean((data["E_K"] > hs)[np.array(interstitials) <= 0.7])), None,
                                     "seed: hard spheres greatly over-predict the mitigation of the DTC")])


def _snapshot_runs(ctx):
    runs = {}
    for q in SNAPSHOT_Q:
        for f in SNAPSHOT_F:
            scene = base_scene(**keys(kind="decorated", grains=15, taper=q, interstitial=f))
            runs[(q, f)] = record(scene, duration_us=100.0, interval_us=0.05, series=("energy", "kinetic_energy"))
    return runs


def _snapshot(ctx, at_us: float) -> FigureResult:
    runs = ctx.memo("dtc_snapshots", lambda: _snapshot_runs(ctx))
    fig, ax = new_figure(len(SNAPSHOT_Q), len(SNAPSHOT_F), width=3.2, height=2.4, sharey=True)
    table = {"grain": np.arange(1, 16)}
    for (q, f), r in runs.items():
        grains_ke, energy = r.series["kinetic_energy"], r.series["energy"]
        ke = snapshot(grains_ke.values, grains_ke.t_us, at_us) / r.observables.KE_in_J
        a = ax[SNAPSHOT_Q.index(q), SNAPSHOT_F.index(f)]
        a.bar(table["grain"], ke, color=["C0" if i % 2 == 0 else "C1" for i in range(15)])
        a.set(title=f"q_d = {label(q)}, f = {f:g}", xlabel="grain (1 = head)")
        inset = a.inset_axes((0.55, 0.55, 0.42, 0.4))
        system = energy.column("KE_J") / r.observables.KE_in_J
        inset.plot(energy.t_us, system, lw=0.6)
        inset.plot([at_us], [np.interp(at_us, energy.t_us, system)], "ko", ms=3)
        inset.tick_params(labelsize=5)
        table[f"ke_over_ke_in_q{label(q)}_f{f:g}"] = ke
    for row in ax:
        row[0].set(ylabel="KE_i/KE_in")
    return FigureResult(fig, {"": table})


def decorated_snapshot_52(ctx) -> FigureResult:
    """Fig. 3.4: KE per grain of nine N = 15 DTCs at t = 52 µs."""
    return _snapshot(ctx, 52.0)


def _appendix(k):
    def figure(ctx) -> FigureResult:
        return _snapshot(ctx, 10.0 * k)

    figure.__name__ = f"decorated_snapshot_d{k}"
    figure.__doc__ = f"Fig. D.{k}: as Fig. 3.4 at t = {10 * k} µs."
    return figure


for _k in range(1, 11):
    globals()[f"decorated_snapshot_d{_k}"] = _appendix(_k)
