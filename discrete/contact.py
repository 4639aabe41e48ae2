"""The overlap force law as small compiled kernels (seed eq. 1.3-1.6).

V(δ) = a·δⁿ and F(δ) = n·a·δ^(n−1) for δ > 0, zero otherwise. The solver keeps
k = n·a per contact, so a kernel only evaluates δ^(n−1). :func:`power_law`
returns the cheapest exact form for the scene's n: δ·√δ for Hertz (n = 5/2,
no ``pow``), δ for n = 2, δ² for n = 3, ``δ**(n−1)`` otherwise.

Units: δ in mm, a in kN/mmⁿ, F in kN, V in J (kN·mm).
"""
from __future__ import annotations

import math

import numba


def power_law(exponent: float):
    """A compiled δ ↦ δ^(n−1) for δ > 0, specialised for n."""
    if exponent == 2.5:
        @numba.njit(inline="always")
        def law(d):
            return d * math.sqrt(d)
    elif exponent == 2.0:
        @numba.njit(inline="always")
        def law(d):
            return d
    elif exponent == 3.0:
        @numba.njit(inline="always")
        def law(d):
            return d * d
    else:
        m = exponent - 1.0

        @numba.njit(inline="always")
        def law(d):
            return d**m
    return law


def pair_prefactors(strengths, exponent: float):
    """k = n·a, the force prefactor of each contact (kN/mm^(n−1))."""
    return exponent * strengths
