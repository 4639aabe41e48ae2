"""Compiled penalty-contact kernels: node-to-facet and node-on-plane, on the deformed patches.

Gap of slave node s against the master surface: the signed distance to its
closest point q on the master facets (2-D segments, 3-D triangles; facets are
stored so that their normal n — 2-D n = (t_y, −t_x)/|t|, t = p₂ − p₁; 3-D
n = (p₂ − p₁)×(p₃ − p₁)/|…| — points out of the body)::

    q = Σ_k N_k p_k  closest point of the nearest facet (N ≥ 0: clamped (1 − ξ, ξ) or barycentric)
    g = ∓|x_s − q|   negative when x_s lies behind that facet's plane, (x_s − p₁)·n < 0

The closest point, not the foot point on the facet's plane, is what keeps g
continuous where the nearest facet changes (a foot-point rule jumps at the
edges of slightly concave deformed patches, and those jumps made grazing
re-contacts chaotic: a serial and a parallel run parted by 1e-5 within 5 µs).
Penetration g < 0 gives the penalty force and energy (ε kN/mm³, A_s the slave
node's tributary area, mm², m = (q − x_s)/|q − x_s| the outward direction, = n
inside a facet)::

    p = ε A_s (−g),   f_s = +p m,   f_k = −N_k p m,   W = ½ ε A_s g²

Σ f = 0: every pass conserves linear momentum exactly (action = reaction), and
with A_s fixed f = −∂W/∂x (the closest-point distance has gradient m). Node on a
rigid plane (point z₀, normal ±z): g = ±(z_s − z₀), f_s = ε A_s (−g) n, the wall
takes the reaction.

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
#: Transverse search margin: d_search × (|n_t| + this), n_t the facet normal's transverse part
#: (the closest point of a point within d_search lies within that of its facet's box).
TILT_MARGIN = 0.25
#: Bins per transverse axis, at most.
MAX_BINS = 256
PASS_FACET, PASS_PLANE = 0, 1


@numba.njit(cache=True, inline="always")
def _facet_box(x, facets, frames, f, d_search, box):
    """Box of the points whose foot point can fall on facet f with |g| < d_search:
    box = (x0, x1, y0, y1, z0, z1) (2-D: y = 0, z = x[1]). Transversally the facet's box grows by
    d_search·(|n_t| + TILT_MARGIN) (n_t: the normal's transverse part), axially by d_search."""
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
    if bs == 3:
        tilt = np.sqrt(frames[f, 0] ** 2 + frames[f, 1] ** 2)
    else:
        tilt = abs(frames[f, 0])
    margin = d_search * min(tilt + TILT_MARGIN, 1.0)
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
    """Per facet (n_f, 12): outward unit normal (0:bs); 2-D t/|t|² (3:5); 3-D the edges
    e₁ = p₂ − p₁, e₂ = p₃ − p₁ (3:9) (9:12 unused)."""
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


@numba.njit(cache=True, inline="always")
def _closest(x, facets, frames, f, xs, out_w):
    """Distance from xs to facet f, the closest point's shape weights in out_w (≥ 0, sum 1).
    Returns (distance, side) with side = (xs − p₁)·n (negative behind the facet's plane)."""
    bs = x.shape[1]
    a, b = facets[f, 0], facets[f, 1]
    if bs == 2:
        t0, t1 = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1]
        d0, d1 = xs[0] - x[a, 0], xs[1] - x[a, 1]
        xi = min(max(d0 * frames[f, 3] + d1 * frames[f, 4], 0.0), 1.0)
        out_w[0], out_w[1] = 1.0 - xi, xi
        r0, r1 = d0 - xi * t0, d1 - xi * t1
        return np.sqrt(r0 * r0 + r1 * r1), d0 * frames[f, 0] + d1 * frames[f, 1]
    c = facets[f, 2]
    # Ericson, Real-Time Collision Detection (2005), §5.1.5: closest point on triangle abc to p
    ab0, ab1, ab2 = frames[f, 3], frames[f, 4], frames[f, 5]
    ac0, ac1, ac2 = frames[f, 6], frames[f, 7], frames[f, 8]
    ap0, ap1, ap2 = xs[0] - x[a, 0], xs[1] - x[a, 1], xs[2] - x[a, 2]
    side = ap0 * frames[f, 0] + ap1 * frames[f, 1] + ap2 * frames[f, 2]
    d1 = ab0 * ap0 + ab1 * ap1 + ab2 * ap2
    d2 = ac0 * ap0 + ac1 * ap1 + ac2 * ap2
    if d1 <= 0.0 and d2 <= 0.0:
        u, v = 0.0, 0.0
    else:
        bp0, bp1, bp2 = xs[0] - x[b, 0], xs[1] - x[b, 1], xs[2] - x[b, 2]
        d3 = ab0 * bp0 + ab1 * bp1 + ab2 * bp2
        d4 = ac0 * bp0 + ac1 * bp1 + ac2 * bp2
        cp0, cp1, cp2 = xs[0] - x[c, 0], xs[1] - x[c, 1], xs[2] - x[c, 2]
        d5 = ab0 * cp0 + ab1 * cp1 + ab2 * cp2
        d6 = ac0 * cp0 + ac1 * cp1 + ac2 * cp2
        vc = d1 * d4 - d3 * d2
        vb = d5 * d2 - d1 * d6
        va = d3 * d6 - d5 * d4
        if d3 >= 0.0 and d4 <= d3:
            u, v = 1.0, 0.0
        elif d6 >= 0.0 and d5 <= d6:
            u, v = 0.0, 1.0
        elif vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
            u, v = d1 / (d1 - d3), 0.0
        elif vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
            u, v = 0.0, d2 / (d2 - d6)
        elif va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
            v = (d4 - d3) / ((d4 - d3) + (d5 - d6))
            u = 1.0 - v
        else:
            denom = 1.0 / (va + vb + vc)
            u, v = vb * denom, vc * denom
    out_w[0], out_w[1], out_w[2] = 1.0 - u - v, u, v
    r0 = ap0 - u * ab0 - v * ac0
    r1 = ap1 - u * ab1 - v * ac1
    r2 = ap2 - u * ab2 - v * ac2
    return np.sqrt(r0 * r0 + r1 * r1 + r2 * r2), side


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
        best_d = 1e300
        best_side = 0.0
        best_f = -1
        for m in range(counts[b], counts[b + 1]):
            f = members[m]
            if xs[0] < boxes[f, 0] or xs[0] > boxes[f, 1]:
                continue
            if bs == 3 and (xs[1] < boxes[f, 2] or xs[1] > boxes[f, 3]):
                continue
            if xs[bs - 1] < boxes[f, 4] or xs[bs - 1] > boxes[f, 5]:
                continue
            dist, side = _closest(x, facets, frames, f, xs, w)
            if dist < best_d:
                best_d, best_side, best_f = dist, side, f
                for a in range(bs):
                    best_w[a] = w[a]
        if best_f < 0 or best_side >= 0.0 or best_d >= d_search or best_d == 0.0:
            continue
        best_g = -best_d
        for c in range(bs):  # outward direction m = (q − x_s)/|q − x_s|
            q = 0.0
            for a in range(bs):
                q += best_w[a] * x[facets[best_f, a], c]
            best_n[c] = (q - xs[c]) / best_d
        p = eps * slave_area[k] * (-best_g)
        for c in range(bs):
            force[s, c] += p * best_n[c]
        for a in range(bs):
            node = facets[best_f, a]
            for c in range(bs):
                force[node, c] -= p * best_w[a] * best_n[c]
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
