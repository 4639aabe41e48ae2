"""Mesh a scene inside a gmsh session and keep what the tests look at."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from meshes.build import generate
from meshes.session import gmsh_session
from meshes.sizing import MeshRequest, plan_mesh
from meshes.stats import _group_elements, measure
from taperchain.model.scene import load_scene

COARSE_2D = ("mesh.h_contact_mm=0.1", "mesh.h_bulk_mm=0.8")
COARSE_3D = ("mesh.dim=3", "mesh.h_contact_mm=0.3", "mesh.h_bulk_mm=1.0")


def mesh(*overrides, keep_elements: bool = False):
    """Scene, chain, plan, ChainMesh, MeshStats and (optionally) node coordinates and group elements."""
    scene = load_scene(overrides=list(overrides))
    request = MeshRequest.of(scene)
    chain = request.chain
    plan = plan_mesh(request)
    with gmsh_session() as gmsh:
        chain_mesh, seconds = generate(gmsh, chain, plan)
        stats = measure(gmsh.model, chain_mesh, plan, chain)
        result = SimpleNamespace(scene=scene, chain=chain, plan=plan, chain_mesh=chain_mesh, stats=stats)
        if keep_elements:
            tags, coords, _ = gmsh.model.mesh.getNodes()
            xyz = np.zeros((int(tags.max()) + 1, 3))
            xyz[tags] = coords.reshape(-1, 3)
            result.xyz = xyz
            result.elements = {name: _group_elements(gmsh.model, d, t) for name, (d, t) in chain_mesh.groups.items()}
            result.node_count = len(tags)
    return result


def requested_pole_sizes(plan) -> np.ndarray:
    """(2N,) h asked for at each grain's head and tail pole, in the order of MeshStats.pole_h_mm."""
    return np.repeat([c.h_mm for c in plan.contacts], 2)[1:-1]
