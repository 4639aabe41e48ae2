"""Writing a chain mesh: gmsh .msh 4.1, dolfinx-friendly XDMF, and a JSON description.

Files (all in one directory)::

    mesh.msh       gmsh 4.1 ASCII, physical groups of cells and facets only
    mesh.xdmf/.h5  cells (triangles / tetrahedra) with cell data "cell_tags"
    facets.xdmf/.h5  facets (lines / triangles) with cell data "facet_tags"
    mesh.json      group names → (dim, tag), contacts, walls, radii, statistics

Both XDMF files share the node array (2-D: x = r, y = z, no third
coordinate), the layout ``dolfinx.io.XDMFFile.read_mesh`` / ``read_meshtags``
expects (read facets.xdmf's tags after ``create_connectivity(tdim − 1, tdim)``).
The FEM converts the live gmsh model itself (fem/, DOLFINx 0.11
``dolfinx.io.gmsh.model_to_mesh``); these files are for other tools.
"""
from __future__ import annotations

import json
from pathlib import Path

from taperchain.output import atomic_write_text

CELL_TYPES = {2: ("triangle", "line"), 3: ("tetra", "triangle")}


def write_msh(gmsh, path: str | Path) -> None:
    """The current model's mesh as gmsh .msh 4.1 (options from :mod:`meshes.session`)."""
    gmsh.write(str(path))


def write_xdmf(msh_path: str | Path, directory: str | Path, dim: int) -> dict:
    """mesh.xdmf and facets.xdmf from a .msh file; returns {"cells": n, "facets": n}."""
    import meshio

    directory = Path(directory)
    mesh = meshio.read(msh_path, file_format="gmsh")
    points = mesh.points[:, :dim]
    counts = {}
    for kind, cell_type, name, filename in (("cells", CELL_TYPES[dim][0], "cell_tags", "mesh.xdmf"),
                                            ("facets", CELL_TYPES[dim][1], "facet_tags", "facets.xdmf")):
        cells = mesh.get_cells_type(cell_type)
        data = mesh.get_cell_data("gmsh:physical", cell_type)
        meshio.write(directory / filename, meshio.Mesh(points, [(cell_type, cells)], cell_data={name: [data]}))
        counts[kind] = len(cells)
    return counts


def describe(chain_mesh, plan, chain, stats, source: str) -> dict:
    """The JSON description fem/ reads next to the mesh (lengths mm, masses mg)."""
    walls = {}
    for end, contact in (("head", plan.contacts[0]), ("tail", plan.contacts[-1])):
        walls[end] = {"kind": contact.kind, "plane_z_mm": contact.z_mm,
                      "block_size_mm": plan.wall_size_mm[0 if end == "head" else 1]}
    return {
        "gdim": chain_mesh.dim,
        "model": chain_mesh.symmetry,
        "coordinates": "x = r, y = z (axisymmetric)" if chain_mesh.dim == 2 else "x, y, z; chain axis z",
        "model_fraction": plan.model_fraction,
        "scene": source,
        "radii_mm": chain.radii_mm.tolist(),
        "centres_mm": chain.centres_mm.tolist(),
        "material": {"name": chain.material.name, "density_mg_mm3": chain.material.density_mg_mm3,
                     "youngs_GPa": chain.material.youngs_GPa, "poisson": chain.material.poisson},
        "walls": walls,
        "contacts": [{"left": c.left, "right": c.right, "kind": c.kind, "z_mm": c.z_mm,
                      "hertz_radius_mm": c.radius_mm, "h_mm": c.h_mm, "patch_radius_mm": c.patch_mm,
                      "refined": c.refined} for c in plan.contacts],
        "h_bulk_mm": plan.h_bulk_mm.tolist(),
        "groups": {name: {"dim": d, "tag": t} for name, (d, t) in chain_mesh.groups.items()},
        "stats": stats.to_dict(),
    }


def write_description(path: str | Path, description: dict) -> None:
    atomic_write_text(path, json.dumps(description, indent=1) + "\n")
