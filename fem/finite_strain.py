"""Finite strain: multiplicative F = Fe·Fp, Hencky (logarithmic) elasticity, J2 return in principal
logarithmic strains; total Lagrangian, axisymmetric P1 triangles at the reference quadrature points.

Formulation (Simo 1992, CMAME 99, 61–112; Eterovic & Bathe 1990, IJNME 30, 1099–1114; Simo & Hughes,
*Computational Inelasticity*, 1998, §9.1–9.3, Box 9.1)::

    F = I + ∇₀u,  axisymmetric in (r, z, θ): F = [[1 + ∂u_r/∂R, ∂u_r/∂Z, 0], [∂u_z/∂R, 1 + ∂u_z/∂Z, 0], [0, 0, 1 + u_r/R]]
    state: C_p⁻¹ = F_p⁻¹ F_p⁻ᵀ (symmetric, rr zz θθ rz), ε̄_p            (C_p⁻¹ = I at rest)
    trial: b_e = F C_p⁻¹ Fᵀ = Σ λ_i² n_i⊗n_i,  ε_e,i = ln λ_i                 (principal, n_i shared with τ)
    Hencky: τ_i = K tr ε_e + 2μ dev ε_e,i,  ψ = ½ K (tr ε_e)² + μ |dev ε_e|²   (per reference volume)
    J2 on τ: the small-strain radial return of :func:`fem.plasticity.plastic_increment` on the principal
        deviator, q = √(3/2 |dev τ|²) ≤ σ_y(ε̄_p); ε_e,i ← ε_e,i − (3/2) Δε̄ s_i/q (exponential map: plastic
        incompressibility exact, det F_p = 1)
    update: b_e = Σ exp(2 ε_e,i) n_i⊗n_i,  C_p⁻¹ = F⁻¹ b_e F⁻ᵀ
    P = τ F⁻ᵀ,  f_int,a = Σ_q P·∇₀N_a w_q (+ P_θθ N_a/R on the r row),  w_q = 2π R_q |det J| ω_q
    plastic work += σ_y Δε̄ w_q (τ:d_p per reference volume, the backward-Euler dissipation)

With u → 0 this is the small-strain model to O(|∇u|²) (ln(1 + ε) = ε + O(ε²), P = σ + O(ε²)); any
rigid rotation Q of a state (F → QF) leaves b_e's eigenvalues, ψ, |τ| and the return unchanged
(b_e → Q b_e Qᵀ, C_p⁻¹ unchanged): the model is objective by construction (tests/fem/test_finite_strain.py).

The 2 × 2 in-plane block of b_e is diagonalised in closed form; θθ is a principal direction.
Heating (:mod:`fem.heating`) composes as in :mod:`fem.plasticity`: the same staggered ΔT = β σ_y Δε̄/(ρ c_p)
and the JC factor (1 − T*ᵐ) on A, B. Not implemented (refused by :class:`fem.problem.FemProblem`):
3-D meshes and the Mie–Grüneisen EOS with finite strain.

The ``"auto"`` rule (:func:`predicted_plastic_strain`, docs/finite_strain.md): the representative plastic
strain of a fully plastic sphere-on-rigid-wall impact (Tabor's 0.2 a/R, with the contact radius from the
impact energy spent against a mean pressure 3 σ_y(ε_rep)); finite strain on when it is ≥ AUTO_STRAIN.

Units: mm, GPa, kN, J.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from .eos import point_update
from .flow_stress import LINEAR, flow_stress
from .plasticity import PointStateReports, harden_point, plastic_increment, point_geometry

#: ``effects.finite_strain = "auto"`` switches finite strain on at or above this predicted plastic strain.
AUTO_STRAIN = 0.05
#: Tabor's representative strain of a spherical indentation: ε_rep = TABOR · a/R.
TABOR = 0.2
#: Mean contact pressure of a fully plastic contact / flow stress (Tabor's constraint factor).
CONSTRAINT = 3.0


def predicted_contact(material, law_code, law_params, v_m_s: float):
    """(ε_rep, a/R) predicted for a fully plastic sphere hitting a rigid wall at v (independent of R).

    Energy: ½ m v² = ∫ p_m π a² dδ with a² = 2Rδ, p_m = 3 σ_y(ε_rep) ⇒ δ/R = (v/3)·√(2ρ/σ_y), a/R = √(2δ/R),
    ε_rep = 0.2 a/R; σ_y at ε_rep by fixed-point iteration (static flow stress). An upper-bound
    estimate (no elastic part, no rebound); the measured maximum ε̄_p at the contact is larger."""
    v = v_m_s / 1000.0
    rho = material.density_mg_mm3
    eps = 0.0
    for _ in range(50):
        sigma = flow_stress(law_code, law_params, eps, 0.0, 1.0)[0]
        delta = v * math.sqrt(2.0 * rho / (3.0 * CONSTRAINT * sigma))  # δ/R
        a = math.sqrt(2.0 * delta)
        new = TABOR * a
        if abs(new - eps) < 1e-12:
            break
        eps = new
    return eps, a


def predicted_plastic_strain(material, law_code, law_params, v_m_s: float) -> float:
    return predicted_contact(material, law_code, law_params, v_m_s)[0]


def auto_finite_strain(material, plasticity: str, v_m_s: float) -> bool:
    """The ``"auto"`` rule: on iff plasticity is on and the predicted plastic strain is ≥ AUTO_STRAIN
    (elastic impacts stay small-strain: their strains are ≈ the yield strain, < 1 %)."""
    if plasticity == "none":
        return False
    from .flow_stress import flow_law

    law = flow_law(material, plasticity, rate=False)
    return predicted_plastic_strain(material, law.code, law.params, v_m_s) >= AUTO_STRAIN


def patch_need_mm(problem, radius_mm: float) -> tuple[float, float]:
    """(the contact patch radius finite strain needs, the predicted plastic contact radius) in mm, at a contact
    whose smaller sphere has radius ``radius_mm``: a = a/R·r from :func:`predicted_contact` (the flow law
    without its rate term) at the impact speed, the need capped at the largest patch the mesher makes,
    mesh.patch_max_fraction·r (a patch reaching further would take in the sphere's far side)."""
    from .flow_stress import flow_law

    law = flow_law(problem.material, problem.effects.plasticity, rate=False)
    a_mm = predicted_contact(problem.material, law.code, law.params, problem.velocity_m_s)[1] * radius_mm
    return min(a_mm, problem.mesh.patch_max_fraction * radius_mm), a_mm


def patch_too_small(patch_mm: float, need_mm: float) -> bool:
    """A patch short of the need (:func:`patch_need_mm`), to rounding."""
    return patch_mm < need_mm * (1.0 - 1e-9)


#: Below this |x| atanh(x) is its series to x⁹ (the next term, x¹¹/11, is < 1e-18 x there).
ATANH_SERIES = 0.02


@numba.njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _atanh(x):
    """atanh x = ½ ln((1 + x)/(1 − x)) = x + x³/3 + x⁵/5 + …, the series below ATANH_SERIES."""
    if abs(x) < ATANH_SERIES:
        x2 = x * x
        return x * (1.0 + x2 * (1.0 / 3.0 + x2 * (0.2 + x2 * (1.0 / 7.0 + x2 * (1.0 / 9.0)))))
    return 0.5 * math.log((1.0 + x) / (1.0 - x))


@numba.njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _eig2(x, y, z):
    """Eigenvalues l1 ≥ l2 of [[x, y], [y, z]] and (c², s², cs) of l1's unit eigenvector (c, s).

    With h = (x − z)/2 and ρ = √(h² + y²) the eigenvector's angle φ has cos 2φ = h/ρ, sin 2φ = y/ρ, so
    c² = (1 + h/ρ)/2, s² = (1 − h/ρ)/2, cs = y/(2ρ): no trigonometric function (an isotropic block, ρ = 0,
    takes n1 = (1, 0))."""
    m = 0.5 * (x + z)
    h = 0.5 * (x - z)
    rad = math.sqrt(h * h + y * y)
    if rad > 0.0:
        ch = h / rad
        return m + rad, m - rad, 0.5 * (1.0 + ch), 0.5 * (1.0 - ch), 0.5 * y / rad
    return m, m, 1.0, 0.0, 0.0


@numba.njit(cache=True, nogil=True, inline="always", error_model="numpy")
def principal_return(e1, e2, e3, mu, update, ebar, sy0, h0, code, params, dt, start):
    """The J2 return on principal logarithmic elastic strains e_i (the exponential map): trial deviator
    s_i = 2μ dev e_i, and with ``update`` and q* > σ_y the increment Δε̄ of
    :func:`fem.plasticity.plastic_increment` (first guess ``start``), dev e_i −= (3/2)Δε̄ s_i/q*, s_i scaled by
    1 − 3μΔε̄/q*. Returns (tr e, tr e/3, dev e_1..3, s_1..3, Δε̄, σ_y at the end). Shared by the axisymmetric
    and the 3-D points."""
    tr = e1 + e2 + e3
    mean = tr / 3.0
    d1, d2, d3 = e1 - mean, e2 - mean, e3 - mean
    s1, s2, s3 = 2.0 * mu * d1, 2.0 * mu * d2, 2.0 * mu * d3
    qq = 1.5 * (s1 * s1 + s2 * s2 + s3 * s3)
    d, sy = 0.0, sy0
    if update and qq > sy0 * sy0:
        q = math.sqrt(qq)
        d, sy = plastic_increment(q, ebar, sy0, h0, mu, code, params, dt, start)
        if d > 0.0:
            flow = 1.5 * d / q
            d1 -= flow * s1
            d2 -= flow * s2
            d3 -= flow * s3
            shrink = 1.0 - 3.0 * mu * d / q
            s1, s2, s3 = s1 * shrink, s2 * shrink, s3 * shrink
    return tr, mean, d1, d2, d3, s1, s2, s3, d, sy


@numba.njit(cache=True, nogil=True, inline="always", error_model="numpy")
def point_response(Frr, Frz, Fzr, Fzz, Ftt, cp, mu, bulk, update, ebar, sy0, h0, code, params, dt, out,
                   eos=False, eos_tau=0.0, eos_psi=0.0, report=True, start=0.0):
    """One point: trial b_e from F and C_p⁻¹ = cp (rr, zz, θθ, rz; replaced when ``update``), the return
    (``update`` only; sy0 = inf: elastic), then out = [P_rr, P_rz, P_zr, P_zz, P_θθ, ψ, q, Δε̄, σ_y].
    With ``eos`` the volumetric Kirchhoff stress is ``eos_tau`` = −J(p + q) instead of Hencky's K ln J,
    and the volumetric energy ``eos_psi`` = e instead of ½ K (ln J)² (the Mie–Grüneisen point state,
    :func:`eos_point`). ``report`` False leaves ψ and q (out[5], out[6]) out: the force does not need them;
    ``start`` > 0 is the return's first guess (:func:`fem.plasticity.plastic_increment`).

    P_iJ: row i spatial, column J reference."""
    # b_e = F C_p⁻¹ Fᵀ, in-plane block (F2 = [[Frr, Frz], [Fzr, Fzz]])
    a00 = Frr * cp[0] + Frz * cp[3]
    a01 = Frr * cp[3] + Frz * cp[1]
    a10 = Fzr * cp[0] + Fzz * cp[3]
    a11 = Fzr * cp[3] + Fzz * cp[1]
    bx = a00 * Frr + a01 * Frz
    by = a00 * Fzr + a01 * Fzz
    bz = a10 * Fzr + a11 * Fzz
    bt = Ftt * Ftt * cp[2]
    l1, l2, cc, ss, cs = _eig2(bx, by, bz)
    # ln l1,2 = ½ ln(l1 l2) ± atanh(ρ/m) (l1,2 = m ± ρ): one logarithm and, for the elastic strains of metals
    # (ρ/m ≤ ATANH_SERIES), a series instead of the second
    det2 = bx * bz - by * by
    half_log = 0.25 * math.log(det2)
    split = 0.5 * _atanh((l1 - l2) / (l1 + l2))
    e1, e2, e3 = half_log + split, half_log - split, 0.5 * math.log(bt)
    tr, mean, d1, d2, d3, s1, s2, s3, d, sy = principal_return(e1, e2, e3, mu, update, ebar, sy0, h0, code, params,
                                                               dt, start)
    vol = eos_tau if eos else bulk * tr
    t1, t2, t3 = vol + s1, vol + s2, vol + s3
    # τ in-plane = t1 n1n1 + t2 n2n2, n1 = (c, s), n2 = (−s, c)
    txx = t1 * cc + t2 * ss
    txy = (t1 - t2) * cs
    tyy = t1 * ss + t2 * cc
    det = Frr * Fzz - Frz * Fzr
    # F⁻ᵀ = [[Fzz, −Fzr], [−Frz, Frr]]/det; P = τ F⁻ᵀ
    out[0] = (txx * Fzz - txy * Frz) / det
    out[1] = (-txx * Fzr + txy * Frr) / det
    out[2] = (txy * Fzz - tyy * Frz) / det
    out[3] = (-txy * Fzr + tyy * Frr) / det
    out[4] = t3 / Ftt
    if report:
        out[5] = (eos_psi if eos else 0.5 * bulk * tr * tr) + mu * (d1 * d1 + d2 * d2 + d3 * d3)
        out[6] = math.sqrt(1.5 * (s1 * s1 + s2 * s2 + s3 * s3))
    out[7] = d
    out[8] = sy
    if update and d > 0.0:
        # b_e = Σ exp(2 ε_e,i) n_i n_i, C_p⁻¹ = F⁻¹ b_e F⁻ᵀ (F⁻¹ = [[Fzz, −Frz], [−Fzr, Frr]]/det)
        b1, b2 = math.exp(2.0 * (d1 + mean)), math.exp(2.0 * (d2 + mean))
        b3 = det2 * bt / (b1 * b2)  # the flow is isochoric: b1 b2 b3 = det b_e of the trial
        bxx = b1 * cc + b2 * ss
        bxy = (b1 - b2) * cs
        byy = b1 * ss + b2 * cc
        i00, i01, i10, i11 = Fzz / det, -Frz / det, -Fzr / det, Frr / det
        m00 = i00 * bxx + i01 * bxy
        m01 = i00 * bxy + i01 * byy
        m10 = i10 * bxx + i11 * bxy
        m11 = i10 * bxy + i11 * byy
        cp[0] = m00 * i00 + m01 * i01
        cp[3] = m00 * i10 + m01 * i11
        cp[1] = m10 * i10 + m11 * i11
        cp[2] = b3 / (Ftt * Ftt)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def axisymmetric_finite(u, cells, grad, inv_r, weight, shape, cp_inv, ebar, yield_stress, slope, plastic, work,
                        mu, bulk, code, params, dt, update, f, psi, mises, temperature, factor, thermal,
                        eos_state, viscous, length, eos_params, cell_stress, point_share, last):
    """Total-Lagrangian internal force (``update``: f += Σ Pᵀ∇₀N w, the return, the state) or only the
    points' ψ and q at the current state (``update`` False: nothing else changes), over the rank's cells.
    Returns the number of points that yielded. Arguments as :func:`fem.plasticity.axisymmetric_return`;
    cp_inv (n, 3, 4); psi, mises (n, 3) receive ψ (GPa = J/mm³) and q (GPa). With the Mie–Grüneisen
    EOS (eos_state (n, 3, 3) = θ = J − 1, p, e per point, not empty): viscous (n,) J, length (n,) mm,
    eos_params as :func:`fem.eos.eos_params`. With the average nodal pressure (cell_stress (n,) not
    empty, :mod:`fem.nodal_pressure`) each point's volumetric Kirchhoff stress is J_q·cell_stress[c]
    (the nodes' share) + point_share·K ln J_q (its own, the cell-volume mode's stabilisation) and its ψ
    the deviatoric part + point_share·½K(ln J_q)² (the rest of the volumetric energy is the nodes'). ``last``
    (n, 3) the points' previous increments, the returns' first guesses (with the rate term; (0, 0): none)."""
    heating = temperature.shape[0] > 0
    with_eos = eos_state.shape[0] > 0
    nodal = cell_stress.shape[0] > 0
    warm = last.shape[0] > 0
    hot = params.copy()
    out = np.empty(9)
    cp = np.empty(4)
    yielded = 0
    for c in range(cells.shape[0]):
        n0, n1, n2 = cells[c, 0], cells[c, 1], cells[c, 2]
        ur0, uz0 = u[2 * n0], u[2 * n0 + 1]
        ur1, uz1 = u[2 * n1], u[2 * n1 + 1]
        ur2, uz2 = u[2 * n2], u[2 * n2 + 1]
        g00, g01, g10, g11, g20, g21 = grad[c, 0, 0], grad[c, 0, 1], grad[c, 1, 0], grad[c, 1, 1], grad[c, 2, 0], \
            grad[c, 2, 1]
        Frr = 1.0 + g00 * ur0 + g10 * ur1 + g20 * ur2
        Frz = g01 * ur0 + g11 * ur1 + g21 * ur2
        Fzr = g00 * uz0 + g10 * uz1 + g20 * uz2
        Fzz = 1.0 + g01 * uz0 + g11 * uz1 + g21 * uz2
        for q in range(3):
            Ftt = 1.0 + (shape[q, 0] * ur0 + shape[q, 1] * ur1 + shape[q, 2] * ur2) * inv_r[c, q]
            for k in range(4):
                cp[k] = cp_inv[c, q, k]
            tau_vol, e_vol = 0.0, 0.0
            if nodal:
                J = (Frr * Fzz - Frz * Fzr) * Ftt
                log_j = math.log(J) if J > 0.0 else -math.inf
                tau_vol = J * cell_stress[c] + point_share * bulk * log_j
                e_vol = 0.5 * point_share * bulk * log_j * log_j
            elif with_eos:
                J = (Frr * Fzz - Frz * Fzr) * Ftt
                if update:
                    p_new, q_visc, e_new, w_visc = point_update(J - 1.0, eos_state[c, q, 0], eos_state[c, q, 1],
                                                                eos_state[c, q, 2], dt, length[c], eos_params)
                    eos_state[c, q, 0], eos_state[c, q, 1], eos_state[c, q, 2] = J - 1.0, p_new, e_new
                    viscous[c] += w_visc * weight[c, q]
                    tau_vol = -J * (p_new + q_visc)
                e_vol = eos_state[c, q, 2]
            theta = 1.0
            start = last[c, q] if warm else 0.0
            if heating and update:
                theta = factor[c, q]
                hot[0], hot[1] = theta * params[0], theta * params[1]
                point_response(Frr, Frz, Fzr, Fzz, Ftt, cp, mu, bulk, True, ebar[c, q], yield_stress[c, q],
                               slope[c, q], code, hot, dt, out, with_eos or nodal, tau_vol, e_vol, False, start)
            else:
                point_response(Frr, Frz, Fzr, Fzz, Ftt, cp, mu, bulk, update, ebar[c, q], yield_stress[c, q],
                               slope[c, q], code, params, dt, out, with_eos or nodal, tau_vol, e_vol, not update,
                               start)
            if not update:
                psi[c, q] = out[5]
                mises[c, q] = out[6]
                continue
            d, sy = out[7], out[8]
            if warm:
                last[c, q] = d
            if d > 0.0:
                for k in range(4):
                    cp_inv[c, q, k] = cp[k]
                harden_point(c, q, d, sy, theta, heating, code, params, hot, dt, ebar, temperature, factor, thermal,
                             yield_stress, slope)
                work[c] += sy * d * weight[c, q]
                plastic[c] = 1
                yielded += 1
            w = weight[c, q]
            Prr, Prz, Pzr, Pzz, hoop = out[0] * w, out[1] * w, out[2] * w, out[3] * w, out[4] * w * inv_r[c, q]
            f[2 * n0] += Prr * g00 + Prz * g01 + hoop * shape[q, 0]
            f[2 * n0 + 1] += Pzr * g00 + Pzz * g01
            f[2 * n1] += Prr * g10 + Prz * g11 + hoop * shape[q, 1]
            f[2 * n1 + 1] += Pzr * g10 + Pzz * g11
            f[2 * n2] += Prr * g20 + Prz * g21 + hoop * shape[q, 2]
            f[2 * n2 + 1] += Pzr * g20 + Pzz * g21
    return yielded


#: Share of the volumetric stiffness the points keep with the average nodal pressure (fem.volumetric =
#: "nodal"): K ln J_q of its own at each point, so that a cell cannot change its volume while its nodes'
#: averages do not (the element's zero-energy mode: without it a 500 m/s copper sphere inverted a rim
#: cell at 0.5 µs). The nodes carry 1 − this (fem/nodal_pressure.py); measured in docs/finite_strain.md.
POINT_SHARE = 0.03


class FiniteStrainForce(PointStateReports):
    """f_int of the finite-strain model (an :class:`fem.internal_force.InternalForce`): axisymmetric triangles
    (three points each) or tetrahedra (one point, :mod:`fem.finite_strain_3d`).

    elastic : the :class:`fem.elastic.ElasticForce` (only its vector and ghost exchange are used: K is not);
    law : :class:`fem.flow_stress.FlowLaw` or None (Hencky elastic, no return); heating as
    :class:`fem.plasticity.PlasticForce`, whose reporting interface this class has.
    """

    def __init__(self, elastic, layout, n_cells: int, material, law, *, dt_us: float, heating: bool = False,
                 eos: bool = False, volumetric: str = "nodal", plane_strain: bool = False):
        self.elastic = elastic
        self.layout = layout
        self.bs = layout.bs
        # plane strain (2-D): F_θθ = 1 + u_r/R becomes the out-of-plane stretch F_zz = 1 (1/R = 0), weights per mm
        self.geometry = g = point_geometry(layout.coords, layout.cell_nodes[:n_cells], axisymmetric=self.bs == 2,
                                           plane_strain=plane_strain)
        self.law = law
        self.mu = material.shear_GPa
        self.bulk = material.lame_GPa + 2.0 * material.shear_GPa / 3.0
        self.dt = float(dt_us)
        n, nq = g.weight.shape
        self.cp_inv = np.zeros((n, nq, 4 if self.bs == 2 else 6))  # C_p⁻¹ = I: rr zz θθ rz, or xx yy zz xy yz xz
        self.cp_inv[:, :, :3] = 1.0
        self.ebar = np.zeros((n, nq))
        if law is None:
            self.code, self.params = LINEAR, np.array([math.inf, 0.0])
            self.yield_stress = np.full((n, nq), math.inf)
            self.slope = np.zeros((n, nq))
        else:
            self.code, self.params = law.code, law.params
            self.yield_stress = np.full((n, nq), law.initial_yield_GPa)
            self.slope = np.full((n, nq), flow_stress(law.code, law.params, 0.0, 0.0, 1.0)[1])
        self.plastic = np.zeros(n, dtype=np.uint8)
        self.work = np.zeros(n)
        self.psi = np.zeros((n, nq))
        self.mises = np.zeros((n, nq))
        self.yielded_points = 0
        self.cell_body = layout.body[g.cells[:, 0]] if n else np.zeros(0, np.int32)
        self.n_owned = elastic.n_owned
        self._node_energy = None
        self.eos_state, self.viscous = np.zeros((0, nq, 3)), np.zeros(0)  # no EOS: the Hencky K ln J
        self.length, self.eos_params = np.zeros(0), np.zeros(6)
        self._cell_stress = np.zeros(0)  # the cells' volumetric stress: each point's own
        self.nodal = None
        if volumetric == "nodal":  # fem/nodal_pressure.py: the volume change (and the EOS) at the nodes
            from .eos import eos_params
            from .nodal_pressure import NodalPressure

            self.nodal = NodalPressure(g, layout, material, parallel=elastic.parallel, dt_us=dt_us,
                                       eos_params=eos_params(material) if eos else None, share=1.0 - POINT_SHARE)
            self._cell_stress = self.nodal.cell_stress
        elif volumetric != "cell":
            raise ValueError(f"volumetric must be 'nodal' or 'cell' (got {volumetric!r})")
        elif eos:  # fem/eos.py's Mie–Grüneisen pressure and bulk viscosity at each point, on θ = J − 1
            from .eos import eos_params, viscosity_lengths

            self.eos_params = eos_params(material)
            self.eos_state = np.zeros((n, nq, 3))
            self.viscous = np.zeros(n)
            self.length = viscosity_lengths(layout.coords, g.cells)
        # 3-D: each cell's eigenvectors of b_e at its last step, where the next Jacobi starts
        self._frames = np.tile(np.eye(3), (n, 1, 1)) if self.bs == 3 else np.zeros((0, 3, 3))
        # with the rate term each point's last increment starts its next return (none without: (0, 0))
        self._last = np.zeros((n, nq)) if law is not None and law.params.shape[0] > 3 and law.params[3] > 0 else \
            np.zeros((0, 0))
        self.heating = None
        self._temperature, self._factor, self._thermal = np.zeros((0, 0)), np.zeros((0, 0)), np.zeros(4)
        if heating:
            from .heating import Heating

            self.heating = Heating((n, nq), material)
            self._temperature, self._factor, self._thermal = self.heating.temperature, self.heating.factor, self.heating.thermal

    def _kernel(self, u, f, update: bool):
        g = self.geometry
        if self.bs == 3:
            from .finite_strain_3d import solid_finite

            return solid_finite(u, g.cells, g.grad, g.weight[:, 0], self.cp_inv, self.ebar, self.yield_stress,
                                self.slope, self.plastic, self.work, self.mu, self.bulk, self.code, self.params, self.dt,
                                update, f, self.psi, self.mises, self._temperature, self._factor, self._thermal,
                                self.eos_state, self.viscous, self.length, self.eos_params, self._cell_stress,
                                POINT_SHARE, self._frames)
        return axisymmetric_finite(u, g.cells, g.grad, g.inv_r, g.weight, g.shape, self.cp_inv, self.ebar,
                                   self.yield_stress, self.slope, self.plastic, self.work, self.mu, self.bulk,
                                   self.code, self.params, self.dt, update, f, self.psi, self.mises,
                                   self._temperature, self._factor, self._thermal, self.eos_state, self.viscous, self.length,
                                   self.eos_params, self._cell_stress, POINT_SHARE, self._last)

    def force(self, u: np.ndarray, out: np.ndarray) -> None:
        e = self.elastic
        if self.nodal is not None:  # p̄ of the cells first (collective in parallel)
            self.nodal.dt = self.dt
            self.nodal.update(u)
        if not e.parallel:
            out[:] = 0.0
            self.yielded_points = self._kernel(u, out, True)
            return
        f = e._vector
        f.array[:] = 0.0
        self.yielded_points = self._kernel(u, f.array, True)
        f.scatter_reverse(e._add)
        out[:] = f.array[: len(out)]

    def energy(self, u: np.ndarray) -> np.ndarray:
        """(n_owned,) stored Hencky energy per node (J), each cell's Σ ψ w split equally between its nodes."""
        g = self.geometry
        self._kernel(u, np.zeros(0), False)
        nodes = g.cells.shape[1]
        cell = np.sum(self.psi * g.weight, axis=1) / float(nodes)
        node = np.bincount(g.cells.ravel(), weights=np.repeat(cell, nodes), minlength=self.layout.n_local)
        out = self._reverse_sum(node) if self.elastic.parallel else node[: self.n_owned]
        if self.nodal is not None:  # the volumetric energy lives at the (complete) nodes
            out = out + self.nodal.node_energy()[: self.n_owned]
        return out

    def cell_fields(self, u: np.ndarray):
        """(ε̄_p, von Mises of τ in GPa) cell averages of the rank's own cells at the current state."""
        self._kernel(u, np.zeros(0), False)
        return self.ebar.mean(axis=1), self.mises.mean(axis=1)

    def viscous_work_local(self) -> float:
        """The viscous work of this rank's cells (or owned nodes), J (inside the stored energy e)."""
        return self.nodal.viscous_owned() if self.nodal is not None else float(self.viscous.sum())

    def max_pressure(self) -> float:
        """The largest Mie–Grüneisen pressure p of this rank's points or nodes (GPa; 0 without the EOS)."""
        if self.nodal is not None:
            return self.nodal.max_pressure_owned()
        return float(self.eos_state[:, :, 1].max()) if self.eos_state.size else 0.0
