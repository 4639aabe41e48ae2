"""Walton–Braun restitution (seed §1.3.3, Appendix A).

While a contact unloads its force is (1 − ω) times the loading law:
F = (1 − ω)·n·a·δ^(n−1) when δ has not grown since the previous force
evaluation (the seed compares ``overbefore < over``), F = n·a·δ^(n−1) while it
compresses. ω = 0 is elastic and compiles no unloading branch at all.

The force jumps by ω·F at the turning point of δ. Switching at the first
force evaluation after the turn (the seed's rule, ``contact.unloading_switch
= "seed"``, :func:`unloading_factor`) misplaces that jump by up to one step,
which makes a lossy run only first-order accurate in dt. The default
``"located"`` rule (:func:`located_unloading_factor`) places the turn on the
parabola through the last three overlaps and corrects the impulse of the
force evaluation that detects it, which restores second order:

In velocity Verlet the force F_m evaluated at t_m acts over the window
[t_m − h/2, t_m + h/2]. With the turn at t* = t_{m−1} + θh (the vertex of the
parabola through δ_{m−2}, δ_{m−1}, δ_m, θ ∈ [−½, 1]) the previous evaluation
used the old factor φ_old for part of its window that lies after the turn,
and the current window may still contain some of the old branch. Both are
accounted for exactly (to O(h²)) by the factor

    φ_m = φ_new + (φ_old − φ_new)·(θ − ½),

which is the seed's φ_new when the turn sits half-way (θ = ½). The same
formula covers the reverse switch (unloading → reloading).
"""
from __future__ import annotations

import numba

#: Rows of the per-contact history of the located switch.
H_PREV, H_PREV2, H_FACTOR = 0, 1, 2


@numba.njit(inline="always")
def unloading_factor(overlap: float, previous: float, keep: float) -> float:
    """Seed rule: 1 while compressing (overlap > previous), ``keep = 1 − ω`` otherwise."""
    return 1.0 if previous < overlap else keep


@numba.njit(inline="always")
def located_unloading_factor(overlap: float, history, j: int, keep: float) -> float:
    """Located rule for contact ``j``; updates ``history[:, j]`` (δ_{m−1}, δ_{m−2}, φ_{m−1}).

    ``history`` is (3, contacts); an open contact has δ = 0 stored, and a
    switch right after closing (δ_{m−2} = 0) is not corrected (F ≈ 0 there).
    """
    p1 = history[H_PREV, j]
    p2 = history[H_PREV2, j]
    old = history[H_FACTOR, j]
    new = 1.0 if p1 < overlap else keep
    factor = new
    if new != old and p1 > 0.0 and p2 > 0.0:
        curvature = p2 - 2.0 * p1 + overlap
        if curvature != 0.0:
            theta = 0.5 * (p2 - overlap) / curvature
            theta = min(max(theta, -0.5), 1.0)
            factor = new + (old - new) * (theta - 0.5)
    history[H_PREV2, j] = p1
    history[H_PREV, j] = overlap
    history[H_FACTOR, j] = new
    return factor


def new_history(contacts: int):
    """History for ``contacts`` contacts, all open and loading: (3, contacts)."""
    import numpy as np

    history = np.zeros((3, contacts))
    history[H_FACTOR] = 1.0
    return history
