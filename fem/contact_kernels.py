"""Compiled penalty-contact kernels: node-to-facet and node-on-plane, on the deformed patches.

Gap of slave node s against a master facet with outward unit normal n
(2-D segment p₁→p₂: n = (t_y, −t_x)/|t|, t = p₂ − p₁; 3-D triangle:
n = (p₂ − p₁)×(p₃ − p₁)/|…|, facets stored so that n points out of the body)::

    g = (x_s − p₁)·n,    foot point p = Σ_k N_k p_k  (N: the segment's (1 − ξ, ξ) or barycentric)

Among the facets whose foot point lies inside (tolerance ``INSIDE_TOL``) and
with |g| < d_search, the one with the largest g is taken (for a point inside a
convex body that is the nearest face). Penetration g < 0 gives the penalty force
and energy (ε kN/mm³, A_s the slave node's tributary area, mm²)::

    p = ε A_s (−g),   f_s = +p n,   f_k = −N_k p n,   W = ½ ε A_s g²

Σ f = 0: every pass conserves linear momentum exactly (action = reaction).
The normal is treated as fixed when differentiating W (the neglected terms
are O(g/h) of the contact energy). Node on a rigid plane (point z₀, normal ±z):
g = ±(z_s − z₀), f_s = ε A_s (−g) n, the wall takes the reaction.

The search is bucketed: every master facet's transverse bounding box (x in
2-D, (x, y) in 3-D, inflated by d_search) is binned on a uniform grid (bins
of the mean facet size) built from the current coordinates each step; a slave
node tests only the facets of its bin whose inflated box, axial extent
included, holds it, so a pass costs O(slave nodes + facets).

In parallel each rank runs a share of the passes (round-robin, independent of
the partition) and a sum over the ranks completes forces and statistics.

Per-contact statistics (:func:`contact_stats`, columns of ``stats``):
STAT_FORCE force transmitted in +z across the contact (on its tail side), kN;
STAT_ENERGY penalty energy, J; STAT_PENETRATION largest −g, mm; STAT_ACTIVE active slave nodes.
"""
from __future__ import annotations

import numba
import numpy as np

STAT_FORCE, STAT_ENERGY, STAT_PENETRATION, STAT_ACTIVE = 0, 1, 2, 3
N_STATS = 4
#: A foot point counts as inside a facet down to this (negative) shape-function value.
INSIDE_TOL = 0.05
#: Bins per transverse axis, at most.
MAX_BINS = 256
PASS_FACET, PASS_PLANE = 0, 1


@numba.njit(cache=True, inline="always")
def _facet_box(x, facets, frames, f, d_search, box):
    """Box of the points whose foot point can fall on facet f with |g| < d_search:
    box = (x0, x1, y0, y1, z0, z1) (2-D: y = 0, z = x[1]). Transversally the facet's box grows by
    d_search·|n_t| (n_t: the normal's transverse part) + 2·INSIDE_TOL·its size, axially by d_search."""
    bs = x.shape[1]
    box[0] = box[2] = box[4] = 1e300
    box[1] = box[3] = box[5] = -1e300
    for k in range(bs):
        p = facets[f, k]
        box[0] = min(box[0], x[p, 0])
        box[1] = max(box[1], x[p, 0])
        box[4] = min(box[4], x[p, bs - 1])
        box[5] = max(box[5], x[p, bs - 1])
        if bs == 3:
            box[2] = min(box[2], x[p, 1])
            box[3] = max(box[3], x[p, 1])
    size = max(box[1] - box[0], box[5] - box[4])
    if bs == 3:
        size = max(size, box[3] - box[2])
        tilt = np.sqrt(frames[f, 0] ** 2 + frames[f, 1] ** 2)
    else:
        tilt = abs(frames[f, 0])
    margin = d_search * tilt + 2.0 * INSIDE_TOL * size
    box[0] -= margin
    box[1] += margin
    box[4] -= d_search
    box[5] += d_search
    if bs == 3:
        box[2] -= margin
        box[3] += margin
    else:
        box[2] = 0.0
        box[3] = 0.0
    return margin


@numba.njit(cache=True)
def facet_frames(x, facets, frames):
    """Per facet (n_f, 12): outward unit normal (0:3), and for 3-D the edges e₁, e₂ (3:9) and the
    inverse Gram matrix entries (9:12) that give the barycentric coordinates of a foot point."""
    bs = x.shape[1]
    for f in range(facets.shape[0]):
        a, b = facets[f, 0], facets[f, 1]
        if bs == 2:
            t0, t1 = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1]
            length2 = t0 * t0 + t1 * t1
            length = np.sqrt(length2)
            frames[f, 0], frames[f, 1] = t1 / length, -t0 / length
            frames[f, 3], frames[f, 4] = t0 / length2, t1 / length2
            continue
        c = facets[f, 2]
        e10, e11, e12 = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1], x[b, 2] - x[a, 2]
        e20, e21, e22 = x[c, 0] - x[a, 0], x[c, 1] - x[a, 1], x[c, 2] - x[a, 2]
        c0 = e11 * e22 - e12 * e21
        c1 = e12 * e20 - e10 * e22
        c2 = e10 * e21 - e11 * e20
        area2 = np.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
        frames[f, 0], frames[f, 1], frames[f, 2] = c0 / area2, c1 / area2, c2 / area2
        frames[f, 3], frames[f, 4], frames[f, 5] = e10, e11, e12
        frames[f, 6], frames[f, 7], frames[f, 8] = e20, e21, e22
        a11 = e10 * e10 + e11 * e11 + e12 * e12
        a12 = e10 * e20 + e11 * e21 + e12 * e22
        a22 = e20 * e20 + e21 * e21 + e22 * e22
        det = a11 * a22 - a12 * a12
        frames[f, 9], frames[f, 10], frames[f, 11] = a22 / det, -a12 / det, a11 / det


@numba.njit(cache=True, inline="always")
def _project(x, facets, frames, f, xs, d_search, out_w):
    """Gap g of point xs on facet f (normal in frames[f, :bs]); fills the shape weights out_w.
    Returns 1e300 when |g| ≥ d_search (weights then not computed)."""
    bs = x.shape[1]
    a = facets[f, 0]
    if bs == 2:
        d0, d1 = xs[0] - x[a, 0], xs[1] - x[a, 1]
        g = d0 * frames[f, 0] + d1 * frames[f, 1]
        if g <= -d_search or g >= d_search:
            return 1e300
        xi = d0 * frames[f, 3] + d1 * frames[f, 4]
        out_w[0], out_w[1] = 1.0 - xi, xi
        return g
    d0, d1, d2 = xs[0] - x[a, 0], xs[1] - x[a, 1], xs[2] - x[a, 2]
    n0, n1, n2 = frames[f, 0], frames[f, 1], frames[f, 2]
    g = d0 * n0 + d1 * n1 + d2 * n2
    if g <= -d_search or g >= d_search:
        return 1e300
    b1 = d0 * frames[f, 3] + d1 * frames[f, 4] + d2 * frames[f, 5]  # (d − g n)·e = d·e (n ⟂ e)
    b2 = d0 * frames[f, 6] + d1 * frames[f, 7] + d2 * frames[f, 8]
    beta = frames[f, 9] * b1 + frames[f, 10] * b2
    gamma = frames[f, 10] * b1 + frames[f, 11] * b2
    out_w[0], out_w[1], out_w[2] = 1.0 - beta - gamma, beta, gamma
    return g


@numba.njit(cache=True)
def node_facet_pass(x, slave_nodes, slave_area, facets, eps, d_search, force, stats_row, sign):
    """One node-to-facet pass; adds forces to ``force`` (n_patch, bs); accumulates stats_row."""
    bs = x.shape[1]
    nf = facets.shape[0]
    if nf == 0 or len(slave_nodes) == 0:
        return
    frames = np.empty((nf, 12))
    facet_frames(x, facets, frames)
    boxes = np.empty((nf, 6))
    box = np.empty(6)
    gx0, gx1, gy0, gy1 = 1e300, -1e300, 1e300, -1e300
    extent = 0.0
    for f in range(nf):
        margin = _facet_box(x, facets, frames, f, d_search, box)
        for k in range(6):
            boxes[f, k] = box[k]
        gx0, gx1 = min(gx0, box[0]), max(gx1, box[1])
        gy0, gy1 = min(gy0, box[2]), max(gy1, box[3])
        extent += box[1] - box[0] - 2.0 * margin
    cell = max(0.5 * extent / nf, 1e-9)
    nx = min(int((gx1 - gx0) / cell) + 1, MAX_BINS)
    ny = min(int((gy1 - gy0) / cell) + 1, MAX_BINS) if bs == 3 else 1
    cx = (gx1 - gx0) / nx + 1e-300
    cy = (gy1 - gy0) / ny + 1e-300
    counts = np.zeros(nx * ny + 1, dtype=np.int64)
    for f in range(nf):
        i0, i1 = int((boxes[f, 0] - gx0) / cx), min(int((boxes[f, 1] - gx0) / cx), nx - 1)
        j0, j1 = (int((boxes[f, 2] - gy0) / cy), min(int((boxes[f, 3] - gy0) / cy), ny - 1)) if bs == 3 else (0, 0)
        for i in range(i0, i1 + 1):
            for j in range(j0, j1 + 1):
                counts[i * ny + j + 1] += 1
    for b in range(nx * ny):
        counts[b + 1] += counts[b]
    fill = counts[:-1].copy()
    members = np.empty(counts[-1], dtype=np.int64)
    for f in range(nf):
        i0, i1 = int((boxes[f, 0] - gx0) / cx), min(int((boxes[f, 1] - gx0) / cx), nx - 1)
        j0, j1 = (int((boxes[f, 2] - gy0) / cy), min(int((boxes[f, 3] - gy0) / cy), ny - 1)) if bs == 3 else (0, 0)
        for i in range(i0, i1 + 1):
            for j in range(j0, j1 + 1):
                members[fill[i * ny + j]] = f
                fill[i * ny + j] += 1
    w = np.empty(bs)
    best_n = np.empty(bs)
    best_w = np.empty(bs)
    xs = np.empty(bs)
    for k in range(len(slave_nodes)):
        s = slave_nodes[k]
        for a in range(bs):
            xs[a] = x[s, a]
        if xs[0] < gx0 or xs[0] > gx1 or (bs == 3 and (xs[1] < gy0 or xs[1] > gy1)):
            continue
        i = min(int((xs[0] - gx0) / cx), nx - 1)
        j = min(int((xs[1] - gy0) / cy), ny - 1) if bs == 3 else 0
        b = i * ny + j
        best_g = 1e300
        best_f = -1
        for m in range(counts[b], counts[b + 1]):
            f = members[m]
            inside = True
            if xs[0] < boxes[f, 0] or xs[0] > boxes[f, 1]:
                continue
            if bs == 3 and (xs[1] < boxes[f, 2] or xs[1] > boxes[f, 3]):
                continue
            if xs[bs - 1] < boxes[f, 4] or xs[bs - 1] > boxes[f, 5]:
                continue
            g = _project(x, facets, frames, f, xs, d_search, w)
            if g == 1e300:
                continue
            for a in range(bs):
                if w[a] < -INSIDE_TOL:
                    inside = False
            if not inside:
                continue
            if best_f < 0 or g > best_g:
                best_g = g
                best_f = f
                for a in range(bs):
                    best_n[a] = frames[f, a]
                    best_w[a] = w[a]
        if best_f < 0 or best_g >= 0.0:
            continue
        total = 0.0
        for a in range(bs):
            best_w[a] = min(max(best_w[a], 0.0), 1.0)
            total += best_w[a]
        p = eps * slave_area[k] * (-best_g)
        for c in range(bs):
            force[s, c] += p * best_n[c]
        for a in range(bs):
            node = facets[best_f, a]
            for c in range(bs):
                force[node, c] -= p * best_w[a] / total * best_n[c]
        stats_row[STAT_FORCE] += sign * p * best_n[bs - 1]
        stats_row[STAT_ENERGY] += 0.5 * eps * slave_area[k] * best_g * best_g
        stats_row[STAT_PENETRATION] = max(stats_row[STAT_PENETRATION], -best_g)
        stats_row[STAT_ACTIVE] += 1.0


@numba.njit(cache=True)
def node_plane_pass(x, slave_nodes, slave_area, z_plane, normal_z, eps, force, stats_row, sign):
    """Slave nodes against the plane z = z_plane with outward normal (0, …, normal_z), normal_z = ±1."""
    bs = x.shape[1]
    for k in range(len(slave_nodes)):
        s = slave_nodes[k]
        g = (x[s, bs - 1] - z_plane) * normal_z
        if g >= 0.0:
            continue
        p = eps * slave_area[k] * (-g)
        force[s, bs - 1] += p * normal_z
        stats_row[STAT_FORCE] += sign * p * normal_z
        stats_row[STAT_ENERGY] += 0.5 * eps * slave_area[k] * g * g
        stats_row[STAT_PENETRATION] = max(stats_row[STAT_PENETRATION], -g)
        stats_row[STAT_ACTIVE] += 1.0


@numba.njit(cache=True)
def contact_forces(x, kinds, mine, eps, d_search, sign, plane_z, plane_normal, slave_ptr, slave_nodes,
                   slave_area, facet_ptr, facets, force, pass_stats):
    """The passes q with mine[q]: force (n_patch, bs) and pass_stats (n_passes, N_STATS) are overwritten
    (zero for the passes of other ranks, so that a sum over the ranks completes both)."""
    force[:] = 0.0
    pass_stats[:] = 0.0
    for q in range(len(kinds)):
        if not mine[q]:
            continue
        s0, s1 = slave_ptr[q], slave_ptr[q + 1]
        row = pass_stats[q]
        if kinds[q] == PASS_FACET:
            node_facet_pass(x, slave_nodes[s0:s1], slave_area[s0:s1], facets[facet_ptr[q]:facet_ptr[q + 1]],
                            eps[q], d_search[q], force, row, sign[q])
        else:
            node_plane_pass(x, slave_nodes[s0:s1], slave_area[s0:s1], plane_z[q], plane_normal[q], eps[q],
                            force, row, sign[q])


@numba.njit(cache=True)
def contact_stats(pass_stats, contact_of, stats):
    """Per-contact stats from the passes: force, energy, active summed; penetration the largest."""
    stats[:] = 0.0
    for q in range(pass_stats.shape[0]):
        c = contact_of[q]
        stats[c, STAT_FORCE] += pass_stats[q, STAT_FORCE]
        stats[c, STAT_ENERGY] += pass_stats[q, STAT_ENERGY]
        stats[c, STAT_ACTIVE] += pass_stats[q, STAT_ACTIVE]
        stats[c, STAT_PENETRATION] = max(stats[c, STAT_PENETRATION], pass_stats[q, STAT_PENETRATION])
