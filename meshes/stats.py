"""Mesh statistics: counts, sizes, quality, sphere volumes and the size at each pole.

Volumes: in 3-D the tetrahedra's volumes summed per grain (divided by the
modelled fraction of a sphere); in 2-D Pappus' theorem, exact for straight-
sided triangles: V = 2π Σ_e A_e·r̄_e (r̄_e = centroid radius). Both are compared
with 4/3·π·R³. The size at a pole, h_pole, is the longest patch-facet edge
that ends at the pole node (the size the contact sees); ``across`` = a / h_pole
is the number of elements across the expected contact radius a.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class MeshStats:
    """Everything measured on a generated mesh (lengths in mm, volumes in mm³)."""

    dim: int
    nodes: int
    cells: int
    facets: int
    h_min_mm: float
    h_max_mm: float
    worst_sicn: float
    worst_gamma: float
    group_counts: dict
    volume_error: list
    pole_h_mm: list
    pole_across: list

    def to_dict(self) -> dict:
        return asdict(self)

    @property
    def max_volume_error(self) -> float:
        return float(np.max(np.abs(self.volume_error)))


class _Nodes:
    """Node coordinates of the whole model, indexed by gmsh node tag."""

    def __init__(self, model):
        tags, coords, _ = model.mesh.getNodes()
        self.count = len(tags)
        self.xyz = np.zeros((int(tags.max()) + 1, 3))
        self.xyz[tags] = coords.reshape(-1, 3)


def _group_elements(model, dim: int, tag: int) -> np.ndarray:
    """(n, k) node tags of the elements of a physical group (one element type per dimension)."""
    rows = []
    for entity in model.getEntitiesForPhysicalGroup(dim, tag):
        types, _, nodes = model.mesh.getElements(dim, entity)
        for t, n in zip(types, nodes):
            k = model.mesh.getElementProperties(t)[3]
            rows.append(np.asarray(n, dtype=np.int64).reshape(-1, k))
    return np.concatenate(rows) if rows else np.zeros((0, dim + 1), dtype=np.int64)


def _edge_lengths(xyz: np.ndarray, cells: np.ndarray) -> np.ndarray:
    k = cells.shape[1]
    pairs = [(i, j) for i in range(k) for j in range(i + 1, k)]
    return np.concatenate([np.linalg.norm(xyz[cells[:, i]] - xyz[cells[:, j]], axis=1) for i, j in pairs])


def body_volume_mm3(xyz: np.ndarray, cells: np.ndarray, dim: int) -> float:
    """Tetrahedra: Σ |det|/6; triangles in (r, z): Pappus 2π Σ A·r̄."""
    p = xyz[cells]
    if dim == 3:
        return float(np.abs(np.einsum("ij,ij->i", p[:, 1] - p[:, 0], np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 0]))).sum() / 6.0)
    e1, e2 = p[:, 1, :2] - p[:, 0, :2], p[:, 2, :2] - p[:, 0, :2]
    area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    return float(2.0 * math.pi * np.sum(area * p[:, :, 0].mean(axis=1)))


def _pole_size(model, nodes: _Nodes, point: int, facets: np.ndarray) -> float:
    """Longest edge of the patch facets that touch the pole node."""
    pole = model.mesh.getNodes(0, point)[0][0]
    touching = facets[np.any(facets == pole, axis=1)]
    ends = touching[touching != pole]
    return float(np.max(np.linalg.norm(nodes.xyz[ends] - nodes.xyz[pole], axis=1)))


def measure(model, chain_mesh, plan, chain) -> MeshStats:
    """Statistics of the generated mesh of ``chain_mesh`` (see the module docstring)."""
    from . import tags

    dim = chain_mesh.dim
    nodes = _Nodes(model)
    cells = {name: _group_elements(model, d, t) for name, (d, t) in chain_mesh.groups.items()}
    body = np.concatenate([c for name, c in cells.items() if chain_mesh.groups[name][0] == dim])
    _, element_tags, _ = model.mesh.getElements(dim)
    element_tags = np.concatenate(element_tags)
    sicn = model.mesh.getElementQualities(element_tags, "minSICN")
    gamma = model.mesh.getElementQualities(element_tags, "gamma")
    lengths = _edge_lengths(nodes.xyz, body)
    volume_error, pole_h, across = [], [], []
    for i, radius in enumerate(chain.radii_mm):
        v = body_volume_mm3(nodes.xyz, cells[f"sphere_{i}"], dim) / plan.model_fraction
        volume_error.append(v / (4.0 / 3.0 * math.pi * radius**3) - 1.0)
        for side, point, contact in ((tags.head_patch(i), chain_mesh.pole_points[i][0], plan.contacts[i]),
                                     (tags.tail_patch(i), chain_mesh.pole_points[i][1], plan.contacts[i + 1])):
            h = _pole_size(model, nodes, point, cells[tags.name_of("facet", side)])
            pole_h.append(h)
            across.append(contact.radius_mm / h)
    return MeshStats(
        dim=dim, nodes=nodes.count, cells=len(element_tags),
        facets=sum(len(c) for name, c in cells.items() if chain_mesh.groups[name][0] == dim - 1),
        h_min_mm=float(lengths.min()), h_max_mm=float(lengths.max()),
        worst_sicn=float(sicn.min()), worst_gamma=float(gamma.min()),
        group_counts={name: len(c) for name, c in cells.items()},
        volume_error=volume_error, pole_h_mm=pole_h, pole_across=across)
