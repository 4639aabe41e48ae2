"""Hybrid chains against the full FEM and the all-discrete chain (docs/hybrid.md has the tables and figures).

    python -m comparisons.hybrid_study elastic    [--out DIR]   # N = 5, q = 0.07, Ti6Al4V, 10 m/s: k = 1, 2, 3
    python -m comparisons.hybrid_study plastic    [--out DIR]   # the same at 30 m/s, Johnson–Cook, k = 2
    python -m comparisons.hybrid_study study      [--out DIR] [--law L] [--speeds V ...] [--runs V=DIR ...]   # N = 20 Cu vs discrete
    python -m comparisons.hybrid_study pair       [--out DIR]   # the interface pair against the full FEM pair

Every run is a scene solved through the solver registry (taperchain/solvers.py), serial; each part writes
``<part>.csv`` (one row per run: the settings, the observables, the RMS differences of the head and
tail-grain velocities in units of v0, the energy error, the wall and kernel times) and a figure into
``--out`` (default docs/figures/hybrid). The full-FEM references are cached in ``--out`` as
``<part>_fem_*.npz`` (head/tail velocities and the observables), so a part re-run compares new hybrids with
the stored references.

RMS of two velocity histories: over the full FEM's samples up to the earlier of the two ends, the hybrid's
interpolated linearly onto them, √(mean (v_h − v_f)²)/v0.
"""
from __future__ import annotations

import argparse
import csv
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from taperchain import solvers
from taperchain.model.scene import load_scene

OUT = Path(__file__).resolve().parents[1] / "docs" / "figures" / "hybrid"

#: The seed's N = 5, q = 0.07 Ti6Al4V chain with free ends (the acceptance chain of docs/hybrid.md).
N5 = ["chain.grains=5", "chain.taper=0.07", "chain.head_radius_mm=5", "chain.material=Ti6Al4V", "walls.head=none",
      "walls.tail=none"]
SERIES = ("head_velocity", "velocities", "energy", "contact_forces")


def scene_of(settings: list[str], kind: str, k: int | None = None):
    extra = [f"solver.kind={kind}"] + ([f"hybrid.fem_spheres={k}"] if kind == "hybrid" else [])
    return load_scene(overrides=list(settings) + extra)


def solve(settings: list[str], kind: str, k: int | None = None) -> tuple:
    """(run, wall seconds) of the scene ``settings`` with solver ``kind`` (hybrid: ``k`` FEM spheres)."""
    scene = scene_of(settings, kind, k)
    start = time.perf_counter()
    run = solvers.solve(scene, series=SERIES)
    return run, time.perf_counter() - start


def histories(run) -> dict:
    """t, head and tail velocities (m/s), observables of a Run."""
    v = run.series["velocities"]
    return {"t_us": v.t_us, "head_m_s": v.values[:, 0], "tail_m_s": v.values[:, -1], **run.observables.to_dict()}


def rms(reference: dict, other: dict, column: str, v0: float) -> float:
    t = reference["t_us"]
    end = min(t[-1], other["t_us"][-1])
    keep = t <= end
    mine = np.interp(t[keep], other["t_us"], other[column])
    return float(np.sqrt(np.mean((mine - reference[column][keep]) ** 2)) / v0)


def reference(out: Path, name: str, settings: list[str]) -> dict:
    """The full FEM run of ``settings``, cached as ``out/<name>.npz``."""
    path = out / f"{name}.npz"
    if path.exists():
        data = np.load(path, allow_pickle=False)
        return {k: (data[k] if data[k].ndim else data[k].item()) for k in data.files}
    run, wall = solve(settings, "fem")
    h = histories(run) | {"wall_s": wall, "kernel_s": run.cost.kernel_s, "elements": run.cost.elements,
                          "steps": run.cost.steps}
    np.savez(path, **{k: np.asarray(np.nan if v is None else v) for k, v in h.items()})
    return h


def compare(out: Path, part: str, settings: list[str], ks: tuple, v0: float, law: str = "hertz") -> list[dict]:
    """Hybrids with k FEM spheres (their grains' contact.law ``law``) against the full FEM of ``settings``; the rows
    of ``<part>.csv``."""
    ref = reference(out, f"{part}_fem", settings)
    rows = []
    for k in ks:
        run, wall = solve(settings + ([f"contact.law={law}"] if law != "hertz" else []), "hybrid", k)
        h = histories(run)
        rows.append({"k": k, "law": law, "E_K": h["E_K"], "E_K_fem": float(ref["E_K"]),
                     "E_K_rel": h["E_K"] / float(ref["E_K"]) - 1.0 if h["E_K"] is not None else None,
                     "rms_head_v0": rms(ref, h, "head_m_s", v0), "rms_tail_v0": rms(ref, h, "tail_m_s", v0),
                     "energy_error": h["energy_error"], "fem_energy_error": float(ref["energy_error"]),
                     "t_peak_us": h["t_peak_us"], "t_peak_fem_us": float(ref["t_peak_us"]),
                     "wall_s": wall, "kernel_s": run.cost.kernel_s, "fem_wall_s": float(ref["wall_s"]),
                     "fem_kernel_s": float(ref["kernel_s"]), "elements": run.cost.elements,
                     "fem_elements": int(ref["elements"])})
        np.savez(out / f"{part}_hybrid_k{k}{_suffix(law)}.npz", **{n: np.asarray(np.nan if x is None else x) for n, x in h.items()})
        print(json.dumps(rows[-1]), flush=True)
    return rows


def _suffix(law: str) -> str:
    return "" if law == "hertz" else "_" + law


def write_csv(path: Path, rows: list[dict]) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def plot(out: Path, part: str, ks: tuple, v0: float, law: str = "hertz") -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ref = np.load(out / f"{part}_fem.npz")
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharex=True)
    for ax, col, title in zip(axes, ("head_m_s", "tail_m_s"), ("head sphere", "tail grain")):
        ax.plot(ref["t_us"], ref[col] / v0, "k-", lw=2.2, label="full FEM")
        for k in ks:
            h = np.load(out / f"{part}_hybrid_k{k}{_suffix(law)}.npz")
            ax.plot(h["t_us"], h[col] / v0, "--", lw=1.2, label=f"hybrid k = {k}")
        ax.set_title(title)
        ax.set_xlabel("t (µs)")
        ax.set_ylabel("v / v0")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / f"{part}{_suffix(law)}.png", dpi=130)


#: The N = 20 copper chain of scenes/hybrid_cu_n20.toml (Fig. 4.5's physics in the FEM spheres).
CU20 = ["chain.grains=20", "chain.taper=0.07", "chain.head_radius_mm=5", "chain.material=Cu", "walls.head=none",
        "walls.tail=none", "effects.plasticity=johnson-cook", "effects.rate=true", "effects.heating=true",
        "effects.eos=mie-gruneisen", "effects.finite_strain=true", "mesh.h_contact_mm=0.2", "mesh.h_bulk_mm=0.4",
        "run.max_wall_s=30000", "outputs.interval_us=0.05"]
#: What the scene needs at a speed (the FEM's own rules): ≥ 5 elements across the 10 m/s Hertz contacts, a patch
#: holding the 100 m/s plastic contact, patches to 0.98 R for the 500 m/s pancakes (scenes/hybrid_cu_n20.toml).
STUDY_OVERRIDES = {10.0: ["mesh.h_contact_mm=0.15"], 100.0: ["mesh.patch_factor=3.5"],
                   500.0: ["mesh.patch_max_fraction=0.98"]}
STUDY_SPEEDS = (10.0, 100.0, 250.0, 500.0)
STUDY_K = 3


@dataclass
class Finished:
    """A finished hybrid run read back from its folder (taperchain run --out): what the study needs of a Run."""

    observables: object
    details: dict
    cost: object
    series: dict
    #: the grains' contact.law of the run (its scene.toml)
    law: str = "hertz"

    @classmethod
    def read(cls, folder: Path) -> "Finished":
        from types import SimpleNamespace

        from taperchain.model.run import Series

        summary = json.loads((folder / "summary.json").read_text())
        data = np.load(folder / "series.npz")
        observables = SimpleNamespace(**{k: summary.get(k) for k in ("E_K", "F_tail_net_kN", "t_peak_us", "KE_in_J",
                                                                     "energy_error")})
        cost = SimpleNamespace(kernel_s=summary["kernel_s"], steps=summary["steps"], elements=summary.get("elements"),
                               wall_s=summary["wall_s"])
        v = Series("velocities", data["velocities__t_us"], tuple(data["velocities__columns"]), data["velocities"])
        law = load_scene(folder / "scene.toml").contact.law
        return cls(observables, summary, cost, {"velocities": v}, law)


def study(out: Path, speeds=STUDY_SPEEDS, k: int = STUDY_K, runs: dict | None = None, law: str = "hertz") -> list[dict]:
    """E_K and F_out of the N = 20 copper chain, hybrid (k FEM spheres) against the all-discrete chain, per speed;
    the hybrid's plastic work, heat and the tail's share (rows of study.csv). The all-discrete chain is the discrete
    solver's (Hertz) and, with ``law`` a calibrated contact.law, also the chain with that law: a hybrid with no FEM
    sphere (k = 0, the reference chain integrator with the law: tests/hybrid/test_laws.py), since the discrete
    solver's kernels do not carry the laws yet (issue 22, phase 2)."""
    rows = []
    for v in speeds:
        settings = CU20 + [f"impact.velocity_m_s={v:g}"] + STUDY_OVERRIDES.get(v, [])
        discrete_settings = [x for x in settings if x.split("=")[0].split(".")[0] in ("chain", "walls", "impact")]
        d, d_wall, d_stop = solve_or_stop(discrete_settings, "discrete")
        if runs and v in runs:  # a finished run of the same scene (e.g. scenes/hybrid_cu_n20.toml at 500 m/s)
            h = Finished.read(runs[v])
            h_wall = h.cost.wall_s
            h_law = h.law
        else:
            h_law = law
            h, h_wall = solve(settings + ([f"contact.law={law}"] if law != "hertz" else []), "hybrid", k)
        ke_in = h.observables.KE_in_J
        extra = {}
        if law != "hertz":
            dl, dl_wall, dl_stop = solve_or_stop(discrete_settings + [f"contact.law={law}"], "hybrid", 0)
            extra = {"discrete_law": law, "E_K_discrete_law": dl.observables.E_K,
                     "F_tail_net_discrete_law_kN": dl.observables.F_tail_net_kN,
                     "t_peak_discrete_law_us": dl.observables.t_peak_us, "wall_s_discrete_law": dl_wall,
                     "stopped_discrete_law": dl_stop}
        row = {"v0_m_s": v, "k": k, "hybrid_law": h_law, "E_K_hybrid": h.observables.E_K, "E_K_discrete": d.observables.E_K,
               "F_tail_net_hybrid_kN": h.observables.F_tail_net_kN, "F_tail_net_discrete_kN": d.observables.F_tail_net_kN,
               "t_peak_hybrid_us": h.observables.t_peak_us, "t_peak_discrete_us": d.observables.t_peak_us,
               "plastic_work_fraction": (h.details.get("plastic_work_J") or 0.0) / ke_in,
               "heat_fraction": (h.details.get("heat_J") or 0.0) / ke_in,
               "energy_error_hybrid": h.observables.energy_error, "finite_strain": bool(h.details.get("finite_strain")),
               "wall_s_hybrid": h_wall, "kernel_s_hybrid": h.cost.kernel_s, "steps_hybrid": h.cost.steps,
               "elements_hybrid": h.cost.elements, "wall_s_discrete": d_wall,
               "ns_per_element_step": h.details.get("ns_per_element_step"),
               "stopped": (h.details.get("stopped") or {}).get("reason"), "stopped_discrete": d_stop} | extra
        rows.append(row)
        v_h = h.series["velocities"]
        d_v = d.series.get("velocities")
        np.savez_compressed(out / f"study_{v:g}.npz", t_hybrid=v_h.t_us, v_hybrid=v_h.values,
                            t_discrete=d_v.t_us if d_v is not None else np.zeros(0),
                            v_discrete=d_v.values if d_v is not None else np.zeros((0, 0)))
        print(json.dumps(row), flush=True)
        write_csv(out / "study.csv", merged_rows(out / "study.csv", rows))
    return rows


def solve_or_stop(settings: list[str], kind: str, k: int | None = None) -> tuple:
    """(run, wall seconds, None) as :func:`solve`; a run that stops (an all-discrete Hertz chain breaks down at
    500 m/s: a small grain squeezed to nothing between its neighbours) gives (an empty run, wall, the reason)."""
    from types import SimpleNamespace

    from taperchain.errors import InstabilityError

    start = time.perf_counter()
    try:
        run, wall = solve(settings, kind, k)
        return run, wall, None
    except InstabilityError as failure:
        empty = SimpleNamespace(observables=SimpleNamespace(E_K=None, F_tail_net_kN=None, t_peak_us=None), series={})
        return empty, time.perf_counter() - start, " ".join(str(failure).split())


def merged_rows(path: Path, rows: list[dict]) -> list[dict]:
    """``rows`` with the rows of the CSV at ``path`` whose speed they do not have (a study run at one speed adds
    its row to the others'), by speed; the columns those lack are empty."""
    speeds = {float(r["v0_m_s"]) for r in rows}
    kept = []
    if path.exists():
        with open(path) as fh:
            kept = [r for r in csv.DictReader(fh) if float(r["v0_m_s"]) not in speeds]
    columns = list(rows[0]) + [c for r in kept for c in r if c not in rows[0]]
    merged = [{c: r.get(c, "") for c in dict.fromkeys(columns)} for r in kept + rows]
    return sorted(merged, key=lambda r: float(r["v0_m_s"]))


def plot_study(out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with open(out / "study.csv") as fh:
        rows = list(csv.DictReader(fh))
    v = np.array([float(r["v0_m_s"]) for r in rows])
    num = lambda name: np.array([float(r[name]) if r[name] not in ("", "None") else np.nan for r in rows])  # noqa: E731
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6))
    axes[0].loglog(v, num("E_K_hybrid"), "o-", label=f"hybrid (k = {rows[0]['k']}, grains {rows[0]['hybrid_law']})")
    axes[0].loglog(v, num("E_K_discrete"), "s--", label="all discrete (Hertz)")
    law = rows[0].get("discrete_law")
    if law:
        axes[0].loglog(v, num("E_K_discrete_law"), "d:", label=f"all discrete ({law})")
    axes[0].set_ylabel("E_K = KE_out / KE_in")
    axes[1].loglog(v, num("F_tail_net_hybrid_kN") / v, "o-", label="hybrid")
    axes[1].loglog(v, num("F_tail_net_discrete_kN") / v, "s--", label="all discrete (Hertz)")
    if law:
        axes[1].loglog(v, num("F_tail_net_discrete_law_kN") / v, "d:", label=f"all discrete ({law})")
    axes[1].set_ylabel("F_out / v0 (kN per m/s)")
    axes[2].semilogx(v, num("plastic_work_fraction"), "o-", label="plastic work")
    axes[2].semilogx(v, num("heat_fraction"), "^-", label="heat")
    axes[2].set_ylabel("fraction of KE_in (FEM spheres)")
    for ax in axes:
        ax.set_xlabel("v0 (m/s)")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "study.png", dpi=130)


#: The interface pair: FEM sphere 1 (R = 5 mm) and grain 2 (4.65 mm), Ti6Al4V, 10 m/s, free ends, 40 µs, default meshes.
PAIR_RADII_MM = (5.0, 4.65)
PAIR = dict(duration_us=40.0, sample_interval_us=0.05, velocity_m_s=10.0)
#: name → the grain's half (TailCoupling's finite_grain, law)
PAIR_GRAINS = {"hertz half-space": (False, "hertz"), "hertz + Boussinesq": (True, "hertz"),
               "continuum-elastic": (True, "continuum-elastic")}


def pair(out: Path) -> list[dict]:
    """The hybrid pair (FEM sphere 1, grain 2 by each of :data:`PAIR_GRAINS`) against both spheres meshed: velocity
    RMS of each body (v0), contact time and peak force (the impulse rate over 0.5 µs above 1e-3 of its peak) relative
    to the FEM pair's, energy and momentum errors; rows of ``pair.csv``."""
    import fem  # noqa: F401  (dolfinx_solver first)
    from mpi4py import MPI

    from fem.observables import smoothed_rate
    from fem.problem import FemProblem
    from fem.run import run_problem
    from hybrid.coupling import TailCoupling
    from taperchain.model.materials.ti6al4v import TI6AL4V

    def pulse(result, impulse):
        force = smoothed_rate(result.t_us, impulse[:, None], 0.5)[:, 0]
        on = result.t_us[force > 1e-3 * force.max()]
        return on[-1] - on[0], force.max()

    v0 = PAIR["velocity_m_s"]
    full = run_problem(FemProblem.of(radii_mm=PAIR_RADII_MM, **PAIR), comm=MPI.COMM_WORLD)
    vf = full.series["sphere_v_m_s"]
    tc_f, f_f = pulse(full, full.series["contact_impulse_kN_us"][:, 0])
    rows = []
    for name, (finite, law) in PAIR_GRAINS.items():
        coupling = TailCoupling(PAIR_RADII_MM, 1, TI6AL4V, finite_grain=finite, law=law)
        h = run_problem(FemProblem.of(radii_mm=PAIR_RADII_MM[:1], tail_grain_mm=PAIR_RADII_MM[1], couplings=(coupling,),
                                      **PAIR), comm=MPI.COMM_WORLD)
        s = h.series
        vh = np.column_stack((s["sphere_v_m_s"][:, 0], s["tail_v_m_s"][:, 0]))
        rms_ = [float(np.sqrt(np.mean((np.interp(full.t_us, h.t_us, vh[:, i]) - vf[:, i]) ** 2)) / v0) for i in range(2)]
        tc, f = pulse(h, s["tail_impulse_kN_us"][:, 0])
        p = s["sphere_momentum_mg_mm_us"][:, 0] + s["tail_v_m_s"][:, 0] / 1000.0 * coupling.chain().masses_mg[1]
        rows.append({"grain": name, "rms_sphere1_v0": rms_[0], "rms_grain2_v0": rms_[1], "t_c_rel": tc / tc_f - 1.0,
                     "F_max_rel": f / f_f - 1.0, "energy_error": h.energy_error,
                     "momentum_error": float(np.max(np.abs(p - p[0])) / p[0]), "fem_energy_error": full.energy_error})
        print(json.dumps(rows[-1]), flush=True)
    write_csv(out / "pair.csv", rows)
    return rows


PARTS = {
    "elastic": (N5 + ["impact.velocity_m_s=10"], (1, 2, 3), 10.0),
    "plastic": (N5 + ["impact.velocity_m_s=30", "effects.plasticity=johnson-cook"], (2,), 30.0),
}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m comparisons.hybrid_study", description=__doc__.split("\n\n")[0])
    parser.add_argument("part", choices=tuple(PARTS) + ("study", "pair"))
    parser.add_argument("--out", type=Path, default=OUT)
    parser.add_argument("--k", type=int, nargs="*", help="FEM spheres of the hybrids (default: the part's)")
    parser.add_argument("--law", default="hertz", help="contact.law of the hybrids' grains (default hertz)")
    parser.add_argument("--speeds", type=float, nargs="*", help="study: impact speeds, m/s (default 10 100 250 500)")
    parser.add_argument("--runs", nargs="*", metavar="V=DIR", help="study: a finished hybrid run folder of the "
                        "study's scene at speed V (taperchain run --out), read instead of run")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    if args.part == "pair":
        pair(args.out)
        return 0
    if args.part == "study":
        runs = {float(a.split("=")[0]): Path(a.split("=", 1)[1]) for a in (args.runs or [])}
        study(args.out, speeds=tuple(args.speeds) if args.speeds else STUDY_SPEEDS, runs=runs, law=args.law)
        plot_study(args.out)
        return 0
    settings, ks, v0 = PARTS[args.part]
    ks = tuple(args.k) if args.k else ks
    rows = compare(args.out, args.part, settings, ks, v0, args.law)
    write_csv(args.out / f"{args.part}{_suffix(args.law)}.csv", rows)
    plot(args.out, args.part, ks, v0, args.law)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
