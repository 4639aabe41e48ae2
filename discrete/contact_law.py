"""The one contact law of the discrete solver, as small compiled scalar functions.

Both the single-chain kernel (kernel.py) and the batched one (batch.py) call
:func:`build_contact`'s function for every pair and wall contact; they differ
only in where they keep the state. The law (seed eq. 1.3–1.6, §1.3.3)::

    F(δ) = k·δ^(n−1)·φ   for δ > δ_open, else 0,       k = n·a,

with φ = 1 when lossless and the Walton–Braun unloading factor of
restitution.py otherwise. :func:`power_law` evaluates δ^(n−1) in the cheapest
exact form for the scene's n: δ·√δ for Hertz (n = 5/2, no ``pow``), δ for
n = 2, δ² for n = 3, ``δ**(n−1)`` otherwise.

Viscous damping (``contact.damping``, instead of ω; compiled in only when a
scene asks for it) adds a dashpot in the overlap rate δ̇ and never pulls::

    kuwabara-kono:  F = max(k·(δ^(n−1) + A·d(δ^(n−1))/dt), 0) = max(k·δ^(n−1) + c·δ^(n−2)·δ̇, 0),
                    c = (n − 1)·k·A                    (Kuwabara & Kono 1987; Brilliantov et al. 1996)
    linear:         F = max(k·δ^(n−1) + γ·δ̇, 0)       while closed

The first is LAMMPS's ``damping viscoelastic`` (η_n = η_n0·a_c·m_eff with
the contact radius a_c = √(R*δ): for Hertz c·√δ = 2·E*·A·a_c, so
η_n0 = 2·E*·A/m_eff); the second its ``damping velocity`` (η_n = η_n0 = γ).
Clipping at zero is LAMMPS's ``limit_damping``: a dashpot may not pull the
grains together as they separate. Kuwabara–Kono's A is a material time, the
same for every contact; c is stored per contact (``damping`` arrays).

Open below a floor: a contact counts as open while δ^(n−1) < FORCE_LAW_FLOOR =
1e-200 (δ < 1e-133 mm for Hertz), so that the super-exponentially small
precursor ahead of a pulse never forms subnormal numbers (kernel.py).

Units: δ in mm, δ̇ in mm/µs, k in kN/mm^(n−1), c in kN·µs/mm^(n−1), γ in kN·µs/mm = mg/µs = kg/s,
F in kN.
"""
from __future__ import annotations

import math

import numba

from .restitution import located_factor, seed_factor

#: A contact is open while δ^(n−1) is below this (no subnormal numbers are formed).
FORCE_LAW_FLOOR = 1.0e-200


def open_below(exponent: float) -> float:
    """Overlap δ_open (mm) below which a contact counts as open: δ_open^(n−1) = FORCE_LAW_FLOOR."""
    return FORCE_LAW_FLOOR ** (1.0 / (exponent - 1.0))


#: Forms of δ^(n−1) (:func:`law_form`): ``pow`` in general, exact cheap forms for n = 5/2, 2, 3.
POW, HERTZ, LINEAR, QUADRATIC = 0, 1, 2, 3


def law_form(exponent: float) -> int:
    """The cheapest exact form of δ^(n−1) for this n (a compile-time constant of the kernels)."""
    return {2.5: HERTZ, 2.0: LINEAR, 3.0: QUADRATIC}.get(float(exponent), POW)


@numba.njit(inline="always")
def power_law(d, form, m):
    """δ^m = δ^(n−1) for δ ≥ 0 in the given form (δ·√δ for Hertz: no ``pow``)."""
    if form == HERTZ:
        return d * math.sqrt(d)
    elif form == LINEAR:
        return d
    elif form == QUADRATIC:
        return d * d
    return d**m


@numba.njit(inline="always")
def rate_law(d, form, m):
    """δ^(n−2) = d(δ^(n−1))/dδ / (n − 1) for δ ≥ 0 (0 for an open contact; n ≥ 2)."""
    if form == HERTZ:
        return math.sqrt(d)
    elif form == LINEAR:
        return 1.0 if d > 0.0 else 0.0
    elif form == QUADRATIC:
        return d
    return d ** (m - 1.0)


#: ``contact.damping`` as the kernels' compile-time constant.
NO_DAMPING, KUWABARA_KONO, LINEAR_DASHPOT = 0, 1, 2
DAMPING = {"none": NO_DAMPING, "kuwabara-kono": KUWABARA_KONO, "linear": LINEAR_DASHPOT}


@numba.njit(inline="always")
def contact(d, k, p1, p2, phi, keep, form, m, floor, lossy, correct, damping, c, rate):
    """(F, δ, φ_new, F_loading) of one contact at overlap ``d`` (module docstring).

    ``k = n·a``; (p1, p2, phi) the contact's history (restitution.py; unused
    when lossless); ``keep = 1 − ω``. ``form``, ``m = n − 1``, ``floor =
    open_below(n)``, ``lossy`` (ω > 0), ``correct`` (the located switch's
    turn correction; False for the seed rule, or where the caller has checked
    that no contact turns) and ``damping`` (NO_DAMPING, KUWABARA_KONO,
    LINEAR_DASHPOT; never with lossy) are compile-time constants at every
    call site; ``c`` the dashpot coefficient and ``rate`` = δ̇ are used only
    when damped. F_loading = k·δ^(n−1) is the elastic branch (potential
    F_loading·δ/n). The caller stores the new history (δ, p1, φ_new) when lossy.
    """
    dd = d if d > floor else 0.0
    loading = k * power_law(dd, form, m)
    f = loading
    new = phi
    if lossy:
        if correct:
            factor, new = located_factor(dd, p1, p2, phi, keep)
        else:
            factor = seed_factor(dd, p1, keep)
            new = factor
        f = loading * factor
    if damping == KUWABARA_KONO:
        f = max(loading + c * rate_law(dd, form, m) * rate, 0.0)
    elif damping == LINEAR_DASHPOT:
        f = max(loading + (c * rate if dd > 0.0 else 0.0), 0.0)
    return f, dd, new, loading
