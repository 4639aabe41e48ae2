"""Compiled penalty-contact kernels: node-to-facet and node-on-plane, on the deformed patches.

Gap of slave node s against the master surface: the signed distance to its
closest point q on the master facets (2-D segments, 3-D triangles; facets are
stored so that their normal n — 2-D n = (t_y, −t_x)/|t|, t = p₂ − p₁; 3-D
n = (p₂ − p₁)×(p₃ − p₁)/|…| — points out of the body)::

    q = Σ_k N_k p_k  closest point of the nearest facet (N ≥ 0: clamped (1 − ξ, ξ) or barycentric)
    g = ∓|x_s − q|   negative when x_s lies behind that facet's plane, (x_s − p₁)·n < 0
                     (q on an end or edge of the facet: behind the nodal normal there, (x_s − q)·m < 0)

The closest point, not the foot point on the facet's plane, is what keeps g
continuous where the nearest facet changes (a foot-point rule jumps at the
edges of slightly concave deformed patches, and those jumps made grazing
re-contacts chaotic: a serial and a parallel run parted by 1e-5 within 5 µs).
Where q lies on the free boundary of the master patch (the end of a 2-D polyline, an edge of one
triangle in 3-D) the node is beyond the tagged surface, and g is its signed distance from that facet's
plane, extended (the side test there would flip at a finite |x_s − q|: a jump in g and in the energy).
Penetration g < 0 gives the penalty force and energy (ε kN/mm³, A_s the slave
node's tributary area, mm²) along m, the master's nodal normals (facet-size
weighted averages of the facet normals, current coordinates) interpolated at q
with the shape weights N and normalised::

    p = ε A_s (−g),   f_s = +p m,   f_k = −N_k p m,   W = ½ ε A_s g²

Σ f = 0: every pass conserves linear momentum exactly (action = reaction). The
interpolated normal keeps the force direction continuous where the nearest
facet changes (a facet's own normal, or (q − x_s)/|q − x_s|, turns by the angle
between facets there; in 3-D that made a serial and a 2-rank run part by 1e-8
within 5 µs, now 3e-14 after 14 µs). It differs from −∂W/∂x_s by that angle
(~h/R); the energy balance measures the effect (1e-7). Node on a rigid plane
(point z₀, normal ±z): g = ±(z_s − z₀), f_s = ε A_s (−g) n, the wall takes the
reaction.

The search is bucketed and kept between steps (a Verlet list with a skin):
every master facet's box — transversally (x in 2-D, (x, y) in 3-D) inflated by
d_search·(|n_t| + TILT_MARGIN) + skin, axially by d_search + skin — is binned
on a uniform grid of 0.4 × the mean box size (:func:`build_grids`); a slave node tests
only the facets of its bin whose box holds it, against the current
coordinates. The grids are rebuilt when a patch node has moved more than
skin/2 since they were built, so they stay conservative; a pass then costs
O(slave nodes) per step.

In parallel each rank runs a share of the passes (round-robin, independent of
the partition) and a sum over the ranks completes forces and statistics.

Per-contact statistics (:func:`contact_stats`, columns of ``stats``):
STAT_FORCE force transmitted in +z across the contact (on its tail side), kN;
STAT_ENERGY penalty energy, J; STAT_PENETRATION largest −g, mm; STAT_ACTIVE active slave nodes;
STAT_FRICTION energy dissipated by friction at this evaluation, J (0 without friction); STAT_BEYOND active
slave nodes whose closest point is on the master patch's free boundary (the contact has reached the end of
its tagged patch: beyond it the surfaces are not searched).
"""
from __future__ import annotations

import math

import numba
import numpy as np

STAT_FORCE, STAT_ENERGY, STAT_PENETRATION, STAT_ACTIVE, STAT_FRICTION, STAT_BEYOND = 0, 1, 2, 3, 4, 5
N_STATS = 6
#: Transverse search margin: d_search × (|n_t| + this), n_t the facet normal's transverse part
#: (the closest point of a point within d_search lies within that of its facet's box).
TILT_MARGIN = 0.25
#: Bins per transverse axis, at most.
MAX_BINS = 256
#: Bin size / mean facet box size (smaller bins: fewer facets per bin, more bins per facet;
#: grids are rebuilt rarely, so the slave loop is what counts).
BIN_FRACTION = 0.4
PASS_FACET, PASS_PLANE = 0, 1
#: Columns of the per-pass grid parameters.
G_X0, G_X1, G_Y0, G_Y1, G_CX, G_CY, G_NX, G_NY = range(8)


@numba.njit(cache=True, inline="always")
def _normal(x, facets, f, n):
    """Outward unit normal of facet f (current coordinates) into n."""
    a, b = facets[f, 0], facets[f, 1]
    if x.shape[1] == 2:
        t0, t1 = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1]
        length = np.sqrt(t0 * t0 + t1 * t1)
        n[0], n[1] = t1 / length, -t0 / length
        return
    c = facets[f, 2]
    e10, e11, e12 = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1], x[b, 2] - x[a, 2]
    e20, e21, e22 = x[c, 0] - x[a, 0], x[c, 1] - x[a, 1], x[c, 2] - x[a, 2]
    c0 = e11 * e22 - e12 * e21
    c1 = e12 * e20 - e10 * e22
    c2 = e10 * e21 - e11 * e20
    area2 = np.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
    n[0], n[1], n[2] = c0 / area2, c1 / area2, c2 / area2


@numba.njit(cache=True)
def _facet_box(x, facets, f, d_search, skin, n, box):
    """Box (x0, x1, y0, y1, z0, z1) of the points within d_search of facet f, plus the skin
    (2-D: y = 0, z = x[1])."""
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
    _normal(x, facets, f, n)
    tilt = np.sqrt(n[0] ** 2 + n[1] ** 2) if bs == 3 else abs(n[0])
    margin = d_search * min(tilt + TILT_MARGIN, 1.0) + skin
    box[0] -= margin
    box[1] += margin
    box[4] -= d_search + skin
    box[5] += d_search + skin
    if bs == 3:
        box[2] -= margin
        box[3] += margin
    else:
        box[2] = 0.0
        box[3] = 0.0


@numba.njit(cache=True)
def _bin_range(box, params, bs):
    p = params
    nx, ny = int(p[G_NX]), int(p[G_NY])
    i0, i1 = int((box[0] - p[G_X0]) / p[G_CX]), min(int((box[1] - p[G_X0]) / p[G_CX]), nx - 1)
    if bs == 3:
        j0, j1 = int((box[2] - p[G_Y0]) / p[G_CY]), min(int((box[3] - p[G_Y0]) / p[G_CY]), ny - 1)
    else:
        j0, j1 = 0, 0
    return i0, i1, j0, j1


@numba.njit(cache=True)
def build_grids(x, kinds, facet_ptr, facets, d_search, skin):
    """The bucket grids of every facet pass for the coordinates x (n_patch, bs).

    Returns params (P, 8) (see G_*), bin_ptr (P + 1,) first global bin of each pass,
    bin_start (B + 1,) and members (M,) the facets of each global bin (CSR), bin_z (B, 2) the
    axial range of each bin's boxes, and boxes (F, 6) of every facet.
    """
    bs = x.shape[1]
    passes = len(kinds)
    params = np.zeros((passes, 8))
    boxes = np.zeros((facets.shape[0], 6))
    bin_ptr = np.zeros(passes + 1, dtype=np.int64)
    n = np.empty(bs)
    box = np.empty(6)
    for q in range(passes):
        f0, f1 = facet_ptr[q], facet_ptr[q + 1]
        nb = 0
        if kinds[q] == PASS_FACET and f1 > f0:
            gx0, gx1, gy0, gy1, extent = 1e300, -1e300, 1e300, -1e300, 0.0
            for f in range(f0, f1):
                _facet_box(x, facets, f, d_search[q], skin, n, box)
                for k in range(6):
                    boxes[f, k] = box[k]
                gx0, gx1 = min(gx0, box[0]), max(gx1, box[1])
                gy0, gy1 = min(gy0, box[2]), max(gy1, box[3])
                extent += box[1] - box[0]
            cell = max(BIN_FRACTION * extent / (f1 - f0), 1e-9)
            nx = min(int((gx1 - gx0) / cell) + 1, MAX_BINS)
            ny = min(int((gy1 - gy0) / cell) + 1, MAX_BINS) if bs == 3 else 1
            params[q, G_X0], params[q, G_X1], params[q, G_Y0], params[q, G_Y1] = gx0, gx1, gy0, gy1
            params[q, G_CX], params[q, G_CY] = (gx1 - gx0) / nx + 1e-300, (gy1 - gy0) / ny + 1e-300
            params[q, G_NX], params[q, G_NY] = nx, ny
            nb = nx * ny
        bin_ptr[q + 1] = bin_ptr[q] + nb
    bins = bin_ptr[-1]
    bin_start = np.zeros(bins + 1, dtype=np.int64)
    bin_z = np.empty((bins, 2))
    bin_z[:, 0] = 1e300
    bin_z[:, 1] = -1e300
    for q in range(passes):
        if bin_ptr[q + 1] == bin_ptr[q]:
            continue
        ny = int(params[q, G_NY])
        for f in range(facet_ptr[q], facet_ptr[q + 1]):
            i0, i1, j0, j1 = _bin_range(boxes[f], params[q], bs)
            for i in range(i0, i1 + 1):
                for j in range(j0, j1 + 1):
                    bin_start[bin_ptr[q] + i * ny + j + 1] += 1
    for b in range(bins):
        bin_start[b + 1] += bin_start[b]
    fill = bin_start[:-1].copy()
    members = np.empty(bin_start[-1], dtype=np.int64)
    for q in range(passes):
        if bin_ptr[q + 1] == bin_ptr[q]:
            continue
        ny = int(params[q, G_NY])
        for f in range(facet_ptr[q], facet_ptr[q + 1]):
            i0, i1, j0, j1 = _bin_range(boxes[f], params[q], bs)
            for i in range(i0, i1 + 1):
                for j in range(j0, j1 + 1):
                    b = bin_ptr[q] + i * ny + j
                    members[fill[b]] = f
                    fill[b] += 1
                    bin_z[b, 0] = min(bin_z[b, 0], boxes[f, 4])
                    bin_z[b, 1] = max(bin_z[b, 1], boxes[f, 5])
    return params, bin_ptr, bin_start, members, bin_z, boxes


@numba.njit(cache=True)
def free_boundary(facets, edge):
    """Mark in ``edge`` the nodes on the free boundary of the surface ``facets`` (F, bs): in 2-D the ends of
    the polyline (nodes of one segment), in 3-D the nodes of the edges that belong to one triangle. A tagged
    contact patch ends there; the body's surface goes on beyond it, unseen by the contact. (Topology only: the
    axis and the mirror planes, where the surface goes on by symmetry, are the caller's to unmark.)"""
    bs = facets.shape[1]
    if bs == 2:
        count = np.zeros(edge.shape[0], dtype=np.int64)
        for f in range(facets.shape[0]):
            count[facets[f, 0]] += 1
            count[facets[f, 1]] += 1
        for node in range(edge.shape[0]):
            if count[node] == 1:
                edge[node] = True
        return
    n = edge.shape[0]
    keys = np.empty(3 * facets.shape[0], dtype=np.int64)
    for f in range(facets.shape[0]):
        for k in range(3):
            a, b = facets[f, k], facets[f, (k + 1) % 3]
            keys[3 * f + k] = min(a, b) * n + max(a, b)
    keys = np.sort(keys)
    i = 0
    while i < len(keys):
        j = i
        while j + 1 < len(keys) and keys[j + 1] == keys[i]:
            j += 1
        if j == i:
            edge[keys[i] // n] = True
            edge[keys[i] % n] = True
        i = j + 1


@numba.njit(cache=True, inline="always")
def _closest(x, facets, f, xs, out_w):
    """Distance from xs to facet f (current coordinates), the closest point's shape weights in
    out_w (≥ 0, sum 1). Returns (distance, side), side = (xs − p₁)·n (negative behind its plane)."""
    bs = x.shape[1]
    a, b = facets[f, 0], facets[f, 1]
    if bs == 2:
        t0, t1 = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1]
        length2 = t0 * t0 + t1 * t1
        d0, d1 = xs[0] - x[a, 0], xs[1] - x[a, 1]
        xi = min(max((d0 * t0 + d1 * t1) / length2, 0.0), 1.0)
        out_w[0], out_w[1] = 1.0 - xi, xi
        r0, r1 = d0 - xi * t0, d1 - xi * t1
        return np.sqrt(r0 * r0 + r1 * r1), (d0 * t1 - d1 * t0) / np.sqrt(length2)
    c = facets[f, 2]
    # Ericson, Real-Time Collision Detection (2005), §5.1.5: closest point on triangle abc to p
    ab0, ab1, ab2 = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1], x[b, 2] - x[a, 2]
    ac0, ac1, ac2 = x[c, 0] - x[a, 0], x[c, 1] - x[a, 1], x[c, 2] - x[a, 2]
    ap0, ap1, ap2 = xs[0] - x[a, 0], xs[1] - x[a, 1], xs[2] - x[a, 2]
    side = (ap0 * (ab1 * ac2 - ab2 * ac1) + ap1 * (ab2 * ac0 - ab0 * ac2) + ap2 * (ab0 * ac1 - ab1 * ac0))  # × |n|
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


@numba.njit(cache=True, inline="always")
def _plane_distance(x, facets, f, xs):
    """Signed distance of xs from the plane of facet f (negative behind it, the outward normal's side), mm."""
    n = np.empty(x.shape[1])
    _normal(x, facets, f, n)
    a = facets[f, 0]
    d = 0.0
    for c in range(x.shape[1]):
        d += (xs[c] - x[a, c]) * n[c]
    return d


@numba.njit(cache=True)
def node_facet_pass(x, slave_nodes, slave_area, facets, f0, f1, eps, d_search, params, bin0, bin_start, members,
                    bin_z, boxes, edge, force, stats_row, sign):
    """One node-to-facet pass against facets f0:f1 on its grid (params, bins from bin0); adds to force,
    accumulates stats_row. ``edge``: the master surface's free-boundary nodes (:func:`free_boundary`)."""
    bs = x.shape[1]
    if len(slave_nodes) == 0 or params[G_NX] == 0:
        return
    normals = np.zeros((x.shape[0], bs))  # the master surface's nodal normals (facet-size weighted)
    bisectors = np.zeros((x.shape[0], bs))  # the sums of the unit facet normals at each node (the side test)
    for f in range(f0, f1):
        a, b = facets[f, 0], facets[f, 1]
        if bs == 2:
            n0, n1, n2 = x[b, 1] - x[a, 1], x[a, 0] - x[b, 0], 0.0
        else:
            c = facets[f, 2]
            e10, e11, e12 = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1], x[b, 2] - x[a, 2]
            e20, e21, e22 = x[c, 0] - x[a, 0], x[c, 1] - x[a, 1], x[c, 2] - x[a, 2]
            n0, n1, n2 = e11 * e22 - e12 * e21, e12 * e20 - e10 * e22, e10 * e21 - e11 * e20
        size = np.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
        for k in range(bs):
            node = facets[f, k]
            normals[node, 0] += n0
            normals[node, 1] += n1
            bisectors[node, 0] += n0 / size
            bisectors[node, 1] += n1 / size
            if bs == 3:
                normals[node, 2] += n2
                bisectors[node, 2] += n2 / size
    gx0, gx1, gy0, gy1 = params[G_X0], params[G_X1], params[G_Y0], params[G_Y1]
    cx, cy, nx, ny = params[G_CX], params[G_CY], int(params[G_NX]), int(params[G_NY])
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
        b = bin0 + i * ny + j
        if xs[bs - 1] < bin_z[b, 0] or xs[bs - 1] > bin_z[b, 1]:
            continue
        best_d = 1e300
        best_side = 0.0
        best_f = -1
        for m in range(bin_start[b], bin_start[b + 1]):
            f = members[m]
            if xs[0] < boxes[f, 0] or xs[0] > boxes[f, 1] or xs[bs - 1] < boxes[f, 4] or xs[bs - 1] > boxes[f, 5]:
                continue
            if bs == 3 and (xs[1] < boxes[f, 2] or xs[1] > boxes[f, 3]):
                continue
            dist, side = _closest(x, facets, f, xs, w)
            if dist < best_d:
                best_d, best_side, best_f = dist, side, f
                for a in range(bs):
                    best_w[a] = w[a]
        if best_f < 0 or best_d >= d_search or best_d == 0.0:
            continue
        length = 0.0  # direction: the nodal normals interpolated at the closest point (continuous)
        for c in range(bs):
            best_n[c] = 0.0
            for a in range(bs):
                best_n[c] += best_w[a] * normals[facets[best_f, a], c]
            length += best_n[c] * best_n[c]
        length = np.sqrt(length)
        for c in range(bs):
            best_n[c] /= length
        on_boundary = False
        for a in range(bs):
            on_boundary = on_boundary or best_w[a] == 0.0
        beyond = False
        if on_boundary:
            # the closest point is an edge or corner of the facet (the node lies beyond the facet's
            # end): the side of the facet's own plane means nothing there (at the sharp rim of a
            # flattened pair it put nodes outside both surfaces "behind" the flank's extension:
            # docs/finite_strain.md); the side of the bisector of the unit normals there decides.
            # In 2-D that is exact: the points whose closest point is a vertex lie in the cone between
            # its facets' normals (convex) or their opposites (concave), and the bisector is inside
            # it. The size-weighted normal is not, where the surface folds back by more than 90°: at a
            # copper pancake's knife-edge rim (160°, facets 0.11 and 0.075 mm) it put a node 0.14 mm
            # outside the face "inside", a 1.2 MN kick that ended in NaN (issue 24).
            beyond = True
            for a in range(bs):
                beyond = beyond and (best_w[a] == 0.0 or edge[facets[best_f, a]])
            if beyond:
                # the closest point is on the patch's free boundary: the node lies beyond the end of the
                # tagged surface, where the body goes on untagged. The cone of points nearest such a point
                # spans both sides of the surface, so the side test would flip where the node is still
                # |x_s − q| away: a node sliding past the end of the patch, just off its tangent, became
                # "0.057 mm deep" in one step (a 21.9 J, 0.77 MN kick; the 500 m/s copper hybrid at
                # 51.9 µs). The facet's own plane, extended, gives the gap there instead: g = its signed
                # distance, continuous with the inside (equal at the boundary) and through zero.
                side = _plane_distance(x, facets, best_f, xs)
                if side >= 0.0:
                    continue
                best_d = -side
                best_side = side
            else:
                best_side = 0.0
                for c in range(bs):
                    cp = 0.0
                    m = 0.0
                    for a in range(bs):
                        cp += best_w[a] * x[facets[best_f, a], c]
                        m += best_w[a] * bisectors[facets[best_f, a], c]
                    best_side += (xs[c] - cp) * m
        if best_side >= 0.0:
            continue
        p = eps * slave_area[k] * best_d
        for c in range(bs):
            force[s, c] += p * best_n[c]
        for a in range(bs):
            node = facets[best_f, a]
            for c in range(bs):
                force[node, c] -= p * best_w[a] * best_n[c]
        stats_row[STAT_FORCE] += sign * p * best_n[bs - 1]
        stats_row[STAT_ENERGY] += 0.5 * eps * slave_area[k] * best_d * best_d
        stats_row[STAT_PENETRATION] = max(stats_row[STAT_PENETRATION], best_d)
        stats_row[STAT_ACTIVE] += 1.0
        if beyond:
            stats_row[STAT_BEYOND] += 1.0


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
def node_plane_friction_pass(x, slave_nodes, slave_area, z_plane, normal_z, eps, mu, anchor, stuck, force, stats_row,
                             sign):
    """:func:`node_plane_pass` with Coulomb friction μ on the plane (a Taylor rod's anvil).

    Regularised by a tangential penalty spring of the normal one's stiffness k = ε A from each node's
    stick point a (set where the node touches down, ``stuck``): f_t = −k (x_t − a), capped at μ p. A
    stretch beyond μ p / k = μ (−g) slips: a follows the node to that distance (a return map), and the
    friction force times the slip, μ p (|x_t − a| − μ(−g)), is dissipated (STAT_FRICTION): the work the
    node did against the capped force (the released trial-spring energy would count a node sliding
    further in one step than the stick distance many times over). The spring's energy counts in
    STAT_ENERGY. Tangential = the components before the last (r in 2-D, x and y in 3-D).
    """
    bs = x.shape[1]
    for k in range(len(slave_nodes)):
        s = slave_nodes[k]
        g = (x[s, bs - 1] - z_plane) * normal_z
        if g >= 0.0:
            stuck[k] = False
            continue
        if not stuck[k]:
            for c in range(bs - 1):
                anchor[k, c] = x[s, c]
            stuck[k] = True
        spring = eps * slave_area[k]
        p = spring * (-g)
        force[s, bs - 1] += p * normal_z
        stretch2 = 0.0
        for c in range(bs - 1):
            stretch2 += (x[s, c] - anchor[k, c]) ** 2
        stretch, limit = math.sqrt(stretch2), mu * (-g)
        if stretch > limit:
            keep = limit / stretch
            for c in range(bs - 1):
                anchor[k, c] = x[s, c] - keep * (x[s, c] - anchor[k, c])
            stats_row[STAT_FRICTION] += mu * p * (stretch - limit)
            stretch2 = limit * limit
        for c in range(bs - 1):
            force[s, c] -= spring * (x[s, c] - anchor[k, c])
        stats_row[STAT_FORCE] += sign * p * normal_z
        stats_row[STAT_ENERGY] += 0.5 * spring * (g * g + stretch2)
        stats_row[STAT_PENETRATION] = max(stats_row[STAT_PENETRATION], -g)
        stats_row[STAT_ACTIVE] += 1.0


@numba.njit(cache=True)
def moved_beyond(x, x_build, limit):
    """True when a node of x has moved more than ``limit`` (any component) since x_build, or is not finite
    (so that the grids' rebuild, which checks the state first, sees it)."""
    for i in range(x.shape[0]):
        for c in range(x.shape[1]):
            if not abs(x[i, c] - x_build[i, c]) <= limit:
                return True
    return False


@numba.njit(cache=True)
def contact_forces(x, kinds, mine, eps, d_search, sign, plane_z, plane_normal, slave_ptr, slave_nodes,
                   slave_area, facet_ptr, facets, grids, edge, force, pass_stats, mu, anchor, stuck):
    """The passes q with mine[q]: force (n_patch, bs) and pass_stats (n_passes, N_STATS) are overwritten
    (zero for the passes of other ranks, so that a sum over the ranks completes both). A plane pass with
    mu[q] > 0 has friction (:func:`node_plane_friction_pass`, its stick points in the rows of anchor and
    stuck that match its slaves).
    grids: the tuple of :func:`build_grids` (params, bin_ptr, bin_start, members, bin_z, boxes); edge: the
    master surfaces' free-boundary nodes (n_patch,) (fem/contact.py: ``free_boundary_nodes``)."""
    params, bin_ptr, bin_start, members, bin_z, boxes = grids
    force[:] = 0.0
    pass_stats[:] = 0.0
    for q in range(len(kinds)):
        if not mine[q]:
            continue
        s0, s1 = slave_ptr[q], slave_ptr[q + 1]
        row = pass_stats[q]
        if kinds[q] == PASS_FACET:
            node_facet_pass(x, slave_nodes[s0:s1], slave_area[s0:s1], facets, facet_ptr[q], facet_ptr[q + 1], eps[q],
                            d_search[q], params[q], bin_ptr[q], bin_start, members, bin_z, boxes, edge, force, row,
                            sign[q])
        elif mu[q] > 0.0:
            node_plane_friction_pass(x, slave_nodes[s0:s1], slave_area[s0:s1], plane_z[q], plane_normal[q], eps[q],
                                     mu[q], anchor[s0:s1], stuck[s0:s1], force, row, sign[q])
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
        stats[c, STAT_FRICTION] += pass_stats[q, STAT_FRICTION]
        stats[c, STAT_BEYOND] += pass_stats[q, STAT_BEYOND]
        stats[c, STAT_PENETRATION] = max(stats[c, STAT_PENETRATION], pass_stats[q, STAT_PENETRATION])
