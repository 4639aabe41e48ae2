"""``taperchain mesh``: the gmsh model of a scene's chain, its statistics, files and preview.

    taperchain mesh [SCENE] [--set mesh.dim=2|3] [--out DIR] [--study] [--json]

Without ``--out`` the mesh is built and its statistics printed; with it the
files of :mod:`meshes.export` and ``preview.png`` are written to DIR, all or
nothing (:func:`taperchain.output.staged_directory`). ``--study`` meshes the
scene at several h_contact and h_bulk and writes ``study.csv`` + ``study.png``
(:mod:`meshes.study`). Everything is validated before gmsh starts.
"""
from __future__ import annotations

import json
import logging
from pathlib import Path

log = logging.getLogger(__name__)


def add_arguments(parser) -> None:
    from taperchain.cli import add_scene_arguments

    add_scene_arguments(parser)
    parser.add_argument("--out", metavar="DIR", help="write mesh.msh, mesh.xdmf, facets.xdmf, mesh.json, preview.png to DIR")
    parser.add_argument("--study", action="store_true", help="accuracy versus cost over h_contact and h_bulk (needs --out)")
    parser.add_argument("--no-preview", action="store_true", help="skip the PNG preview")
    parser.add_argument("--json", action="store_true", help="print the summary as one JSON object")


def main(args) -> int:
    from taperchain.errors import SceneError
    from taperchain.scene import chain_of, load_scene

    from .sizing import plan_mesh

    scene = load_scene(args.scene, args.overrides)
    chain = chain_of(scene)
    plan = plan_mesh(scene, chain)
    if args.study:
        if args.out is None:
            raise SceneError("--study", "needs --out DIR for study.csv and study.png")
        from .study import run_study

        rows = run_study(scene, chain, plan, Path(args.out))
        print(json.dumps(rows) if args.json else f"study: {len(rows)} meshes, written to {args.out}/study.csv and study.png")
        return 0
    summary = build(scene, chain, plan, out=None if args.out is None else Path(args.out), preview=not args.no_preview)
    print(json.dumps(summary) if args.json else _human(summary))
    return 0


def build(scene, chain, plan, *, out: Path | None, preview: bool = True) -> dict:
    """Mesh the plan; with ``out`` write the files. Returns the summary (stats + times)."""
    from .build import generate
    from .session import gmsh_session
    from .stats import measure

    with gmsh_session() as gmsh:
        chain_mesh, seconds = generate(gmsh, chain, plan)
        stats = measure(gmsh.model, chain_mesh, plan, chain)
        summary = {"model": chain_mesh.symmetry, "grains": chain.grains, "estimated_cells": plan.estimated_cells,
                   **stats.to_dict(), "mesh_s": seconds}
        if out is not None:
            _write(gmsh, out, scene, chain, plan, chain_mesh, stats, preview, summary)
    summary.pop("group_counts")
    return summary


def _write(gmsh, out, scene, chain, plan, chain_mesh, stats, preview, summary) -> None:
    from taperchain.output import staged_directory

    from . import export

    with staged_directory(out) as stage:
        export.write_msh(gmsh, stage / "mesh.msh")
        export.write_xdmf(stage / "mesh.msh", stage, chain_mesh.dim)
        export.write_description(stage / "mesh.json", export.describe(chain_mesh, plan, chain, stats, scene))
        if preview:
            from .preview import render

            focus = plan.contacts[1] if chain.grains > 1 else plan.contacts[0]
            render(stage / "preview.png", stage / "mesh.msh", dim=chain_mesh.dim,
                   focus_z_mm=focus.z_mm, patch_mm=focus.patch_mm, contact_radius_mm=focus.radius_mm)
        summary["files"] = sorted(p.name for p in stage.iterdir())


def _human(s: dict) -> str:
    err = max(abs(e) for e in s["volume_error"])
    lines = [f"{s['model']} mesh of {s['grains']} grains: {s['cells']} cells, {s['nodes']} nodes, "
             f"{s['facets']} tagged facets (estimated {s['estimated_cells']} cells)",
             f"  h_min = {s['h_min_mm']:.4g} mm, h_max = {s['h_max_mm']:.4g} mm, worst quality: "
             f"SICN {s['worst_sicn']:.3f}, gamma {s['worst_gamma']:.3f}",
             f"  sphere volume error ≤ {err:.2e}; elements across the contact radius ≥ {min(s['pole_across']):.1f}",
             f"  meshing took {s['mesh_s']:.2f} s"]
    if "files" in s:
        lines.append(f"  wrote {', '.join(s['files'])}")
    return "\n".join(lines)
