"""Sphere volumes of the meshes: P1 geometry converges as h², and a fine mesh is within 1e-3."""
import math

import numpy as np
from mesh_helpers import mesh


def _errors(levels, *base):
    return np.array([mesh(*base, f"mesh.h_bulk_mm={h}").stats.max_volume_error for h in levels])


def test_axisymmetric_pappus_volume_converges_to_four_thirds_pi_r_cubed():
    # Pappus volume 2π Σ A r̄ of the triangles (exact for the polygon) against
    # 4/3·π·R³ for the 5, 4.6, 4.232 mm grains: an inscribed polygon loses
    # ~(h/R)²/6 of the volume, so the error falls as h² (slope 2 ± 0.3).
    # Grading 0.3 lets the size reach h_bulk within ~2 mm of the poles, so the bulk size sets the
    # surface; at the FEM's default 0.1 the graded contact regions hold much of it (slope 1.3).
    levels = [0.8, 0.4, 0.2]
    errors = _errors(levels, "chain.grains=3", "mesh.h_contact_mm=0.1", "mesh.grading=0.3")
    slope = np.polyfit(np.log(levels), np.log(errors), 1)[0]
    assert abs(slope - 2.0) < 0.3
    assert errors[-1] < 1e-3  # fine mesh (h = R/25 .. R/21): the 1e-3


def test_solid_volume_converges_and_a_fine_quarter_sphere_is_within_1e3():
    # Tetrahedra of a quarter model (×4) against 4/3·π·R³, R = 2 mm, no walls:
    # slope 2 ± 0.4 over three coarse meshes, then one fine mesh (h = R/20).
    base = ("chain.kind=custom", "chain.radii_mm=[2.0]", "walls.head=none", "walls.tail=none",
            "mesh.dim=3", "mesh.symmetry=quarter", "mesh.h_contact_mm=0.1")
    levels = [0.5, 0.35, 0.25]
    errors = _errors(levels, *base)
    slope = np.polyfit(np.log(levels), np.log(errors), 1)[0]
    assert abs(slope - 2.0) < 0.4
    fine = mesh(*base, "mesh.h_bulk_mm=0.1").stats
    assert fine.max_volume_error < 1e-3
    assert fine.max_volume_error < errors[-1]


def test_mesh_volume_never_exceeds_the_sphere():
    # Vertices lie on the sphere, so the polygon/polyhedron is inscribed: V_mesh < V.
    r = mesh("chain.grains=4", "mesh.h_contact_mm=0.1", "mesh.h_bulk_mm=0.8")
    assert max(r.stats.volume_error) < 0.0
    assert math.isfinite(sum(r.stats.volume_error))
