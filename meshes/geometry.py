"""gmsh (OpenCASCADE) models of a chain: one body per sphere, touching at the poles.

Each sphere is its own body: no boolean operations join them, so the two
poles of a contact are distinct points at the same place and the meshes share
no node (initial gap 0, no overlap). Coordinates, mm:

* 2-D axisymmetric (:func:`axisymmetric_chain`): x = r ≥ 0, y = z; each grain
  is the half-disk r² + (z − z_i)² ≤ R_i², r ≥ 0, bounded by three arcs (head
  patch, free surface, tail patch) and the axis r = 0.
* 3-D (:func:`solid_chain`): the same profiles in the (x, z) plane revolved
  about the z axis by 2π (full), π (half, y ≥ 0) or π/2 (quarter, x, y ≥ 0).

Grain i's centre is ``chain.centres_mm[i]`` on the axis, the head grain
touches z = 0. An elastic wall is a block of the grains' material, r ≤ s,
−s ≤ z ≤ 0 at the head (L ≤ z ≤ L + s at the tail), s = ``plan.wall_size_mm``
(a rectangle in 2-D, a cylinder in 3-D); a rigid wall is the plane z = 0 (or
z = L) and is not meshed; "none" is nothing. Patches: the sphere surface
within ``contact.patch_mm`` of the axis around each pole, and the disk of that
radius on a wall block's contact face. Physical groups: :mod:`meshes.tags`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from . import tags


@dataclass(frozen=True)
class ChainMesh:
    """What the builders made, for the size fields, statistics and export.

    dim : geometric dimension (2 axisymmetric, 3 solid).
    symmetry : "axisymmetric", "full", "half" or "quarter".
    sphere_bodies : (N,) entity tag (dimension ``dim``) of each grain.
    wall_bodies : {"head"/"tail": entity tag} of the elastic wall blocks.
    contact_points : per plan contact, the point tags of the grain poles there.
    pole_points : (N, 2) point tags of each grain's head and tail pole.
    groups : {name: (dimension, physical tag)}.
    """

    dim: int
    symmetry: str
    sphere_bodies: tuple
    wall_bodies: dict
    contact_points: tuple
    pole_points: tuple
    groups: dict = field(default_factory=dict)


@dataclass
class _Profile:
    """The curves of one body's (r, z) profile before revolution."""

    surface: int
    poles: tuple  # (head point, tail point) on the axis
    curves: dict  # role -> [curve tags]


def _point(occ, r: float, z: float, plane: str) -> int:
    return occ.addPoint(r, z, 0.0) if plane == "xy" else occ.addPoint(r, 0.0, z)


def _half_disk(occ, zc: float, radius: float, patch_head: float, patch_tail: float, plane: str) -> _Profile:
    """Half-disk profile of one sphere: arcs head patch / free surface / tail patch, axis line."""
    th, tt = math.asin(patch_head / radius), math.asin(patch_tail / radius)
    south = _point(occ, 0.0, zc - radius, plane)
    north = _point(occ, 0.0, zc + radius, plane)
    centre = _point(occ, 0.0, zc, plane)
    head_end = _point(occ, patch_head, zc - radius * math.cos(th), plane)
    tail_end = _point(occ, patch_tail, zc + radius * math.cos(tt), plane)
    arcs = [occ.addCircleArc(south, centre, head_end), occ.addCircleArc(head_end, centre, tail_end),
            occ.addCircleArc(tail_end, centre, north)]
    axis = occ.addLine(north, south)
    surface = occ.addPlaneSurface([occ.addCurveLoop(arcs + [axis])])
    occ.remove([(0, centre)])
    curves = {"head_patch": [arcs[0]], "free_surface": [arcs[1]], "tail_patch": [arcs[2]], "axis": [axis]}
    return _Profile(surface, (south, north), curves)


def _block(occ, z_face: float, depth: float, size: float, patch: float, plane: str) -> _Profile:
    """Wall block profile r ≤ size between z_face and z_face + depth (depth < 0 at the head)."""
    corner = _point(occ, 0.0, z_face, plane)
    p = [corner, _point(occ, patch, z_face, plane), _point(occ, size, z_face, plane),
         _point(occ, size, z_face + depth, plane), _point(occ, 0.0, z_face + depth, plane)]
    lines = [occ.addLine(p[k], p[(k + 1) % 5]) for k in range(5)]
    surface = occ.addPlaneSurface([occ.addCurveLoop(lines)])
    curves = {"contact": [lines[0]], "face": [lines[1]], "far": lines[2:4], "axis": [lines[4]]}
    return _Profile(surface, (corner, corner), curves)


def _profiles(occ, chain, plan, plane: str):
    """Sphere and wall-block profiles of the whole chain."""
    contacts = plan.contacts
    spheres = [_half_disk(occ, float(zc), float(r), contacts[i].patch_mm, contacts[i + 1].patch_mm, plane)
               for i, (zc, r) in enumerate(zip(chain.centres_mm, chain.radii_mm))]
    blocks = {}
    for end, contact, size in (("head", contacts[0], plan.wall_size_mm[0]), ("tail", contacts[-1], plan.wall_size_mm[1])):
        if size > 0:
            depth = -size if end == "head" else size
            blocks[end] = _block(occ, contact.z_mm, depth, size, contact.patch_mm, plane)
    return spheres, blocks


def _contact_points(plan, spheres):
    """Point tags of the grain poles at each contact (a wall block's corner is at the same place)."""
    n = len(spheres)
    points = []
    for c in plan.contacts:
        pts = [spheres[c.left].poles[1]] if 0 <= c.left < n else []
        pts += [spheres[c.right].poles[0]] if 0 <= c.right < n else []
        points.append(tuple(pts))
    return tuple(points)


def _add_group(model, groups: dict, name: str, dim: int, tag: int, entities) -> None:
    entities = sorted(set(entities))
    if entities:
        model.addPhysicalGroup(dim, entities, tag, name=name)
        groups[name] = (dim, tag)


WALL_FACET_TAGS = {"head": (tags.HEAD_WALL_CONTACT, tags.HEAD_WALL_FACE, tags.HEAD_WALL_FAR),
                   "tail": (tags.TAIL_WALL_CONTACT, tags.TAIL_WALL_FACE, tags.TAIL_WALL_FAR)}
WALL_CELL_TAGS = {"head": tags.HEAD_WALL, "tail": tags.TAIL_WALL}


def axisymmetric_chain(model, chain, *, plan) -> ChainMesh:
    """2-D axisymmetric model (x = r, y = z) of ``chain`` in the gmsh ``model``, with physical groups."""
    occ = model.occ
    spheres, blocks = _profiles(occ, chain, plan, "xy")
    occ.synchronize()
    groups: dict = {}
    for i, s in enumerate(spheres):
        _add_group(model, groups, tags.name_of("cell", tags.sphere_cell(i)), 2, tags.sphere_cell(i), [s.surface])
        for role, tag in (("head_patch", tags.head_patch(i)), ("tail_patch", tags.tail_patch(i)),
                          ("free_surface", tags.free_surface(i))):
            _add_group(model, groups, tags.name_of("facet", tag), 1, tag, s.curves[role])
    for end, b in blocks.items():
        _add_group(model, groups, f"{end}_wall", 2, WALL_CELL_TAGS[end], [b.surface])
        for role, tag in zip(("contact", "face", "far"), WALL_FACET_TAGS[end]):
            _add_group(model, groups, tags.name_of("facet", tag), 1, tag, b.curves[role])
    axis = [c for p in spheres + list(blocks.values()) for c in p.curves["axis"]]
    _add_group(model, groups, "axis", 1, tags.AXIS, axis)
    return ChainMesh(2, "axisymmetric", tuple(s.surface for s in spheres), {e: b.surface for e, b in blocks.items()},
                     _contact_points(plan, spheres), tuple(s.poles for s in spheres), groups)


REVOLUTION = {"full": 2.0 * math.pi, "half": math.pi, "quarter": 0.5 * math.pi}


def _revolve(occ, profile: _Profile, angle: float) -> int:
    """Revolve a profile about the z axis; returns the volume tag."""
    out = occ.revolve([(2, profile.surface)], 0, 0, 0, 0, 0, 1, angle)
    return next(t for d, t in out if d == 3)


def _remove_dangling(model) -> None:
    """Remove profile entities a full turn leaves outside every volume (they would carry stray nodes)."""
    keep = set(model.getEntities(3))
    layer = list(keep)
    for _ in range(3):
        layer = [e for e in model.getBoundary(layer, combined=False, oriented=False) if e not in keep]
        layer = list(dict.fromkeys(layer))
        keep.update(layer)
    stray = [e for d in (2, 1, 0) for e in model.getEntities(d) if e not in keep]
    if stray:
        model.occ.remove(stray)
        model.occ.synchronize()


def _classify_faces(model, volume: int, *, sphere=None, block=None) -> dict:
    """Boundary faces of a revolved body by role, from face type and centre of mass.

    sphere = (z_centre, radius, cos θ_head, cos θ_tail): a cap lies beyond its
    patch circle, z < z_c − R cos θ_head (the cap's centroid is half-way up it);
    block = (z_face, patch area): the patch disk and the rest of the contact face.
    """
    roles: dict = {}
    for _, face in model.getBoundary([(3, volume)], oriented=False):
        kind = model.getType(2, face)
        x, y, z = model.occ.getCenterOfMass(2, face)
        if kind == "Plane" and _is_axial_plane(model, face):
            role = "symmetry_xz" if abs(y) < 1e-9 * (1.0 + abs(x)) else "symmetry_yz"
        elif sphere is not None:
            zc, r, ch, ct = sphere
            role = "head_patch" if z < zc - r * ch else "tail_patch" if z > zc + r * ct else "free_surface"
        elif kind == "Plane" and abs(z - block[0]) < 1e-7 * (1.0 + abs(z)):
            role = "contact" if abs(model.occ.getMass(2, face) - block[1]) < 1e-6 * block[1] else "face"
        else:
            role = "far"
        roles.setdefault(role, []).append(face)
    return roles


def _is_axial_plane(model, face: int) -> bool:
    """True for a plane containing the z axis (a symmetry cut), False for z = const."""
    xmin, ymin, zmin, xmax, ymax, zmax = model.getBoundingBox(2, face)
    return zmax - zmin > 1e-6 * (1.0 + abs(zmax))


def solid_chain(model, chain, *, plan) -> ChainMesh:
    """3-D model of ``chain`` (full, half or quarter as ``plan.symmetry``), with physical groups."""
    occ = model.occ
    angle = REVOLUTION[plan.symmetry]
    spheres, blocks = _profiles(occ, chain, plan, "xz")
    volumes = [_revolve(occ, s, angle) for s in spheres]
    block_volumes = {end: _revolve(occ, b, angle) for end, b in blocks.items()}
    occ.synchronize()
    _remove_dangling(model)
    groups: dict = {}
    symmetry: dict = {"symmetry_xz": [], "symmetry_yz": []}
    for i, (v, zc, r) in enumerate(zip(volumes, chain.centres_mm, chain.radii_mm)):
        cosines = [math.sqrt(1.0 - (plan.contacts[k].patch_mm / r) ** 2) for k in (i, i + 1)]
        roles = _classify_faces(model, v, sphere=(zc, r, *cosines))
        _add_group(model, groups, f"sphere_{i}", 3, tags.sphere_cell(i), [v])
        for role, tag in (("head_patch", tags.head_patch(i)), ("tail_patch", tags.tail_patch(i)),
                          ("free_surface", tags.free_surface(i))):
            _add_group(model, groups, tags.name_of("facet", tag), 2, tag, roles.get(role, []))
        for plane in symmetry:
            symmetry[plane] += roles.get(plane, [])
    for end, v in block_volumes.items():
        contact = plan.contacts[0 if end == "head" else -1]
        roles = _classify_faces(model, v, block=(contact.z_mm, 0.5 * angle * contact.patch_mm**2))
        _add_group(model, groups, f"{end}_wall", 3, WALL_CELL_TAGS[end], [v])
        for role, tag in zip(("contact", "face", "far"), WALL_FACET_TAGS[end]):
            _add_group(model, groups, tags.name_of("facet", tag), 2, tag, roles.get(role, []))
        for plane in symmetry:
            symmetry[plane] += roles.get(plane, [])
    _add_group(model, groups, "symmetry_xz", 2, tags.SYMMETRY_XZ, symmetry["symmetry_xz"])
    _add_group(model, groups, "symmetry_yz", 2, tags.SYMMETRY_YZ, symmetry["symmetry_yz"])
    return ChainMesh(3, plan.symmetry, tuple(volumes), block_volumes,
                     _contact_points(plan, spheres), tuple(s.poles for s in spheres), groups)
