"""The node-to-facet gap beyond the free end of a master patch: the facet's plane, extended, not the distance
to the patch's last node.

The 500 m/s copper hybrid (scenes/hybrid_cu_n20.toml) stopped at 51.9 µs with its energy account +3.84 %: in
one step the FEM contact sphere 2–sphere 3 gained 21.9 J. Sphere 2's pancake had spread past the end of
sphere 3's tagged head patch; one of its nodes lay 0.057 mm beyond the patch's last node, on the tangent of
the last facet to 5e-6 mm. The closest point was that end node, whose cone of nearest points spans both sides
of the surface, and the side test flipped there: the node went from "outside" to "0.057 mm deep" (a 0.77 MN
kick). The geometry of the first case is that step's (sphere 3's last two facets and sphere 2's node, mm).
"""
import numpy as np
import pytest

import fem  # noqa: F401  (dolfinx_solver first)
from fem import contact_kernels as ck
from fem_helpers import facet_pass

# sphere 3's head patch, its last three nodes (the last one the patch's end), oriented so that n points out
# (towards −z, sphere 2); sphere 2's node at 51.9 µs
RIM = np.array([[4.2227698, 25.36508036], [4.5127885, 25.51063475], [4.81479551, 25.62863251]])
RIM_FACETS = np.array([[0, 1], [1, 2]])
NODE = np.array([4.86771687, 25.6493148])


def _tangent_and_normal(a, b):
    t = (b - a) / np.linalg.norm(b - a)
    return t, np.array([t[1], -t[0]])


def test_the_measured_node_beyond_the_patch_end_is_on_the_surface_not_deep_inside():
    x = np.vstack([RIM, [NODE]])
    t, n = _tangent_and_normal(RIM[1], RIM[2])
    along, off = (NODE - RIM[2]) @ t, (NODE - RIM[2]) @ n
    assert along > 0.05 and abs(off) < 1e-5  # beyond the end, on the last facet's tangent
    force, stats = facet_pass(x, np.array([3]), RIM_FACETS, 0.37)
    assert stats[ck.STAT_PENETRATION] <= abs(off) * (1 + 1e-9)  # it was 0.057 mm: the distance to the end node
    np.testing.assert_allclose(force.sum(axis=0), 0.0, atol=1e-15)


@pytest.mark.parametrize("offset", [-1e-9, 1e-9])
def test_the_gap_beyond_the_end_goes_through_zero_on_the_tangent(offset):
    # a node 0.05 mm beyond the free end, a hair behind or in front of the tangent: its energy must be ~0 on
    # both sides (the side test alone made it ½ε A (0.05)² behind the tangent and 0 in front of it)
    master = np.array([[-1.0, 0.0], [0.0, 0.0]])
    x = np.vstack([master, [[0.05, offset]]])  # facet n = (t_y, −t_x) = (0, −1): the body is above (z > 0)
    _, stats = facet_pass(x, np.array([2]), np.array([[0, 1]]), 0.37)
    assert stats[ck.STAT_ENERGY] <= 0.5 * offset**2 * (1 + 1e-9)
    assert stats[ck.STAT_ACTIVE] == (1 if offset > 0 else 0)


def test_a_node_sliding_past_the_end_at_a_constant_depth_keeps_its_gap():
    # a node 0.01 mm behind a straight patch, moving along it and past its end: g = −0.01 all the way
    # (continuous at the end, where the closest point becomes the end node), the force along the normal
    master = np.array([[-1.0, 0.0], [-0.5, 0.0], [0.0, 0.0]])
    depth = 0.01
    for r in np.linspace(-0.6, 0.2, 17):
        x = np.vstack([master, [[r, depth]]])
        force, stats = facet_pass(x, np.array([3]), np.array([[0, 1], [1, 2]]), 0.37)
        assert stats[ck.STAT_PENETRATION] == pytest.approx(depth, rel=1e-12)
        if abs(r) > 1e-9:  # counted once past the patch's last node
            assert stats[ck.STAT_BEYOND] == (1 if r > 0.0 else 0)
        np.testing.assert_allclose(force[3], [0.0, -depth], atol=1e-15)  # penalty 1, area 1, along n
        np.testing.assert_allclose(force.sum(axis=0), 0.0, atol=1e-15)


def test_a_node_beyond_a_free_edge_of_a_3d_patch_uses_the_facet_plane():
    # two triangles of the plane z = 0 (outward normal −z: the body above), a node 0.05 mm beyond the free
    # edge x = 1, 1e-9 mm behind the plane: no jump to 0.05 mm
    x = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [1.05, 0.5, 1e-9]])
    facets = np.array([[0, 2, 1], [0, 3, 2]])  # (p₂ − p₁)×(p₃ − p₁) = −z
    edge = np.zeros(5, dtype=np.bool_)
    ck.free_boundary(facets, edge)
    assert edge[:4].all()  # every node of two triangles is on their boundary
    _, stats = facet_pass(x, np.array([4]), facets, 0.37)
    assert stats[ck.STAT_PENETRATION] == pytest.approx(1e-9, rel=1e-6)


def test_the_free_boundary_of_a_polyline_and_of_a_triangle_fan():
    edge = np.zeros(4, dtype=np.bool_)
    ck.free_boundary(np.array([[0, 1], [1, 2], [2, 3]]), edge)
    assert edge.tolist() == [True, False, False, True]
    # a closed fan of 4 triangles around node 0: node 0 interior, the rim free
    fan = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]])
    edge = np.zeros(5, dtype=np.bool_)
    ck.free_boundary(fan, edge)
    assert edge.tolist() == [False, True, True, True, True]


def test_a_contact_at_its_patch_end_is_a_warning_with_its_first_time():
    from types import SimpleNamespace

    from fem.result import _patch_end_warning

    result = SimpleNamespace(contacts=((0, 1, "pair"), (1, 2, "pair")), details={}, warnings=[])
    beyond = np.array([[0, 0], [0, 0], [0, 2], [1, 3]])
    _patch_end_warning(result, np.array([0.0, 1.0, 2.0, 3.0]), beyond, 3)
    assert result.details["patch_end_reached_us"] == 2.0
    assert len(result.warnings) == 1 and "sphere 2–sphere 3" in result.warnings[0] and "2 contact(s)" in result.warnings[0]
    quiet = SimpleNamespace(contacts=((0, 1, "pair"),), details={}, warnings=[])
    _patch_end_warning(quiet, np.array([0.0, 1.0]), np.zeros((2, 1)), 2)
    assert quiet.details == {} and quiet.warnings == []


@pytest.mark.parametrize("dim, symmetry, free", [(2, "full", [False, False, True]), (3, "quarter", [False, False, True])])
def test_the_axis_and_the_mirror_planes_are_not_a_patch_end(dim, symmetry, free):
    # a patch from the axis (r = 0) out: its node on the axis ends the polyline, but the surface goes on by symmetry
    from fem.contact import _mirrored_axes, free_boundary_nodes

    if dim == 2:
        x = np.array([[0.0, 0.0], [0.5, 0.01], [1.0, 0.04]])
        facets = np.array([[0, 1], [1, 2]])
    else:  # a quarter: a fan on x, y ≥ 0 with nodes on both mirror planes and one off them
        x = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.01], [0.7, 0.7, 0.01]])
        facets = np.array([[0, 1, 2]])
    edge = free_boundary_nodes(x, np.array([ck.PASS_FACET]), np.array([0, len(facets)]), facets,
                               _mirrored_axes(dim, symmetry))
    assert edge.tolist() == free  # 3-D: node 0 on both planes, node 1 on y = 0: only node 2 ends the patch
