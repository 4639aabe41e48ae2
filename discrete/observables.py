"""The seed's first-peak observables, refined between time steps.

E_K = KE_out/KE_in (seed §2.3.2, Appendix E): KE_out is the first peak of the
tail grain's kinetic energy, KE_in the head grain's initial kinetic energy.
F_out is the first peak of the force the tail grain puts on the tail wall.

The kernel brackets each peak by two consecutive steps; here the peak is
located on the cubic Hermite interpolant through the two states (value and
derivative at both ends), so it is accurate to O(dt⁴) and does not depend on
where the steps happen to fall:

- tail speed v(t) with dv/dt = a: KE_out = ½·m·v² at the zero of a;
- tail-wall overlap u(t) with du/dt = v: F_out = k_tail·u_max^(n−1).

Without a tail wall the tail grain separates and flies off: its kinetic
energy stops growing when its last contact opens (m·v·a reaches 0), and
that plateau is KE_out; F_out is then undefined (None).

A peak counts only when the tail grain's kinetic energy exceeds
``PEAK_THRESHOLD``·KE_in, so round-off-level motion ahead of the pulse is
never taken for the pulse.
"""
from __future__ import annotations

import math

PEAK_THRESHOLD = 1.0e-6


def hermite_extremum(y0: float, d0: float, y1: float, d1: float, h: float) -> tuple[float, float]:
    """Extremum of the cubic Hermite interpolant on [0, h] whose slope goes d0 → d1.

    Returns (τ, y(τ)) with 0 ≤ τ ≤ h. The slope is the quadratic
    p'(s) = A s² + B s + C in s = τ/h; its root in [0, 1] is taken.
    """
    # p(s) = y0 + h d0 s + (3Δ - h(2 d0 + d1)) s² + (h(d0 + d1) - 2Δ) s³, Δ = y1 - y0
    delta = y1 - y0
    c2 = 3.0 * delta - h * (2.0 * d0 + d1)
    c3 = h * (d0 + d1) - 2.0 * delta
    qa, qb, qc = 3.0 * c3, 2.0 * c2, h * d0
    roots = []
    if abs(qa) < 1e-300:
        if qb != 0.0:
            roots.append(-qc / qb)
    else:
        disc = max(qb * qb - 4.0 * qa * qc, 0.0)
        sq = math.sqrt(disc)
        # numerically stable pair of roots
        q = -0.5 * (qb + math.copysign(sq, qb))
        if q != 0.0:
            roots += [q / qa, qc / q]
        else:
            roots.append(0.0)
    inside = sorted(s for s in roots if -1e-12 <= s <= 1.0 + 1e-12)
    s = min(max(inside[0] if inside else (0.0 if abs(d0) < abs(d1) else 1.0), 0.0), 1.0)
    value = y0 + h * d0 * s + c2 * s * s + c3 * s**3
    return s * h, value


def refine_peaks(events, *, grains: int, tail_mass_mg: float, ke_in_J: float, k_tail: float,
                 exponent: float, dt_us: float):
    """(E_K, t_peak_us, F_out_kN, t_F_out_us) from a kernel's ``events`` brackets.

    None where a peak was not found. N = 1: the head is the tail and its
    kinetic energy peaks at t = 0 (E_K = 1).
    """
    from . import kernel as K

    e_k = t_peak = f_out = t_f = None
    if grains == 1:
        e_k, t_peak = 1.0, 0.0
    elif events[K.EV_KE_FOUND] > 0:
        b = K.EV_KE_BRACKET
        tau, v_peak = hermite_extremum(events[b], events[b + 1], events[b + 2], events[b + 3], dt_us)
        e_k = 0.5 * tail_mass_mg * v_peak**2 / ke_in_J
        t_peak = (events[K.EV_KE_STEP] - 1) * dt_us + tau
    if events[K.EV_F_FOUND] > 0:
        b = K.EV_F_BRACKET
        tau, u_peak = hermite_extremum(events[b], events[b + 1], events[b + 2], events[b + 3], dt_us)
        f_out = k_tail * u_peak ** (exponent - 1.0)
        t_f = (events[K.EV_F_STEP] - 1) * dt_us + tau
    return e_k, t_peak, f_out, t_f
