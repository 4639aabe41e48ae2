"""From a validated plan to a generated gmsh mesh: geometry, size fields, meshing.

The caller owns the gmsh session (:func:`meshes.session.gmsh_session`) and
validates first (:func:`meshes.sizing.plan_mesh`), so nothing here sees bad input.
"""
from __future__ import annotations

import time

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
