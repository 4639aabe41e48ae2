"""Frictionless penalty contact of the spheres and walls, on the tagged pole patches.

Every contact of the chain (:class:`fem.mesh.ContactSite`) that is not a free end:

* sphere pair (i, i + 1): i's tail patch against i + 1's head patch;
* elastic wall: the block's contact patch against the sphere's pole patch;
* rigid wall: the sphere's pole patch against the plane z = 0 (head) or z = L (tail), frictionless or
  with Coulomb friction once :meth:`PenaltyContact.set_wall_friction` gives it a μ (the effect of
  :mod:`fem.friction`), :func:`fem.contact_kernels.node_plane_friction_pass`.

Two deformable surfaces use the symmetric two-pass node-to-facet penalty: each
surface's nodes against the other's facets with half the penalty, so neither
side is "slave" (docs/fem_pitfalls.md, "Contact"). A rigid plane is one node-on-plane
pass. Gaps are evaluated on the deformed coordinates every step
(:mod:`fem.contact_kernels`); every pass conserves momentum exactly. Every rank
holds all patch nodes (:mod:`fem.exchange`); the passes are shared out over
the ranks and their forces summed (one Allreduce of the patch forces).

Penalty per unit area and penetration (the penalty's extra compliance)::

    ε = penalty_factor · E / h_contact     (kN/mm³)
    g_pen ≈ p / ε,   p ≈ 2E*a/(πR) at the centre: g_pen/δ_max ≈ 0.4 (h/a)/penalty_factor

Tributary areas A_s = ∫_patch φ_s w ds (w = 2πr axisymmetric, 1 in 3-D), so a
node's force is its share of the ring (2-D) or of the modelled surface (3-D),
consistent with the lumped mass and K. Why penalty and not forward-increment
Lagrange multipliers: see docs/fem.md (penetration, contact time versus the
penalty factor, and the step it costs, measured).

Units: mm, kN, J.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import singledispatch

import numpy as np

from meshes import tags
from taperchain.model.body import Rod, SphereChain
from taperchain.model.chain import cascade_speeds
from taperchain.model.hertz import sphere_on_wall, sphere_pair

from . import contact_kernels as ck
from .exchange import PatchExchange
from .integrator import BadState


@dataclass(frozen=True)
class Surface:
    """A contact surface in canonical patch indices.

    facets : (n_f, bs) outward-oriented facets; nodes : (n_n,) its nodes;
    areas : (n_n,) tributary areas, mm² (2πr-weighted in axisymmetry).
    """

    facets: np.ndarray
    nodes: np.ndarray
    areas: np.ndarray


@dataclass(frozen=True)
class ActiveContact:
    """A contact the run resolves: its site index, kind, penalty and stable-step data."""

    site: int
    kind: str
    left: int
    right: int
    head_tag: int | None
    tail_tag: int | None
    penalty: float
    d_search_mm: float  # gaps beyond ±d_search are ignored: twice the penetration at which the run stops


def contact_tags(site, spheres: int) -> tuple:
    """(head-side surface tag, tail-side surface tag) of a contact site; None for a rigid plane."""
    left = tags.tail_patch(site.left) if site.left >= 0 else (tags.HEAD_WALL_CONTACT if site.kind == "elastic" else None)
    right = tags.head_patch(site.right) if site.right < spheres else (tags.TAIL_WALL_CONTACT if site.kind == "elastic" else None)
    return left, right


class PenaltyContact:
    """All contacts of a chain: setup once, then :meth:`compute` every step."""

    def __init__(self, fem_mesh, layout, problem):
        self.spheres = problem.spheres
        self.axisymmetric = fem_mesh.axisymmetric
        sites = fem_mesh.contacts
        active = [k for k, s in enumerate(sites) if s.kind != "none"]
        surface_tags = sorted({t for k in active for t in contact_tags(sites[k], self.spheres) if t is not None})
        ids = [layout.tag_node_ids(fem_mesh, t) for t in surface_tags]
        patch_ids = np.unique(np.concatenate(ids)) if ids else np.zeros(0, dtype=np.int64)
        self.exchange = PatchExchange(layout, patch_ids, fem_mesh.mesh.comm)
        self.surfaces = {t: self._surface(fem_mesh, layout, t, problem) for t in surface_tags}
        E = problem.material.youngs_GPa
        self.contacts = []
        for k in active:
            s = sites[k]
            self.contacts.append(ActiveContact(k, s.kind, s.left, s.right, *contact_tags(s, self.spheres),
                                               problem.penalty_factor * E / s.h_mm,
                                               2.0 * problem.max_penetration_fraction * _hertz_overlap(problem, s)))
        self._build_passes(problem)
        bs = layout.bs
        self.x = np.zeros((self.exchange.size, bs))
        self.u = np.zeros((self.exchange.size, bs))
        self.force = np.zeros((self.exchange.size, bs))
        self.stats = np.zeros((len(self.contacts), ck.N_STATS))
        self.comm = fem_mesh.mesh.comm
        passes = len(self.kinds)
        # pass q is computed by rank q mod size; a sum over the ranks completes forces and stats
        self.mine = (np.arange(passes) % self.comm.size) == self.comm.rank
        self.pass_stats = np.zeros((passes, ck.N_STATS))
        self._reduce = np.zeros(self.force.size + self.pass_stats.size)
        # search grids kept between steps, rebuilt when a patch node has moved more than skin/2
        self.skin = float(self.d_search.max()) if passes else 0.0
        self.x_build = np.full_like(self.x, np.inf)
        self.edge = free_boundary_nodes(self.exchange.coords, self.kinds, self.facet_ptr, self.facets,
                                        _mirrored_axes(fem_mesh.dim, problem.mesh.symmetry))
        self.grids = None
        self.rebuilds = 0
        self._request = None
        # the body of each patch node, to name it when the state goes bad (check_state)
        self.patch_body = self.exchange.gather_rows(np.repeat(layout.body[:, None].astype(float), bs, axis=1))[:, 0]

    # ---- setup ----
    def _surface(self, fem_mesh, layout, tag, problem) -> Surface:
        comm = fem_mesh.mesh.comm
        local = layout.node_id[layout.facet_nodes(fem_mesh, tag)]
        rows = np.concatenate(comm.allgather(local)) if comm.size > 1 else local
        _, first = np.unique(np.sort(rows, axis=1), axis=0, return_index=True)
        rows = rows[np.sort(first)]
        facets = np.searchsorted(self.exchange.ids, rows).astype(np.int64)
        x = self.exchange.coords
        interior = _body_interior(tag, problem, fem_mesh)
        facets = _orient_outward(x, facets, interior)
        nodes = np.unique(facets)
        areas = tributary_areas(x, facets, nodes, axisymmetric=fem_mesh.axisymmetric)
        return Surface(facets, nodes.astype(np.int64), areas)

    def _build_passes(self, problem):
        kinds, contact_of, eps, d_search, sign, plane_z, plane_normal = [], [], [], [], [], [], []
        slaves, areas, facet_blocks = [], [], []
        self._passes = []  # (slave, master or None, weight, penalty) per pass
        for c, contact in enumerate(self.contacts):
            site_left, site_right = contact.head_tag, contact.tail_tag
            if contact.kind == "rigid":
                head = contact.left < 0
                surf = self.surfaces[site_right if head else site_left]
                kinds.append(ck.PASS_PLANE)
                plane_z.append(0.0 if head else problem.length_mm)
                plane_normal.append(1.0 if head else -1.0)
                sign.append(1.0 if head else -1.0)
                passes = [(surf, None, 1.0)]
            else:
                a, b = self.surfaces[site_left], self.surfaces[site_right]
                passes = [(a, b, 0.5), (b, a, 0.5)]
                kinds += [ck.PASS_FACET, ck.PASS_FACET]
                plane_z += [0.0, 0.0]
                plane_normal += [0.0, 0.0]
                sign += [-1.0, 1.0]  # first pass: slave on the head side
            for slave, master, weight in passes:
                contact_of.append(c)
                eps.append(weight * contact.penalty)
                d_search.append(contact.d_search_mm)
                slaves.append(slave.nodes)
                areas.append(slave.areas)
                facet_blocks.append(master.facets if master is not None else np.zeros((0, self.exchange.bs), np.int64))
                self._passes.append((slave, master, weight, contact.penalty))
        self.spring = self._springs(self.exchange.coords, areas)
        bs = self.exchange.bs
        self.kinds = np.array(kinds, dtype=np.int64)
        self.contact_of = np.array(contact_of, dtype=np.int64)
        self.eps = np.array(eps, dtype=float)
        self.d_search = np.array(d_search, dtype=float)
        self.sign = np.array(sign, dtype=float)
        self.plane_z = np.array(plane_z, dtype=float)
        self.plane_normal = np.array(plane_normal, dtype=float)
        self.slave_ptr = np.concatenate(([0], np.cumsum([len(s) for s in slaves]))).astype(np.int64)
        self.slave_nodes = np.concatenate(slaves).astype(np.int64) if slaves else np.zeros(0, np.int64)
        self.slave_area = np.concatenate(areas) if areas else np.zeros(0)
        self.facet_ptr = np.concatenate(([0], np.cumsum([len(f) for f in facet_blocks]))).astype(np.int64)
        self.facets = np.concatenate(facet_blocks).astype(np.int64) if facet_blocks else np.zeros((0, bs), np.int64)
        # frictionless until an effect gives the rigid planes a Coulomb μ (fem/friction.py): no stick state
        self.mu = np.zeros(len(self.kinds))
        self.anchor = np.zeros((0, bs))
        self.stuck = np.zeros(0, dtype=np.bool_)
        self.friction_work_J = 0.0
        self.friction = False

    def set_wall_friction(self, mu: float) -> None:
        """Coulomb friction μ on the rigid-plane passes (:func:`fem.contact_kernels.node_plane_friction_pass`,
        each slave node's stick point), its dissipated work summed into ``friction_work_J``."""
        self.mu = np.where(self.kinds == ck.PASS_PLANE, mu, 0.0)
        self.anchor = np.zeros((len(self.slave_nodes), self.exchange.bs))
        self.stuck = np.zeros(len(self.slave_nodes), dtype=np.bool_)
        self.friction = bool(np.any(self.mu > 0.0))

    # ---- every step ----
    def compute(self, u: np.ndarray) -> None:
        """Gather the patch displacements, compute this rank's passes, sum over the ranks (collective)."""
        self.start(u)
        self.finish()

    def start(self, u: np.ndarray) -> None:
        """Gather (collective) and compute this rank's passes; in parallel the sum over the ranks is
        started (non-blocking) so that the caller can compute K·u meanwhile, then call :meth:`finish`."""
        self.exchange.gather(u, self.u)
        np.add(self.exchange.coords, self.u, out=self.x)
        if self.grids is None or ck.moved_beyond(self.x, self.x_build, 0.5 * self.skin):  # (NaN: True)
            self.check_state()
            self.grids = ck.build_grids(self.x, self.kinds, self.facet_ptr, self.facets, self.d_search, self.skin)
            self.x_build[:] = self.x
            self.rebuilds += 1
        ck.contact_forces(self.x, self.kinds, self.mine, self.eps, self.d_search, self.sign, self.plane_z,
                          self.plane_normal, self.slave_ptr, self.slave_nodes, self.slave_area, self.facet_ptr,
                          self.facets, self.grids, self.edge, self.force, self.pass_stats, self.mu, self.anchor,
                          self.stuck)
        self._request = None
        if self.comm.size > 1:
            n = self.force.size
            buffer = self._reduce
            buffer[:n] = self.force.ravel()
            buffer[n:] = self.pass_stats.ravel()
            self._request = self.comm.Iallreduce(MPI_IN_PLACE(), buffer)

    def check_state(self) -> None:
        """Raise :class:`fem.integrator.BadState` unless every patch node is finite and no contact facet has
        collapsed to a point (zero length or area): the search grids (:func:`fem.contact_kernels.build_grids`)
        are sized from these coordinates, and a NaN there gave "negative dimensions" instead of a stop.
        Run before each rebuild of the grids; a non-finite node always causes one (``moved_beyond``)."""
        bad = np.flatnonzero(~np.isfinite(self.x).all(axis=1))
        if len(bad):
            raise BadState("NaN", sphere=self._sphere(bad[0]),
                           detail=f"{len(bad)} contact-surface node(s) with a non-finite position")
        p = self.x[self.facets]
        if len(p) and p.shape[1] == 2:
            size = np.linalg.norm(p[:, 1] - p[:, 0], axis=1)
        elif len(p):
            size = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
        else:
            size = np.ones(0)
        collapsed = np.flatnonzero(~(size > 0.0))
        if len(collapsed):
            raise BadState("inverted element", sphere=self._sphere(self.facets[collapsed[0], 0]),
                           detail=f"{len(collapsed)} contact facet(s) collapsed to a point")

    def _sphere(self, patch_node: int) -> int | None:
        body = int(self.patch_body[patch_node])
        return body if 0 <= body < self.spheres else None

    def finish(self) -> None:
        """Complete the sum over the ranks and the per-contact stats."""
        if self._request is not None:
            self._request.Wait()
            n = self.force.size
            self.force.ravel()[:] = self._reduce[:n]
            self.pass_stats.ravel()[:] = self._reduce[n:]
            self._request = None
        ck.contact_stats(self.pass_stats, self.contact_of, self.stats)
        if self.friction:  # (summed over the ranks already)
            self.friction_work_J += float(self.stats[:, ck.STAT_FRICTION].sum())

    def _springs(self, x, areas) -> list:
        """(nodes, k) per slave and master role for the stable step, at positions x with slave areas."""
        springs = []
        for (slave, master, weight, penalty), area in zip(self._passes, areas):
            # the node's spring: ε A (its own share, ×2 for a deformable opponent moving against it)
            springs.append((slave.nodes, (1.0 if master is None else 2.0) * penalty * area))
            if master is not None:  # and what the master nodes receive from the slaves facing them
                springs.append(master_springs(x, slave.nodes, weight * penalty * area, master.facets))
        return springs

    def follow_deformation(self) -> None:
        """Slave areas (and the stable step's springs) of the surfaces as deformed at the last
        :meth:`compute`: the penalty then stays ε per unit of *current* area, so the penetration
        p/ε does not grow as a flattening face spreads (a copper pancake's rim spreads its
        reference area by > 10×; with reference areas a 500 m/s pair penetrated 0.26 mm at 3.3 µs).
        Finite-strain runs call it once per sample interval (fem/run.py)."""
        areas = [tributary_areas(self.x, slave.facets, slave.nodes, axisymmetric=self.axisymmetric)
                 for slave, _, _, _ in self._passes]
        if areas:
            self.slave_area[:] = np.concatenate(areas)
        self.spring = self._springs(self.x, areas)

    def node_springs(self) -> tuple:
        """(canonical patch nodes, spring stiffness kN/mm) of every slave role, for the stable step."""
        if not self.spring:
            return np.zeros(0, np.int64), np.zeros(0)
        return np.concatenate([s[0] for s in self.spring]), np.concatenate([s[1] for s in self.spring])


def _mirrored_axes(dim: int, symmetry: str) -> tuple:
    """The transverse axes whose plane through 0 the model mirrors: 2-D the axis or mirror line x = 0 (both
    geometries); 3-D y = 0 for a half, x = 0 and y = 0 for a quarter (meshes/geometry.py)."""
    if dim == 2:
        return (0,)
    return {"half": (1,), "quarter": (0, 1)}.get(str(symmetry), ())


def free_boundary_nodes(x_ref: np.ndarray, kinds, facet_ptr, facets, mirrored: tuple) -> np.ndarray:
    """(n_patch,) True on the nodes where a master surface of a facet pass ends (:func:`fem.contact_kernels.
    free_boundary`), except on the axis and mirror planes ``mirrored`` (reference coordinate 0 there, to 1e-9 of the
    patch's extent), where the surface goes on by symmetry."""
    edge = np.zeros(len(x_ref), dtype=np.bool_)
    for q in range(len(kinds)):
        if kinds[q] == ck.PASS_FACET and facet_ptr[q + 1] > facet_ptr[q]:
            ck.free_boundary(facets[facet_ptr[q]:facet_ptr[q + 1]], edge)
    scale = float(np.max(np.abs(x_ref))) if len(x_ref) else 0.0
    for axis in mirrored:
        edge &= ~(np.abs(x_ref[:, axis]) <= 1e-9 * scale)
    return edge


def master_springs(x: np.ndarray, slave_nodes: np.ndarray, slave_springs: np.ndarray, facets: np.ndarray) -> tuple:
    """(master nodes, spring bound kN/mm) of a node-to-segment pass, for the stable step.

    A slave s with spring k_s = ε_pass A_s projecting at ξ_s on facet f pulls each node j of f
    with k_s N_j(ξ_s) and couples it to s and to f's other nodes: the Gershgorin bound of node
    j's row of M⁻¹K is 2 Σ_s k_s N_j(ξ_s) / m_j. The projections are those of the initial
    geometry across the axis (r in 2-D, (x, y) in 3-D; the patches face each other at the
    poles), each slave on the facet nearest it with its shape values clipped to [0, 1]. This
    matters on the axis of an axisymmetric model, where a pole node's own tributary area and
    mass (∝ r) are tiny but it is master to slaves of ordinary area.
    """
    from scipy.spatial import cKDTree

    if len(facets) == 0 or len(slave_nodes) == 0:
        return np.zeros(0, np.int64), np.zeros(0)
    transverse = x[:, :1] if x.shape[1] == 2 else x[:, :2]
    p = transverse[facets]                      # (facets, nodes per facet, dims)
    tree = cKDTree(p.mean(axis=1))
    q = transverse[slave_nodes]
    _, near = tree.query(q, k=min(4, len(facets)))
    near = near.reshape(len(q), -1)
    best_shape = np.full((len(q), facets.shape[1]), -np.inf)
    best_facet = np.zeros(len(q), np.int64)
    for c in range(near.shape[1]):
        f = near[:, c]
        shape = _shape_values(p[f], q)
        better = shape.min(axis=1) > best_shape.min(axis=1)
        best_shape[better], best_facet[better] = shape[better], f[better]
    shape = np.clip(best_shape, 0.0, 1.0)
    shape /= shape.sum(axis=1, keepdims=True)
    nodes = facets[best_facet].ravel()
    return nodes.astype(np.int64), (2.0 * slave_springs[:, None] * shape).ravel()


def _shape_values(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Linear shape values at points q (n, d) of the facets p (n, d + 1, d), projected across the axis."""
    if p.shape[2] == 1:  # a segment in r
        length = p[:, 1, 0] - p[:, 0, 0]
        t = (q[:, 0] - p[:, 0, 0]) / np.where(np.abs(length) > 0, length, 1.0)
        return np.stack([1.0 - t, t], axis=1)
    a, b, c = p[:, 0], p[:, 1], p[:, 2]
    det = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])
    det = np.where(np.abs(det) > 0, det, 1.0)
    l1 = ((q[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (q[:, 1] - a[:, 1])) / det
    l2 = ((b[:, 0] - a[:, 0]) * (q[:, 1] - a[:, 1]) - (q[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])) / det
    return np.stack([1.0 - l1 - l2, l1, l2], axis=1)


def MPI_IN_PLACE():
    from mpi4py import MPI

    return MPI.IN_PLACE


def _hertz_overlap(problem, site) -> float:
    """The overlap scale of a contact site, mm: its Hertz δ_max for spheres (:func:`overlap_scale_mm`)."""
    return overlap_scale_mm(problem.body, problem, site)


@singledispatch
def overlap_scale_mm(body, problem, site) -> float:
    raise TypeError(f"no contact overlap scale for a {type(body).__name__}")


@overlap_scale_mm.register
def _(body: SphereChain, problem, site) -> float:
    """Hertz δ_max of a contact at the larger of the impact speed v0 and the approaching sphere's
    hard-sphere cascade speed (:func:`taperchain.model.chain.cascade_speeds`), mm.

    The cascade grows along a simple tapered chain (v0 alone made the 10-grain default stop on
    its last pair); in a decorated chain it collapses after each interstitial grain, below the
    speed the large grains really reach by repeated collisions, hence the larger of the two.
    """
    speeds = cascade_speeds(problem.masses_mg, problem.velocity_mm_us)
    v = problem.velocity_mm_us if site.left < 0 else max(problem.velocity_mm_us, float(speeds[site.left]))
    if problem.plane_strain:  # disks: the line contact's approach (taperchain.model.line_contact)
        from taperchain.model import line_contact

        if site.kind == "pair":
            return line_contact.disk_pair(problem.material, problem.radii_mm[site.left],
                                          problem.radii_mm[site.right], v).delta_max_mm
        radius = problem.radii_mm[site.right if site.left < 0 else site.left]
        return line_contact.disk_on_wall(problem.material, radius, v, wall=site.kind,
                                         wall_size_mm=problem.mesh.wall_size_mm or 2.0 * radius).delta_max_mm
    if site.kind == "pair":
        return sphere_pair(problem.material, body.radii_mm[site.left], body.radii_mm[site.right], v).delta_max_mm
    radius = body.radii_mm[site.right if site.left < 0 else site.left]
    return sphere_on_wall(problem.material, radius, v, wall=site.kind).delta_max_mm


@overlap_scale_mm.register
def _(body: Rod, problem, site) -> float:
    """A rod's flat face on a plane has no Hertz overlap: its scale is the element size at the face, so the
    run stops when the face penetrates the wall by max_penetration_fraction of a cell."""
    return site.h_mm


def hertz_overlaps_mm(problem, sites) -> list:
    """Hertz δ_max of every resolved (non-free) contact site, in order."""
    return [_hertz_overlap(problem, s) for s in sites if s.kind != "none"]


def _body_interior(tag, problem, fem_mesh) -> np.ndarray:
    """A point inside the body a surface tag belongs to (sphere centre, or inside a wall block)."""
    point = np.zeros(fem_mesh.dim)
    if tag == tags.HEAD_WALL_CONTACT:
        point[-1] = -0.5 * fem_mesh.wall_size_mm[0]
    elif tag == tags.TAIL_WALL_CONTACT:
        point[-1] = problem.length_mm + 0.5 * fem_mesh.wall_size_mm[1]
    else:
        point[-1] = problem.centres_mm[(tag - tags.PATCH_OFFSET) // 3]
    return point


def _orient_outward(x, facets, interior) -> np.ndarray:
    """Reorder each facet so that the normal of :mod:`fem.contact_kernels` points away from ``interior``."""
    facets = facets.copy()
    bs = x.shape[1]
    p = x[facets]  # (n, bs, bs)
    centre = p.mean(axis=1)
    if bs == 2:
        t = p[:, 1] - p[:, 0]
        n = np.stack([t[:, 1], -t[:, 0]], axis=1)
    else:
        n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    flip = np.einsum("ij,ij->i", n, centre - interior) < 0
    swap = [1, 0] if bs == 2 else [0, 2, 1]
    facets[flip] = facets[flip][:, swap]
    return facets


def tributary_areas(x, facets, nodes, *, axisymmetric: bool) -> np.ndarray:
    """A_s = Σ_facets ∫ φ_s w ds per node (2-D: w = 2πr, exact for straight segments; 3-D: area/3)."""
    area = np.zeros(len(x))
    p = x[facets]
    if x.shape[1] == 2:
        length = np.linalg.norm(p[:, 1] - p[:, 0], axis=1)
        r0, r1 = p[:, 0, 0], p[:, 1, 0]
        if axisymmetric:
            w0, w1 = 2 * np.pi * length * (2 * r0 + r1) / 6, 2 * np.pi * length * (r0 + 2 * r1) / 6
        else:
            w0 = w1 = 0.5 * length
        np.add.at(area, facets[:, 0], w0)
        np.add.at(area, facets[:, 1], w1)
    else:
        tri = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
        for k in range(3):
            np.add.at(area, facets[:, k], tri / 3.0)
    return area[nodes]
