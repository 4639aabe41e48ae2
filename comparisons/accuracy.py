"""``taperchain accuracy``: error against cost for every solver knob.

    taperchain accuracy [--part discrete|meshes] [--quick] [--out DIR]

Question: how accurate are E_K, F_out and the energy balance for a given time
step or tolerance, and which integrator reaches a given accuracy cheapest?
The discrete part (discrete/accuracy.py) runs velocity Verlet, yoshida4,
DOP853 and RK45 over ladders of their knobs on four representative scenes,
against a cross-checked tight reference, and checks the automatic time step.
Parts are listed in :data:`PARTS`; the FEM and mesh parts are added there.

Writes (through a staged directory: all files or none) ``accuracy_discrete.csv``,
``orders_discrete.csv``, ``verdict_discrete.csv``, ``auto_timestep.csv``,
``accuracy_discrete.png`` and ``accuracy_discrete.txt`` (the printed report).
"""
from __future__ import annotations

import csv
import logging
import math
from pathlib import Path

from taperchain.output import atomic_write_text, staged_directory

log = logging.getLogger(__name__)

DEFAULT_OUT = "results/accuracy"


def _write_rows(path: Path, rows: list[dict], columns: list[str]) -> None:
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(columns)
        for row in rows:
            writer.writerow(["" if row.get(c) is None else row.get(c) for c in columns])


def _fmt(x, spec=".2e") -> str:
    return "—" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def discrete_part(stage: Path, *, quick: bool) -> str:
    """Run the discrete accuracy study into ``stage``; returns the report text."""
    from discrete import accuracy as A

    rows, agreements = [], {}
    for case in A.SCENES:
        log.info("accuracy: scene %s", case.name)
        scene_rows, agreements[case.name] = A.measure_scene(case, quick=quick)
        rows += scene_rows
    orders = A.convergence_orders(rows, agreements)
    verdicts = A.verdict(rows, agreements) + A.verdict(rows, agreements, metric="worst")
    autos = [A.auto_timestep_check(c) for c in A.AUTO_TIMESTEP_SCENES] if not quick else []

    columns = ["scene", "method", "knob", "dt_us", "nfev", "E_K", "F_out_kN", "energy_error",
               "E_K_error", "F_out_rel_error", "energy_error_abs", "kernel_s", "wall_s"]
    _write_rows(stage / "accuracy_discrete.csv", rows, columns)
    order_cols = sorted({k for o in orders for k in o} - {"scene", "method"})
    _write_rows(stage / "orders_discrete.csv", orders, ["scene", "method"] + order_cols)
    _write_rows(stage / "verdict_discrete.csv", verdicts, ["scene", "metric", "level", "resolved", "method", "knob", "wall_s"])
    if autos:
        _write_rows(stage / "auto_timestep.csv", autos, list(autos[0]))
    A.plot_error_vs_wall(rows, stage / "accuracy_discrete.png")

    lines = ["# Discrete solvers: accuracy against cost" + (" (quick)" if quick else ""), "",
             "## References (their disagreement is the error floor)"]
    for name, agr in agreements.items():
        lines.append(f"- {name}: {agr['label']}: |ΔE_K| {_fmt(agr['E_K_error'])}, "
                     f"|ΔF_out|/F_out {_fmt(agr['F_out_rel_error'])}; E_K_ref = {agr['E_K_ref']:.12f}")
    lines += ["", "## Observed orders (slope of log error vs log dt; work exponent = −slope vs force evaluations)"]
    for o in orders:
        if o["method"] in A.FIXED_STEP:
            lines.append(f"- {o['scene']:10s} {o['method']:8s}: E_K order {_fmt(o['E_K_error_dt_order'], '.2f')}, "
                         f"F_out {_fmt(o['F_out_rel_error_dt_order'], '.2f')}, energy {_fmt(o.get('energy_dt_order'), '.2f')}")
        else:
            lines.append(f"- {o['scene']:10s} {o['method']:8s}: E_K error ∝ rtol^{_fmt(o['E_K_error_rtol_slope'], '.2f')}, "
                         f"work exponent {_fmt(o['E_K_error_work_exponent'], '.1f')}")
    for metric, title in (("E_K_error", "|ΔE_K|"), ("worst", "max(|ΔE_K|, |ΔF_out|/F_out)")):
        lines += ["", f"## Verdict: cheapest whole call reaching {title} ≤ level"]
        for scene in agreements:
            cells = []
            for v in verdicts:
                if v["scene"] == scene and v["metric"] == metric:
                    if not v["resolved"]:
                        cells.append(f"{v['level']:.0e}: below reference floor")
                    elif v["method"] is None:
                        cells.append(f"{v['level']:.0e}: none")
                    else:
                        cells.append(f"{v['level']:.0e}: {v['method']} {v['knob']:.3g} ({v['wall_s'] * 1e3:.2f} ms)")
            lines.append(f"- {scene}: " + "; ".join(cells))
    if autos:
        lines += ["", f"## Automatic time step against dt = {A.FINE_TIMESTEP_US:g} µs (|ΔE_K| ≤ {A.AUTO_TIMESTEP_TOLERANCE:g}?)"]
        for a in autos:
            verdict = "ok" if a["difference"] <= A.AUTO_TIMESTEP_TOLERANCE else \
                f"FAILS: needs fraction ≤ {a['fraction_needed']:.3g} (1/{1 / a['fraction_needed']:.0f})"
            lines.append(f"- {a['scene']}: dt {a['dt_us']:.4g} µs, |ΔE_K| = {a['difference']:.2e}: {verdict}")
    text = "\n".join(lines) + "\n"
    atomic_write_text(stage / "accuracy_discrete.txt", text)
    return text


def meshes_part(stage: Path, *, quick: bool) -> str:
    """Mesh accuracy against meshing cost (meshes/study.py) on the default scene, 2-D.

    The mesh knobs are h_contact and h_bulk: sphere volume error, elements
    across the expected Hertz contact radius and meshing time for each.
    ``quick`` uses a 3-grain chain.
    """
    from meshes.sizing import MeshRequest, plan_mesh
    from meshes.study import run_study
    from taperchain.model.scene import load_scene

    scene = load_scene(overrides=["chain.grains=3"] if quick else [])
    request = MeshRequest.of(scene)
    rows = run_study(request.chain, plan_mesh(request), stage / "meshes", max_elements=scene.mesh.max_elements)
    lines = ["# Meshes: accuracy against cost" + (" (quick)" if quick else ""), "",
             "| h_contact × | h_bulk × | cells | volume error | elements across a | meshing s |", "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['contact_scale']:g} | {r['bulk_scale']:g} | {r['cells']} | {r['volume_error_max']:.2e} | "
                     f"{r['across_min']:.1f} | {r['mesh_s']:.2f} |")
    text = "\n".join(lines) + "\n"
    atomic_write_text(stage / "accuracy_meshes.txt", text)
    return text


#: name → function(stage, quick=...) -> report text.
PARTS = {"discrete": discrete_part, "meshes": meshes_part}


def add_arguments(parser) -> None:
    parser.add_argument("--part", choices=sorted(PARTS), action="append", default=None,
                        help="which part to run (repeatable; default: all available)")
    parser.add_argument("--quick", action="store_true", help="short ladders and a cheaper reference (a smoke run)")
    parser.add_argument("--out", metavar="DIR", default=DEFAULT_OUT, help=f"output folder (default {DEFAULT_OUT})")


def main(args) -> int:
    parts = args.part or list(PARTS)
    with staged_directory(args.out) as stage:
        for part in parts:
            print(PARTS[part](stage, quick=args.quick), end="")
    print(f"taperchain accuracy: wrote {args.out}")
    return 0
