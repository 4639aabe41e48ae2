"""Writing a chain mesh: gmsh .msh 4.1, dolfinx-friendly XDMF, and a JSON description.

Files (all in one directory)::

    mesh.msh       gmsh 4.1 ASCII, physical groups of cells and facets only
    mesh.xdmf/.h5  cells (triangles / tetrahedra) with cell data "cell_tags"
    facets.xdmf/.h5  facets (lines / triangles) with cell data "facet_tags"
    mesh.json      group names → (dim, tag), contacts, walls, radii, statistics

Both XDMF files share the node array (2-D: x = r, y = z, no third
coordinate), the layout ``dolfinx.io.XDMFFile.read_mesh`` / ``read_meshtags``
expects (read facets.xdmf's tags after ``create_connectivity(tdim − 1, tdim)``).
With dolfinx ≥ 0.9 the live gmsh model converts directly:
:func:`to_dolfinx` (awaiting Debian 13; dolfinx is not installable here).
"""
from __future__ import annotations

import json
from pathlib import Path

from taperchain.errors import UnavailableError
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


def describe(chain_mesh, plan, chain, stats, scene) -> dict:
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
        "scene": scene.source,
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


def to_dolfinx(model, comm=None, *, gdim: int):
    """(mesh, cell_tags, facet_tags) from the live gmsh model via dolfinx ≥ 0.9 ``gmshio``.

    Written for dolfinx 0.9 (``dolfinx.io.gmshio.model_to_mesh``); Debian 12 ships
    only dolfinx 0.5, so this path awaits Debian 13 and is not exercised by the tests
    (they read the exported .msh / XDMF back with meshio instead).
    """
    try:
        from dolfinx.io import gmshio
        from mpi4py import MPI
    except ImportError as exc:
        raise UnavailableError(f"dolfinx ≥ 0.9 is needed to convert the mesh ({exc})") from None
    result = gmshio.model_to_mesh(model, comm or MPI.COMM_WORLD, 0, gdim=gdim)
    if hasattr(result, "mesh"):  # dolfinx ≥ 0.10 returns a MeshData
        return result.mesh, result.cell_tags, result.facet_tags
    return result[0], result[1], result[2]
