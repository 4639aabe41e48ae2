"""From a validated plan to a generated gmsh mesh (and its files): geometry, size fields, meshing.

:func:`generate` works in the caller's gmsh session
(:func:`meshes.session.gmsh_session`); :func:`build` owns one and writes the
files. The caller validates first (:func:`meshes.sizing.plan_mesh`), so
nothing here sees bad input.
"""
from __future__ import annotations

import time
from pathlib import Path

from .geometry import ChainMesh, axisymmetric_chain, solid_chain
from .sizing import MeshPlan, apply_size_fields

#: gmsh surface algorithm: Frontal-Delaunay (6) for the flat 2-D model; MeshAdapt (1)
#: on the curved, pole-degenerate sphere patches of the 3-D model, where it keeps the
#: pole edges closest to the target size (Frontal-Delaunay: up to 1.5 ×).
SURFACE_ALGORITHM = {2: 6, 3: 1}


def generate(gmsh, chain, plan: MeshPlan) -> tuple[ChainMesh, float]:
    """Build ``chain``'s model in ``gmsh.model`` and mesh it; returns it and the meshing time, s."""
    model = gmsh.model
    builder = axisymmetric_chain if plan.dim == 2 else solid_chain
    chain_mesh = builder(model, chain, plan=plan)
    apply_size_fields(model, chain_mesh, plan)
    gmsh.option.setNumber("Mesh.Algorithm", SURFACE_ALGORITHM[plan.dim])
    start = time.perf_counter()
    model.mesh.generate(plan.dim)
    return chain_mesh, time.perf_counter() - start


def build(request, plan: MeshPlan, *, out: Path | None, preview: bool = True) -> dict:
    """Mesh the plan; with ``out`` write the files of :mod:`meshes.export` (all or nothing).

    Returns the summary (statistics and meshing time).
    """
    from .session import gmsh_session
    from .stats import measure

    chain = request.chain
    with gmsh_session() as gmsh:
        chain_mesh, seconds = generate(gmsh, chain, plan)
        stats = measure(gmsh.model, chain_mesh, plan, chain)
        summary = {"model": chain_mesh.symmetry, "grains": chain.grains, "estimated_cells": plan.estimated_cells,
                   **stats.to_dict(), "mesh_s": seconds}
        if out is not None:
            _write(gmsh, out, request, plan, chain_mesh, stats, preview, summary)
    summary.pop("group_counts")
    return summary


def _write(gmsh, out, request, plan, chain_mesh, stats, preview, summary) -> None:
    from taperchain.output import staged_directory

    from . import export

    chain = request.chain
    with staged_directory(out) as stage:
        export.write_msh(gmsh, stage / "mesh.msh")
        export.write_xdmf(stage / "mesh.msh", stage, chain_mesh.dim)
        export.write_description(stage / "mesh.json", export.describe(chain_mesh, plan, chain, stats, request.source))
        if preview:
            from .preview import render

            focus = plan.contacts[1] if chain.grains > 1 else plan.contacts[0]
            render(stage / "preview.png", stage / "mesh.msh", dim=chain_mesh.dim,
                   focus_z_mm=focus.z_mm, patch_mm=focus.patch_mm, contact_radius_mm=focus.radius_mm)
        summary["files"] = sorted(p.name for p in stage.iterdir())
