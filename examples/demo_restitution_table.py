# # A velocity-dependent restitution: the fit of ω(v), and what it does to a chain
#
# This demo shows how the discrete solver takes a measured coefficient of
# restitution e(v) — the FEM's elastic–plastic impacts (issue 12), or any table
# — through the Walton–Braun relation of the seed's unloading law (§1.3.3):
#
# $$F_\text{unloading} = (1-\omega)\,F_\text{loading}\quad\Rightarrow\quad e = \sqrt{1-\omega},\qquad
#   \omega(v) = 1 - e(v)^2 .$$
#
# ω is interpolated linearly in ln v between the table's points and held at its
# end values beyond them; a contact takes ω(v_c) when it starts unloading, v_c
# its largest approach speed since it closed (docs/discrete_features.md).
#
# Until the FEM's tables exist (taperchain/model/calibration/), the demo uses
# the **test stand-ins** of tests/data/calibration: Thornton's (1997)
# elastic–perfectly-plastic e(v) for Ti6Al4V — *not FEM data*, and labelled so
# on the figure.
#
# ## Implementation
#
# `fit` tabulates ω(v) and e(v) on a fine grid through the table points;
# `measured` collides two free grains (and a grain on a rigid wall) at each
# speed with `contact.restitution = "fem-calibrated"` and reads e off their
# velocities; `chain` runs the N = 5, q = 0.07 chain of issue 12 over impact
# speeds through the sweep path (`solve_many`), calibrated against elastic.

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import taperchain.model.restitution as R
from discrete import solver
from discrete.problem import problem_of
from taperchain.model.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]
STAND_INS = ROOT / "tests" / "data" / "calibration"
CHAIN = ["chain.grains=5", "chain.taper=0.07", "chain.material=Ti6Al4V"]
CALIBRATED = ['contact.restitution="fem-calibrated"']


def use_tables(directory: Path) -> dict:
    """Read "fem-calibrated" tables from ``directory`` (problems translated before are forgotten)."""
    R.CALIBRATION_DIR = Path(directory)
    problem_of.cache_clear()
    return R.calibrated("Ti6Al4V", "johnson-cook")


def fit(table: R.RestitutionTable, points: int = 400) -> dict:
    """ω(v) and e(v) of the interpolation on a log grid spanning the table (and a decade beyond each end)."""
    v = np.geomspace(table.speeds_m_s[0] / 10.0, table.speeds_m_s[-1] * 10.0, points)
    return {"v": v, "omega": table.omega_at(v), "e": table.e_at(v)}


def measured(speeds_m_s) -> dict:
    """e of a free pair and of a grain on a rigid wall, simulated with the calibrated law at each speed
    (each run's own restitution_e: the relative speed after over before, taperchain/model/impact.py)."""
    pair, wall = [], []
    for v0 in speeds_m_s:
        common = [*CALIBRATED, f"impact.velocity_m_s={v0}", "run.duration_us=200"]
        pair.append(solver.solve(load_scene(None, ["chain.grains=2", "chain.taper=0", "walls.head=none",
                                                   "walls.tail=none", *common])).observables.restitution_e)
        wall.append(solver.solve(load_scene(None, ["chain.grains=1", "walls.head=none", "walls.tail=rigid",
                                                   *common])).observables.restitution_e)
    return {"v": np.asarray(speeds_m_s, dtype=float), "pair": np.array(pair), "wall": np.array(wall)}


def chain(speeds_m_s) -> dict:
    """E_K and F_out of the N = 5, q = 0.07 Ti6Al4V chain against impact speed: calibrated and elastic."""
    out = {"v": np.asarray(speeds_m_s, dtype=float)}
    for name, law in (("calibrated", CALIBRATED), ("elastic", [])):
        runs = solver.solve_many([load_scene(None, [*CHAIN, *law, f"impact.velocity_m_s={v}"]) for v in speeds_m_s])
        out[name] = np.array([r.observables.E_K for r in runs])
        out[f"{name}_F"] = np.array([r.observables.F_out_kN for r in runs])
    return out


def visualize(tables: dict, sim: dict, run: dict, path: str, *, label: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, mid, right) = plt.subplots(1, 3, figsize=(15, 4.5))
    for pair, colour in (("sphere_sphere", "C0"), ("sphere_wall", "C1")):
        table = tables[pair]
        f = fit(table)
        left.semilogx(f["v"], f["omega"], color=colour, label=f"{pair}: ω(v), linear in ln v")
        left.semilogx(table.speeds_m_s, table.omega, "o", color=colour, label=f"{pair}: table points, ω = 1 − e²")
        mid.semilogx(f["v"], f["e"], color=colour, label=f"{pair}: √(1 − ω(v))")
        mid.semilogx(sim["v"], sim["pair" if pair == "sphere_sphere" else "wall"], "x", color=colour, ms=9,
                     label=f"{pair}: simulated collision")
    left.set(xlabel="relative impact speed v (m/s)", ylabel="Walton–Braun ω", title=f"fit of ω(v) — {label}")
    mid.set(xlabel="relative impact speed v (m/s)", ylabel="restitution e", title="e(v): table and discrete solver")
    right.semilogx(run["v"], run["calibrated"], "o-", label="calibrated ω(v)")
    right.semilogx(run["v"], run["elastic"], "s--", label="elastic (ω = 0)")
    right.set(xlabel="impact speed (m/s)", ylabel="E_K", title="N = 5, q = 0.07 Ti6Al4V chain")
    for ax in (left, mid, right):
        ax.legend(fontsize=7)
        ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--tables", default=None, help="directory of the calibration CSVs (default: the model's if "
                                                       "it has Ti6Al4V's, else the Thornton test stand-ins)")
    from taperchain.output import default_output

    parser.add_argument("--out", default=str(default_output("restitution_table.png")),
                        help="the figure (default: $TAPERCHAIN_RESULTS, else ~/taperchain-results)")
    args = parser.parse_args(argv)
    directory = Path(args.tables) if args.tables else R.CALIBRATION_DIR
    if not (directory / "ti6al4v_sphere_sphere_johnson-cook.csv").is_file():
        directory = STAND_INS
    tables = use_tables(directory)
    label = "Thornton stand-in, NOT FEM data" if directory == STAND_INS else f"FEM tables ({directory.name})"
    speeds = tables["sphere_sphere"].speeds_m_s
    between = np.sqrt(np.array(speeds[:-1]) * np.array(speeds[1:]))   # half-way in ln v
    sim = measured(sorted([*speeds, *between]))
    run = chain([1.0, 3.0, 10.0, 30.0, 100.0])
    print(f"tables: {directory}")
    for v, p, w in zip(sim["v"], sim["pair"], sim["wall"]):
        print(f"v = {v:8.4g} m/s  e_pair = {p:.6f} (table {float(tables['sphere_sphere'].e_at(v)):.6f})  "
              f"e_wall = {w:.6f} (table {float(tables['sphere_wall'].e_at(v)):.6f})")
    for v, c, e, fc, fe in zip(run["v"], run["calibrated"], run["elastic"], run["calibrated_F"], run["elastic_F"]):
        print(f"chain at {v:5.3g} m/s: E_K calibrated {c:.5f}, elastic {e:.5f}; F_out {fc:.4g} / {fe:.4g} kN")
    visualize(tables, sim, run, args.out, label=label)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
