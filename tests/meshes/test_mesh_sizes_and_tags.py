"""Element sizes at the poles, physical groups, separate bodies touching at their poles."""
import math

import numpy as np
import pytest
from mesh_helpers import COARSE_2D, COARSE_3D, mesh, requested_pole_sizes

from meshes import tags
from meshes.sizing import ELEMENTS_PER_CONTACT_RADIUS, hertz_contact_radius_mm


def test_hertz_contact_radius_matches_the_fem_notes_example():
    # Hertz (taperchain.model.hertz): a 5 mm Ti6Al4V pair at 10 m/s has δ_max ≈ 0.065 mm and a ≈ 0.4 mm.
    from taperchain.model.materials import MATERIALS

    ti = MATERIALS["Ti6Al4V"]
    m = 4 / 3 * math.pi * 125 * ti.density_mg_mm3
    a = hertz_contact_radius_mm(reduced_mass_mg=m / 2, reduced_radius_mm=2.5,
                                contact_modulus_GPa=ti.contact_modulus_GPa, speed_mm_us=0.01)
    assert a == pytest.approx(0.40, abs=0.01)


def test_auto_sizes_put_ten_elements_across_each_contact_radius():
    # Default scene (2-D, elastic walls, 10 m/s): every pole's longest patch edge
    # is at most the requested a/10, i.e. ≥ 10 elements across the contact radius.
    r = mesh()
    assert np.all(np.asarray(r.stats.pole_h_mm) <= requested_pole_sizes(r.plan) * (1 + 1e-9))
    assert min(r.stats.pole_across) >= ELEMENTS_PER_CONTACT_RADIUS
    assert r.stats.worst_sicn > 0.5  # 2-D Frontal-Delaunay triangles stay well shaped


@pytest.mark.parametrize("overrides", [COARSE_2D, COARSE_3D + ("mesh.symmetry=quarter",),
                                       COARSE_3D + ("mesh.symmetry=half",)])
def test_element_size_at_every_pole_is_at_most_the_requested(overrides):
    r = mesh("chain.grains=3", *overrides)
    assert np.all(np.asarray(r.stats.pole_h_mm) <= requested_pole_sizes(r.plan) * (1 + 1e-9))


def _expected_groups(chain, dim, symmetry):
    names = {f"sphere_{i}" for i in range(chain.grains)}
    names |= {f"sphere_{i}_{side}" for i in range(chain.grains) for side in ("head_patch", "tail_patch", "free_surface")}
    for end, kind in (("head", chain.head_wall), ("tail", chain.tail_wall)):
        if kind == "elastic":
            names |= {f"{end}_wall", f"{end}_wall_contact", f"{end}_wall_face", f"{end}_wall_far"}
    names |= {"axis"} if dim == 2 else {"half": {"symmetry_xz"}, "quarter": {"symmetry_xz", "symmetry_yz"}}.get(symmetry, set())
    return names


@pytest.mark.parametrize("overrides", [COARSE_2D, COARSE_3D, COARSE_3D + ("mesh.symmetry=quarter", "walls.tail=rigid")])
def test_every_sphere_patch_and_wall_is_tagged_with_the_documented_numbers(overrides):
    r = mesh("chain.grains=3", *overrides, keep_elements=True)
    groups = r.chain_mesh.groups
    assert set(groups) == _expected_groups(r.chain, r.chain_mesh.dim, r.chain_mesh.symmetry)
    assert all(len(r.elements[name]) > 0 for name in groups)
    dim = r.chain_mesh.dim
    for name, (d, tag) in groups.items():
        assert tags.name_of("cell" if d == dim else "facet", tag) == name
    # every node belongs to a cell: no stray geometry left in the model
    cells = np.concatenate([r.elements[n] for n, (d, _) in groups.items() if d == dim])
    assert len(np.unique(cells)) == r.node_count


def test_patches_lie_on_their_sphere_within_the_patch_radius():
    r = mesh("chain.grains=3", *COARSE_3D, "mesh.symmetry=quarter", keep_elements=True)
    for i, (zc, radius) in enumerate(zip(r.chain.centres_mm, r.chain.radii_mm)):
        for side, contact, sign in (("head_patch", r.plan.contacts[i], -1), ("tail_patch", r.plan.contacts[i + 1], 1)):
            p = r.xyz[np.unique(r.elements[f"sphere_{i}_{side}"])]
            centre = np.array([0.0, 0.0, zc])
            assert np.allclose(np.linalg.norm(p - centre, axis=1), radius, rtol=1e-9)  # on the sphere
            assert np.max(np.hypot(p[:, 0], p[:, 1])) <= contact.patch_mm * (1 + 1e-9)  # inside the patch
            assert np.all(sign * (p[:, 2] - zc) > 0)  # on the right hemisphere


def test_neighbours_touch_at_the_pole_and_share_no_node():
    r = mesh("chain.grains=4", *COARSE_2D, keep_elements=True)
    nodes = [set(np.unique(r.elements[f"sphere_{i}"]).tolist()) for i in range(4)]
    for i in range(3):
        assert not nodes[i] & nodes[i + 1]
        a, b = r.xyz[sorted(nodes[i])], r.xyz[sorted(nodes[i + 1])]
        z_pole = r.chain.centres_mm[i] + r.chain.radii_mm[i]
        assert a[:, 1].max() == pytest.approx(z_pole, abs=1e-12)  # no overlap: grain i ends at the pole
        assert b[:, 1].min() == pytest.approx(z_pole, abs=1e-12)  # and grain i+1 starts there
        gap = np.min(np.hypot(*(a[a[:, 1] > z_pole - 0.5][:, None, :2] - b[b[:, 1] < z_pole + 0.5][None, :, :2]).T))
        assert gap == pytest.approx(0.0, abs=1e-12)  # the two pole nodes coincide


@pytest.mark.parametrize("overrides", [(), ("mesh.dim=3", "mesh.symmetry=quarter", "mesh.h_contact_mm=0.1")])
def test_decorated_chain_with_tiny_interstitials_meshes(overrides):
    # f = 0.1: interstitials of 0.42 mm between 5, 4.6, 4.23 mm grains (auto bulk sizes).
    r = mesh("chain.kind=decorated", "chain.grains=5", "chain.interstitial=0.1", *overrides)
    assert r.stats.cells > 0
    assert np.all(np.asarray(r.stats.pole_h_mm) <= requested_pole_sizes(r.plan) * (1 + 1e-9))
    assert r.stats.max_volume_error < 0.02  # auto bulk: ~1e-3 (2-D, R/16), ~1e-2 (3-D, R/6)


@pytest.mark.parametrize("cap", [0.9, 0.98])
def test_a_patch_is_capped_at_mesh_patch_max_fraction_of_its_smaller_radius(cap):
    # 500 m/s copper: patch_factor · a is beyond the cap at every pair, so each patch is the cap × the smaller radius
    from meshes.sizing import MeshRequest, plan_mesh
    from taperchain.model.scene import chain_of, load_scene

    scene = load_scene(overrides=["chain.material=Cu", "impact.velocity_m_s=500", "chain.grains=3",
                                  f"mesh.patch_max_fraction={cap}"])
    plan = plan_mesh(MeshRequest.of(scene))
    radii = chain_of(scene).radii_mm
    pairs = [c for c in plan.contacts if c.kind == "pair"]
    assert pairs
    for c in pairs:
        smaller = min(radii[c.left], radii[c.right])
        assert 3.0 * c.radius_mm > cap * smaller  # the factor alone would reach further
        assert c.patch_mm == pytest.approx(cap * smaller, rel=1e-12)
