"""Per-node arrays of the P1 displacement space: ownership, stable ids, bodies, facets.

DOLFINx numbers the local nodes of the vector space ``V`` (block size bs =
dim, dof = bs·node + component) owned first, then ghosts. Global numbers
depend on the partition, so nodes are identified across ranks — and between
a serial and a parallel run — by their gmsh input index (``node_id``), which
does not. Everything that must be equal in serial and in parallel (contact,
tag-node sets) is ordered by ``node_id``.

Bodies: sphere i has body code i (0 = head), the head wall block N, the tail
wall block N + 1.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from meshes import tags


@dataclass(frozen=True)
class NodeLayout:
    """Node arrays of the P1 vector space on one rank.

    V : the dolfinx function space ("Lagrange", 1, (dim,)).
    bs : components per node (= dim).
    n_owned, n_local : owned nodes, owned + ghost nodes.
    coords : (n_local, bs) reference coordinates, mm.
    node_id : (n_local,) int64 gmsh input index (partition independent).
    body : (n_local,) int32 body code (sphere i → i, head wall N, tail wall N + 1).
    cell_nodes : (n_cells, bs + 1) int32 local nodes of every local cell.
    spheres : number of spheres N.
    geometry_to_node : (n_geometry_nodes,) local node of each mesh geometry node.
    """

    V: object
    bs: int
    n_owned: int
    n_local: int
    coords: np.ndarray
    node_id: np.ndarray
    body: np.ndarray
    cell_nodes: np.ndarray
    spheres: int
    geometry_to_node: np.ndarray

    def facet_nodes(self, fem_mesh, tag: int) -> np.ndarray:
        """(n_facets, bs) local nodes of the local facets tagged ``tag``."""
        from dolfinx.mesh import entities_to_geometry

        facets = fem_mesh.facets(tag)
        if len(facets) == 0:
            return np.zeros((0, self.bs), dtype=np.int32)
        geometry_nodes = entities_to_geometry(fem_mesh.mesh, self.bs - 1, facets)
        return self.geometry_to_node[geometry_nodes]

    def tag_node_ids(self, fem_mesh, tag: int) -> np.ndarray:
        """Sorted node ids of every node on facets tagged ``tag``, over all ranks."""
        local = np.unique(self.node_id[self.facet_nodes(fem_mesh, tag)])
        return np.unique(np.concatenate(fem_mesh.mesh.comm.allgather(local)))

    def local_nodes_of_ids(self, ids: np.ndarray) -> np.ndarray:
        """Local nodes (owned and ghost) whose node_id is in ``ids``."""
        return np.flatnonzero(np.isin(self.node_id, ids)).astype(np.int32)


def node_layout(fem_mesh, spheres: int) -> NodeLayout:
    """Build the :class:`NodeLayout` of ``fem_mesh`` (P1, bs = dim)."""
    from dolfinx import fem

    mesh = fem_mesh.mesh
    dim = fem_mesh.dim
    V = fem.functionspace(mesh, ("Lagrange", 1, (dim,)))
    index_map = V.dofmap.index_map
    n_owned, n_local = index_map.size_local, index_map.size_local + index_map.num_ghosts
    cell_nodes = np.asarray(V.dofmap.list, dtype=np.int32)
    geometry_cells = np.asarray(mesh.geometry.dofmaps[0])
    if cell_nodes.shape != geometry_cells.shape:
        raise RuntimeError("P1 space and mesh geometry differ in layout (expected straight-sided P1 cells)")
    geometry_to_node = np.full(mesh.geometry.x.shape[0], -1, dtype=np.int32)
    geometry_to_node[geometry_cells.ravel()] = cell_nodes.ravel()
    node_id = np.empty(n_local, dtype=np.int64)
    node_id[cell_nodes.ravel()] = np.asarray(mesh.geometry.input_global_indices)[geometry_cells.ravel()]
    coords = np.empty((n_local, dim))
    coords[cell_nodes.ravel()] = mesh.geometry.x[geometry_cells.ravel(), :dim]
    body = np.full(n_local, -1, dtype=np.int32)
    for code, tag in [(i, tags.sphere_cell(i)) for i in range(spheres)] + [(spheres, tags.HEAD_WALL),
                                                                           (spheres + 1, tags.TAIL_WALL)]:
        cells = fem_mesh.cells(tag)
        body[cell_nodes[cells].ravel()] = code
    if np.any(body < 0):
        raise RuntimeError("a node belongs to no tagged body")
    return NodeLayout(V, dim, n_owned, n_local, coords, node_id, body, cell_nodes, spheres, geometry_to_node)
