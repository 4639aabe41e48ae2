"""Element sizes: where the mesh is fine, how fine, and checks that it can be built.

Every contact (head end, each neighbour pair, tail end) gets an expected Hertz
contact radius at the impact speed v (:mod:`taperchain.model.hertz`)::

    δ_max = (15 m* v² / (16 E* √R*))^{2/5},   a = √(R* δ_max),   E* = 3/(4D)

with m*, R* the reduced mass and radius of the pair (a grain on a wall:
m* = m, R* = R; a rigid wall halves the compliance, E* → 2E*).

The one translation from a scene is :meth:`MeshRequest.of`; below it the
builders see only the request's typed ``[mesh]`` section, chain and speed. Around each
contact pole the element size is h_contact (auto: a / ELEMENTS_PER_CONTACT_RADIUS)
out to the distance max(a, 2 h_contact), then grows linearly by ``mesh.grading`` per mm up to the
bulk size of the body (auto: R / BULK_DIVISIONS[dim]); gmsh Distance +
Threshold fields (StopAtDistMax) do this, a Constant field per body sets its
bulk size, and the background mesh field is their minimum.

Using v for every contact is deliberate: in a tapered chain the pulse speeds
up towards the small end (hard-sphere estimate v_{i+1} = 2m_i/(m_i + m_{i+1})·v_i,
seed §2.2), but a ∝ v^{2/5} grows slowly, so h = a/10 at v still gives ≥ 10
elements across the real contact; the tagged patch, ``mesh.patch_factor``·a
(default 3), covers contacts up to 3^{5/2} ≈ 15.6 times the impact speed.

Units: mm, mg, µs, kN (E* in GPa = kN/mm²).
"""
from __future__ import annotations

import math
import sys
from dataclasses import dataclass

import numpy as np

from taperchain.errors import SceneError
from taperchain.model import hertz
from taperchain.model.chain import Chain
from taperchain.model.scene import MeshKeys, Scene, chain_of
from taperchain.model.units import mm_us

#: Auto h_contact = a / this (about 10 elements across the contact radius, a common rule; docs/meshes.md).
ELEMENTS_PER_CONTACT_RADIUS = 10.0
#: Auto h_bulk = R / this, per dimension (2-D is cheap: resolve the volume to ~1e-3).
BULK_DIVISIONS = {2: 16.0, 3: 6.0}
#: In 3-D gmsh's unstructured surface meshes put pole edges up to ~1.2 × the target
#: (measured: MeshAdapt, spheres of 1-5 mm): the field asks for h / this so they stay ≤ h.
POLE_SIZE_MARGIN = {2: 1.0, 3: 1.25}
#: Smallest radius ratio OpenCASCADE (tolerance 1e-7 mm) handles comfortably.
MIN_RADIUS_RATIO = 1e-3
#: Cells per unit area (2-D) / volume (3-D) of a mesh of size h: triangles (√3/4 h²)⁻¹;
#: gmsh's tetrahedra come ~0.55 per regular tetrahedron of volume h³/(6√2) (measured).
CELL_DENSITY = {2: 4.0 / math.sqrt(3.0), 3: 0.55 * 6.0 * math.sqrt(2.0)}


@dataclass(frozen=True)
class Contact:
    """One contact of the chain.

    left, right : grain indices on its head and tail side (−1 = head wall, N = tail wall).
    kind : "pair", or the wall kind at a chain end ("elastic", "rigid", "none").
    z_mm : axial position of the touching poles.
    radius_mm : expected Hertz contact radius a at the impact speed.
    h_mm : element size at the poles.
    patch_mm : radius (distance from the axis) of the tagged contact patches.
    refined : False at a free end (no wall): no refinement there.
    """

    left: int
    right: int
    kind: str
    z_mm: float
    radius_mm: float
    h_mm: float
    patch_mm: float
    refined: bool

    @property
    def dist_min_mm(self) -> float:
        """Distance from the pole out to which the size is h: a, and at least two elements."""
        return max(self.radius_mm, 2.0 * self.h_mm)

    def dist_max_mm(self, h_far_mm: float, grading: float) -> float:
        """Distance from the pole at which the size reaches h_far (h out to dist_min, then slope grading)."""
        return self.dist_min_mm + max(h_far_mm - self.h_mm, 0.0) / grading


@dataclass(frozen=True)
class MeshPlan:
    """Everything the builders and size fields need, validated.

    contacts : N + 1 contacts, head end first.
    h_bulk_mm : (N,) bulk element size of each grain (a wall block takes its grain's).
    wall_size_mm : (head, tail) block depth and half-width, 0 where there is no elastic block.
    """

    dim: int
    symmetry: str
    contacts: tuple
    h_bulk_mm: np.ndarray
    wall_size_mm: tuple
    grading: float
    estimated_cells: int

    @property
    def model_fraction(self) -> float:
        """Fraction of each full sphere that is meshed (3-D symmetry; 1 in 2-D)."""
        return {"full": 1.0, "half": 0.5, "quarter": 0.25}.get(self.symmetry, 1.0)


@dataclass(frozen=True)
class MeshRequest:
    """What a chain mesh is made from.

    settings : the scene's ``[mesh]`` keys (None = auto).
    chain : the spheres and walls.
    speed_mm_us : the impact speed, which sets the expected contact radii.
    radii_key : the scene key that sets the radii (named in errors).
    source : where the request came from (recorded in mesh.json).
    """

    settings: MeshKeys
    chain: Chain
    speed_mm_us: float
    radii_key: str = "chain.taper"
    source: str = ""
    #: A grain beyond the tail end that is not meshed (a hybrid chain's first discrete grain, of the chain's
    #: material), mm, or None: the last sphere's tail pole is refined and patched as a pair contact with it.
    tail_grain_mm: float | None = None

    @classmethod
    def of(cls, scene: Scene) -> "MeshRequest":
        """A scene's mesh request (chains of spheres; a rod's mesh is meshes/rod.py's, built by its FEM run)."""
        if scene.chain.kind == "rod":
            raise SceneError("chain.kind", '= "rod": taperchain mesh builds chains of spheres; a rod\'s uniform mesh '
                                           "(meshes/rod.py) is built by taperchain run")
        key = {"custom": "chain.radii_mm", "decorated": "chain.interstitial"}.get(scene.chain.kind, "chain.taper")
        return cls(scene.mesh, chain_of(scene), mm_us(scene.impact.velocity_m_s), key, scene.source)


def hertz_contact_radius_mm(*, reduced_mass_mg: float, reduced_radius_mm: float,
                            contact_modulus_GPa: float, speed_mm_us: float) -> float:
    """a = √(R* δ_max) of an isolated Hertz collision (:mod:`taperchain.model.hertz`)."""
    a = hertz.strength(reduced_radius_mm, 0.75 / contact_modulus_GPa)
    return hertz.contact_radius_mm(reduced_radius_mm, hertz.max_overlap_mm(reduced_mass_mg, a, speed_mm_us))


def plan_mesh(request: MeshRequest) -> MeshPlan:
    """The sizes, patches and walls of the requested mesh; raises SceneError for what cannot be meshed."""
    m, chain = request.settings, request.chain
    dim = m.dim
    radii = chain.radii_mm
    _check_representable(request)
    r_min = float(radii.min())
    if m.h_contact_mm is not None and m.h_contact_mm > r_min:
        raise SceneError("mesh.h_contact_mm", f"must be in (0, {r_min:.6g}] mm, the smallest grain radius (got {m.h_contact_mm:g})")
    if m.h_bulk_mm is not None:
        if m.h_bulk_mm > r_min:
            raise SceneError("mesh.h_bulk_mm", f"must be in (0, {r_min:.6g}] mm, the smallest grain radius (got {m.h_bulk_mm:g}); "
                             '"auto" scales it with each grain')
        if m.h_contact_mm is not None and m.h_bulk_mm < m.h_contact_mm:
            raise SceneError("mesh.h_bulk_mm", f"must be ≥ mesh.h_contact_mm = {m.h_contact_mm:g} (got {m.h_bulk_mm:g})")
        h_bulk = np.full(chain.grains, float(m.h_bulk_mm))
    else:
        h_bulk = radii / BULK_DIVISIONS[dim]
    contacts = tuple(_contacts(request, h_bulk))
    walls = tuple(_wall_size(m, contacts[k], radii[i], end) for k, i, end in ((0, 0, "head"), (-1, -1, "tail")))
    symmetry = m.symmetry if dim == 3 else "axisymmetric"
    plan = MeshPlan(dim, symmetry, contacts, h_bulk, walls, m.grading, 0)
    cells = estimate_cells(plan, chain)
    if cells == sys.maxsize:  # sizes at the ends of double precision: no count at all
        raise SceneError("mesh.max_elements", "the mesh's cells cannot be counted (its sizes mesh.h_contact_mm, "
                         "mesh.h_bulk_mm, mesh.wall_size_mm or mesh.grading are at the ends of double precision); "
                         "give sizes nearer the radii")
    if cells > m.max_elements:
        raise SceneError("mesh.max_elements", f"the mesh would have about {cells:.3g} cells (> {m.max_elements}); "
                         "coarsen mesh.h_contact_mm / mesh.h_bulk_mm, use mesh.symmetry, or raise mesh.max_elements")
    return MeshPlan(dim, symmetry, contacts, h_bulk, walls, m.grading, cells)


def _check_representable(request: MeshRequest) -> None:
    """Touching, non-overlapping spheres whose sizes OpenCASCADE can hold together."""
    chain, key = request.chain, request.radii_key
    radii = chain.radii_mm
    if radii.min() < MIN_RADIUS_RATIO * radii.max():
        raise SceneError(key, f"radii from {radii.min():.3g} to {radii.max():.3g} mm: the mesher needs "
                         f"smallest/largest ≥ {MIN_RADIUS_RATIO:g}")
    gaps = np.diff(chain.centres_mm) - (radii[:-1] + radii[1:])
    if np.any(gaps < -1e-9 * radii.max()):
        i = int(np.argmin(gaps))
        raise SceneError(key, f"grains {i} and {i + 1} would overlap by {-gaps[i]:.3g} mm; "
                         "the mesher needs spheres that touch without overlap")


def _contacts(request: MeshRequest, h_bulk):
    """N + 1 contacts, head end first (see :class:`Contact`)."""
    chain = request.chain
    radii, masses, z = chain.radii_mm, chain.masses_mg, chain.centres_mm
    e_star = chain.material.contact_modulus_GPa
    speed = request.speed_mm_us
    factor = request.settings.patch_factor
    cap = request.settings.patch_max_fraction  # a patch never reaches further from its pole (× the smaller radius)
    h_fixed = request.settings.h_contact_mm
    n = chain.grains
    ends = {-1: chain.head_wall, n: chain.tail_wall}
    outside = request.tail_grain_mm
    for left in range(-1, n):
        right = left + 1
        grains = [i for i in (left, right) if 0 <= i < n]
        if right == n and outside is not None:  # the pair contact with a grain that is not meshed: kind "none"
            i = n - 1
            m_out = 4.0 / 3.0 * math.pi * outside**3 * chain.material.density_mg_mm3
            a = hertz_contact_radius_mm(reduced_mass_mg=masses[i] * m_out / (masses[i] + m_out),
                                        reduced_radius_mm=radii[i] * outside / (radii[i] + outside),
                                        contact_modulus_GPa=e_star, speed_mm_us=speed)
            h = min(a / ELEMENTS_PER_CONTACT_RADIUS if h_fixed is None else float(h_fixed), h_bulk[i])
            patch = min(factor * a, cap * min(radii[i], outside))
            yield Contact(left, right, "none", float(z[i] + radii[i]), a, float(h), float(patch), True)
            continue
        if len(grains) == 2:
            i, j = grains
            kind, m_red = "pair", masses[i] * masses[j] / (masses[i] + masses[j])
            r_red, modulus, z_pole = radii[i] * radii[j] / (radii[i] + radii[j]), e_star, z[i] + radii[i]
        else:
            (i,) = grains
            kind, m_red, r_red = ends[left if left < 0 else right], masses[i], radii[i]
            modulus = 2.0 * e_star if kind == "rigid" else e_star
            z_pole = z[i] - radii[i] if left < 0 else z[i] + radii[i]
        if request.settings.geometry == "plane-strain":  # disks: the line contact's half-width b
            a = _line_half_width_mm(chain, grains, kind, speed, request.settings, h_bulk)
        else:
            a = hertz_contact_radius_mm(reduced_mass_mg=m_red, reduced_radius_mm=r_red,
                                        contact_modulus_GPa=modulus, speed_mm_us=speed)
        h = a / ELEMENTS_PER_CONTACT_RADIUS if h_fixed is None else float(h_fixed)
        h = min(h, *(h_bulk[g] for g in grains))
        patch = min(factor * a, cap * min(radii[g] for g in grains))
        yield Contact(left, right, kind, float(z_pole), a, float(h), float(patch), kind != "none")


def _line_half_width_mm(chain, grains, kind: str, speed: float, settings: MeshKeys, h_bulk) -> float:
    """Plane strain: the half-width b of a 2-D collision of the contact's disks at the impact speed
    (:mod:`taperchain.model.line_contact`; an elastic wall block as a cylinder of its size). A free end has no
    contact: its b is that of the disk on a rigid flat (it only sets the size of an unused patch)."""
    from taperchain.model import line_contact

    material, radii = chain.material, chain.radii_mm
    if len(grains) == 2:
        return line_contact.disk_pair(material, float(radii[grains[0]]), float(radii[grains[1]]), speed).half_width_mm
    radius = float(radii[grains[0]])
    size = 2.0 * radius if settings.wall_size_mm is None else float(settings.wall_size_mm)
    wall = kind if kind in ("rigid", "elastic") else "rigid"
    return line_contact.disk_on_wall(material, radius, speed, wall=wall, wall_size_mm=size).half_width_mm


def _wall_size(settings: MeshKeys, contact: Contact, radius: float, end: str) -> float:
    """Depth and half-width of an elastic wall block (0 for rigid and none)."""
    if contact.kind != "elastic":
        return 0.0
    size = 2.0 * radius if settings.wall_size_mm is None else float(settings.wall_size_mm)
    if size <= 1.5 * contact.patch_mm:
        raise SceneError("mesh.wall_size_mm", f"the {end} wall block must be wider than 1.5 × its contact patch, "
                         f"{1.5 * contact.patch_mm:.4g} mm (got {size:g})")
    return size


def estimate_cells(plan: MeshPlan, chain) -> int:
    """Rough cell count: bulk of every body plus the graded region around each refined pole (sizes at the
    ends of double precision count as more than any mesh: sys.maxsize, which max_elements refuses)."""
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        count = CELL_DENSITY[plan.dim] * _graded_cells(plan, chain, _bulk_cells(plan, chain)) * plan.model_fraction
    return int(count) if math.isfinite(count) and count < 1e18 else sys.maxsize


def _bulk_cells(plan: MeshPlan, chain) -> float:
    radii = chain.radii_mm
    if plan.dim == 2:
        bodies = 0.5 * math.pi * radii**2 / plan.h_bulk_mm**2
        walls = [np.float64(s) ** 2 / plan.h_bulk_mm[i] ** 2 for s, i in zip(plan.wall_size_mm, (0, -1))]
    else:
        bodies = 4.0 / 3.0 * math.pi * radii**3 / plan.h_bulk_mm**3
        walls = [math.pi * np.float64(s) ** 3 / plan.h_bulk_mm[i] ** 3 for s, i in zip(plan.wall_size_mm, (0, -1))]
    return float(np.sum(bodies) + sum(walls))


def _graded_cells(plan: MeshPlan, chain, total: float) -> float:
    """``total`` plus the cells of the graded region around each refined pole (estimate_cells)."""
    dim = plan.dim
    for c in plan.contacts:
        if not c.refined:
            continue
        h_far = max(plan.h_bulk_mm[g] for g in (c.left, c.right) if 0 <= g < chain.grains)
        d = np.linspace(0.0, c.dist_max_mm(h_far, plan.grading), 400)
        h_pole = c.h_mm / POLE_SIZE_MARGIN[dim]
        h = np.minimum(h_pole + plan.grading * np.maximum(d - c.dist_min_mm, 0.0), h_far)
        shell = math.pi * d if dim == 2 else 4.0 * math.pi * d**2
        total += float(np.sum(shell * (h**-dim - h_far**-dim)) * (d[1] - d[0]))
    return total


def apply_size_fields(model, chain_mesh, plan: MeshPlan) -> int:
    """Set the background mesh size of ``model``: min over the pole thresholds and body constants.

    Returns the tag of the background (Min) field. Mesh-size sources other than
    the fields (points, curvature, boundary extension) are switched off by
    :func:`meshes.session.gmsh_session`.
    """
    fields = model.mesh.field
    members = []
    body_dim = chain_mesh.dim
    list_name = "SurfacesList" if body_dim == 2 else "VolumesList"
    bodies = [(tag, plan.h_bulk_mm[i]) for i, tag in enumerate(chain_mesh.sphere_bodies)]
    bodies += [(tag, plan.h_bulk_mm[0 if end == "head" else -1]) for end, tag in chain_mesh.wall_bodies.items()]
    for tag, h in bodies:
        f = fields.add("Constant")
        fields.setNumbers(f, list_name, [tag])
        fields.setNumber(f, "VIn", float(h))
        fields.setNumber(f, "VOut", 1e22)
        fields.setNumber(f, "IncludeBoundary", 1)
        members.append(f)
    n = len(chain_mesh.sphere_bodies)
    for c, points in zip(plan.contacts, chain_mesh.contact_points):
        if not c.refined:
            continue
        h_far = max(plan.h_bulk_mm[g] for g in (c.left, c.right) if 0 <= g < n)
        distance = fields.add("Distance")
        fields.setNumbers(distance, "PointsList", list(points))
        f = fields.add("Threshold")
        fields.setNumber(f, "InField", distance)
        fields.setNumber(f, "SizeMin", c.h_mm / POLE_SIZE_MARGIN[plan.dim])
        fields.setNumber(f, "SizeMax", float(h_far))
        fields.setNumber(f, "DistMin", c.dist_min_mm)
        fields.setNumber(f, "DistMax", c.dist_max_mm(h_far, plan.grading))
        fields.setNumber(f, "StopAtDistMax", 1)
        members.append(f)
    background = fields.add("Min")
    fields.setNumbers(background, "FieldsList", members)
    fields.setAsBackgroundMesh(background)
    return background
