"""Walton–Braun restitution (seed §1.3.3, Appendix A).

While a contact unloads its force is (1 − ω) times the loading law:
F = (1 − ω)·n·a·δ^(n−1) when δ has not grown since the previous force
evaluation (the seed compares ``overbefore < over``), F = n·a·δ^(n−1) while it
compresses. ω = 0 is elastic and compiles no unloading branch at all.
"""
from __future__ import annotations

import numba


@numba.njit(inline="always")
def unloading_factor(overlap: float, previous: float, keep: float) -> float:
    """1 while compressing (overlap > previous), ``keep = 1 − ω`` otherwise."""
    return 1.0 if previous < overlap else keep
