"""Physical-group numbers and names: how fem/ finds the bodies and faces of a chain mesh.

Cells (dimension = gdim: triangles in 2-D, tetrahedra in 3-D)::

    HEAD_WALL = 1, TAIL_WALL = 2          elastic wall blocks (absent otherwise)
    sphere_cell(i) = SPHERE_OFFSET + i    grain i (0 = head), "sphere_<i>"

Facets (dimension gdim − 1: lines in 2-D, triangles in 3-D)::

    AXIS = 1           r = 0, the symmetry axis of the 2-D axisymmetric model
    SYMMETRY_XZ = 2    plane y = 0 (3-D half and quarter models)
    SYMMETRY_YZ = 3    plane x = 0 (3-D quarter model)
    HEAD_WALL_CONTACT = 11, HEAD_WALL_FACE = 12, HEAD_WALL_FAR = 13
    TAIL_WALL_CONTACT = 21, TAIL_WALL_FACE = 22, TAIL_WALL_FAR = 23
        wall patch facing the grain's pole, the rest of that face, and the
        block's other (far and lateral) faces
    head_patch(i) = PATCH_OFFSET + 3i        grain i's pole facing the head (low z)
    tail_patch(i) = PATCH_OFFSET + 3i + 1    grain i's pole facing the tail (high z)
    free_surface(i) = PATCH_OFFSET + 3i + 2  the rest of grain i's surface

Both poles of every grain carry a patch, whether or not something touches
them (a free end's patch is a free surface the FEM may ignore).
"""
from __future__ import annotations

HEAD_WALL = 1
TAIL_WALL = 2
SPHERE_OFFSET = 100

AXIS = 1
SYMMETRY_XZ = 2
SYMMETRY_YZ = 3
HEAD_WALL_CONTACT = 11
HEAD_WALL_FACE = 12
HEAD_WALL_FAR = 13
TAIL_WALL_CONTACT = 21
TAIL_WALL_FACE = 22
TAIL_WALL_FAR = 23
PATCH_OFFSET = 100

#: Names of the fixed-number groups, by (kind, tag); kind is "cell" or "facet".
FIXED_NAMES = {
    ("cell", HEAD_WALL): "head_wall",
    ("cell", TAIL_WALL): "tail_wall",
    ("facet", AXIS): "axis",
    ("facet", SYMMETRY_XZ): "symmetry_xz",
    ("facet", SYMMETRY_YZ): "symmetry_yz",
    ("facet", HEAD_WALL_CONTACT): "head_wall_contact",
    ("facet", HEAD_WALL_FACE): "head_wall_face",
    ("facet", HEAD_WALL_FAR): "head_wall_far",
    ("facet", TAIL_WALL_CONTACT): "tail_wall_contact",
    ("facet", TAIL_WALL_FACE): "tail_wall_face",
    ("facet", TAIL_WALL_FAR): "tail_wall_far",
}

_SIDES = ("head_patch", "tail_patch", "free_surface")


def sphere_cell(i: int) -> int:
    """Cell tag of grain i (0 = head)."""
    return SPHERE_OFFSET + i


def head_patch(i: int) -> int:
    """Facet tag of grain i's head-side (low z) contact patch."""
    return PATCH_OFFSET + 3 * i


def tail_patch(i: int) -> int:
    """Facet tag of grain i's tail-side (high z) contact patch."""
    return PATCH_OFFSET + 3 * i + 1


def free_surface(i: int) -> int:
    """Facet tag of grain i's surface outside its two patches."""
    return PATCH_OFFSET + 3 * i + 2


def name_of(kind: str, tag: int) -> str:
    """The group name of a cell or facet tag, e.g. ``name_of("facet", 104) == "sphere_1_tail_patch"``."""
    if (kind, tag) in FIXED_NAMES:
        return FIXED_NAMES[(kind, tag)]
    if kind == "cell" and tag >= SPHERE_OFFSET:
        return f"sphere_{tag - SPHERE_OFFSET}"
    if kind == "facet" and tag >= PATCH_OFFSET:
        grain, side = divmod(tag - PATCH_OFFSET, 3)
        return f"sphere_{grain}_{_SIDES[side]}"
    raise KeyError(f"no {kind} group with tag {tag}")
