"""The one contact law of the discrete solver, as small compiled scalar functions.

Both the single-chain kernel (kernel.py) and the batched one (batch.py) call
:func:`build_contact`'s function for every pair and wall contact; they differ
only in where they keep the state. The law (seed eq. 1.3–1.6, §1.3.3)::

    F(δ) = k·δ^(n−1)·φ   for δ > δ_open, else 0,       k = n·a,

with φ = 1 when lossless and the Walton–Braun unloading factor of
restitution.py otherwise. :func:`power_law` evaluates δ^(n−1) in the cheapest
exact form for the scene's n: δ·√δ for Hertz (n = 5/2, no ``pow``), δ for
n = 2, δ² for n = 3, ``δ**(n−1)`` otherwise.

Open below a floor: a contact counts as open while δ^(n−1) < FORCE_LAW_FLOOR =
1e-200 (δ < 1e-133 mm for Hertz), so that the super-exponentially small
precursor ahead of a pulse never forms subnormal numbers (kernel.py).

Units: δ in mm, k in kN/mm^(n−1), F in kN.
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
def contact(d, k, p1, p2, phi, keep, form, m, floor, lossy, correct):
    """(F, δ, φ_new, F_loading) of one contact at overlap ``d`` (module docstring).

    ``k = n·a``; (p1, p2, phi) the contact's history (restitution.py; unused
    when lossless); ``keep = 1 − ω``. ``form``, ``m = n − 1``, ``floor =
    open_below(n)``, ``lossy`` (ω > 0) and ``correct`` (the located switch's
    turn correction; False for the seed rule, or where the caller has checked
    that no contact turns) are compile-time constants at every call site.
    F_loading = k·δ^(n−1) is the loading branch (potential F_loading·δ/n).
    The caller stores the new history (δ, p1, φ_new) when lossy.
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
    return f, dd, new, loading
