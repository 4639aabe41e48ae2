"""Walton–Braun restitution (seed §1.3.3, Appendix A): the unloading factor of a contact.

While a contact unloads its force is (1 − ω) times the loading law:
F = (1 − ω)·n·a·δ^(n−1) when δ has not grown since the previous force
evaluation (the seed compares ``overbefore < over``), F = n·a·δ^(n−1) while it
compresses. ω = 0 is elastic and compiles no unloading branch at all
(contact_law.py).

The force jumps by ω·F at the turning point of δ. Switching at the first
force evaluation after the turn (the seed's rule, ``contact.unloading_switch
= "seed"``, :func:`seed_factor`) misplaces that jump by up to one step,
which makes a lossy run only first-order accurate in dt. The default
``"located"`` rule (:func:`located_factor`) places the turn on the parabola
through the last three overlaps and corrects the impulse of the force
evaluation that detects it, which restores second order:

In velocity Verlet the force F_m evaluated at t_m acts over the window
[t_m − h/2, t_m + h/2]. With the turn at t* = t_{m−1} + θh (the vertex of the
parabola through δ_{m−2}, δ_{m−1}, δ_m, θ ∈ [−½, 1]) the previous evaluation
used the old factor φ_old for part of its window that lies after the turn,
and the current window may still contain some of the old branch. Both are
accounted for exactly (to O(h²)) by the factor

    φ_m = φ_new + (φ_old − φ_new)·(θ − ½),

which is the seed's φ_new when the turn sits half-way (θ = ½). The same
formula covers the reverse switch (unloading → reloading).

A contact's history is (δ_{m−1}, δ_{m−2}, φ_{m−1}): rows :data:`H_PREV`,
:data:`H_PREV2`, :data:`H_FACTOR` of a (3, contacts) array (with a velocity-dependent ω also
its own 1 − ω and largest approach speed, :data:`H_KEEP`, :data:`H_VMAX`: contact_law.py); an open contact
has δ = 0 stored, and a switch right after closing (δ_{m−2} = 0) is not
corrected (F ≈ 0 there).
"""
from __future__ import annotations

import numba
import numpy as np

#: Rows of the per-contact history (H_KEEP, H_VMAX only with ω(v): contact_law.variable_contact_of).
H_PREV, H_PREV2, H_FACTOR, H_KEEP, H_VMAX = 0, 1, 2, 3, 4


@numba.njit(inline="always")
def seed_factor(overlap: float, previous: float, keep: float) -> float:
    """Seed rule: 1 while compressing (overlap > previous), ``keep = 1 − ω`` otherwise."""
    return 1.0 if previous < overlap else keep


@numba.njit(inline="always")
def may_turn(new: float, old: float, previous: float, previous2: float) -> bool:
    """True where the located rule corrects: the branch changes and the last two overlaps were closed."""
    return (new != old) & (previous > 0.0) & (previous2 > 0.0)


@numba.njit(inline="always")
def located_factor(overlap: float, previous: float, previous2: float, old: float, keep: float):
    """Located rule: (factor of this evaluation, new branch factor φ_new) from the history.

    ``previous``, ``previous2`` are δ_{m−1}, δ_{m−2}; ``old`` is φ_{m−1}.
    """
    new = seed_factor(overlap, previous, keep)
    factor = new
    if may_turn(new, old, previous, previous2):
        curvature = previous2 - 2.0 * previous + overlap
        if curvature != 0.0:
            theta = 0.5 * (previous2 - overlap) / curvature
            theta = min(max(theta, -0.5), 1.0)
            factor = new + (old - new) * (theta - 0.5)
    return factor, new


def new_history(contacts: int, *, variable: bool = False) -> np.ndarray:
    """History for ``contacts`` contacts, all open and loading: (3, contacts); (5, contacts) with ω(v)
    (keep = 1 and no approach speed yet)."""
    history = np.zeros((5 if variable else 3, contacts))
    history[H_FACTOR] = 1.0
    if variable:
        history[H_KEEP] = 1.0
    return history
