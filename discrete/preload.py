"""A chain pressed between its walls by a static force F0 (precompression), and its closed forms.

Nesterenko (Dynamics of Heterogeneous Materials, 2001, ch. 1) and Sen's
group study chains under a static force F0: it turns the "sonic vacuum" of a
just-touching chain into a weakly nonlinear medium with a finite sound speed.

Static equilibrium. With no motion every grain is balanced, so all N + 1
contacts (head wall, the N − 1 pairs, tail wall) carry the same force F0 and
each contact's overlap follows from its own law F = n·a·δ^(n−1)::

    δ0_c = (F0 / (n·a_c))^(1/(n−1)).

The walls keep their places and the head wall is where it was (z = 0): the
chain is compressed by moving the tail wall towards the head by the sum of
all overlaps, Δ = δ0_head + Σ δ0_pairs + δ0_tail. In the kernels'
coordinates (u = displacement from the just-touching start, kernel.py) the
grains then sit at

    u_0 = −δ0_head,   u_{i+1} = u_i − δ0_(i,i+1),

and the tail-wall overlap is u_{N−1} + Δ (Δ is the kernels' ``tail_offset``).
The impact starts from this state: the head grain gets v0, every other grain
is at rest.

Small-amplitude waves. About δ0 a contact is a spring of tangent stiffness

    k_lin = dF/dδ = (n − 1)·n·a·δ0^(n−2),

so a monodisperse chain of diameter d and mass m carries long waves at

    c0 = d·√(k_lin/m)

(for Hertz c0² = (3/2)·c²·ξ0^{1/2}, c² = 2E/(πρ(1 − ν²)), ξ0 = δ0/d).
Its solitary waves of peak overlap δ_m travel, in Nesterenko's long-wave
approximation (Nesterenko, Dynamics of Heterogeneous Materials, 2001, ch. 1;
n = 5/2), at

    V_s = c0 / (ξ_r − 1) · √( 4/15 · (3 + 2·ξ_r^{5/2} − 5·ξ_r) ),   ξ_r = δ_m/δ0.

It is the first integral of the travelling wave of ξ_tt = c²·(ξ^{3/2})_xx +
dispersion at its crest, V²(ξ_m − ξ0)²/2 = c²·[⅖(ξ_m^{5/2} − ξ0^{5/2}) −
ξ0^{3/2}(ξ_m − ξ0)]; it tends to c0 as ξ_r → 1 and to the sonic-vacuum wave
V_s = (4/5)^{2/5}·c^{4/5}·v_m^{1/5} (v_m = V_s·ξ_m) as ξ_r → ∞.

Units: mm, µs, mg, kN.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from taperchain.model.chain import Chain


@dataclass(frozen=True)
class Preload:
    """The static state of a chain under F0.

    force_kN : F0.
    overlaps_mm : (N+1,) δ0 of the head wall, the pairs (i, i+1), the tail wall (chain order).
    u_mm : (N,) the grains' displacements from the just-touching start.
    tail_offset_mm : Δ, how far the tail wall has moved towards the head.
    energy_J : Σ a·δ0ⁿ, the elastic energy stored at rest.
    """

    force_kN: float
    overlaps_mm: np.ndarray
    u_mm: np.ndarray
    tail_offset_mm: float
    energy_J: float


def contact_strengths(chain: Chain) -> np.ndarray:
    """(N+1,) a of the head wall, the pairs and the tail wall, in chain order."""
    return np.concatenate(([chain.wall_strength("head")], chain.pair_strengths, [chain.wall_strength("tail")]))


def static_overlap_mm(force_kN: float, strength, exponent: float):
    """δ0 = (F0/(n·a))^(1/(n−1)): the overlap at which a contact of strength a carries F0."""
    return (force_kN / (exponent * np.asarray(strength, dtype=float))) ** (1.0 / (exponent - 1.0))


def preloaded(chain: Chain, exponent: float, force_kN: float) -> Preload:
    """The static equilibrium of ``chain`` under F0 (needs both walls: their strengths are > 0)."""
    a = contact_strengths(chain)
    if np.any(a <= 0.0):
        raise ValueError("a preload needs both walls")
    overlaps = static_overlap_mm(force_kN, a, exponent)
    u = -np.cumsum(overlaps[:-1])          # u_0 = −δ0_head, u_{i+1} = u_i − δ0_(i,i+1)
    offset = float(overlaps.sum())
    energy = float(np.sum(a * overlaps**exponent))
    return Preload(float(force_kN), overlaps, u, offset, energy)


def tangent_stiffness_kN_mm(force_kN: float, strength: float, exponent: float) -> float:
    """k_lin = (n − 1)·n·a·δ0^(n−2) of a contact carrying F0."""
    d0 = float(static_overlap_mm(force_kN, strength, exponent))
    return (exponent - 1.0) * exponent * strength * d0 ** (exponent - 2.0)


def sound_speed_mm_us(chain: Chain, exponent: float, force_kN: float) -> float:
    """c0 = d·√(k_lin/m) of a monodisperse chain under F0 (its first pair's grains)."""
    k_lin = tangent_stiffness_kN_mm(force_kN, float(chain.pair_strengths[0]), exponent)
    return 2.0 * float(chain.radii_mm[0]) * math.sqrt(k_lin / float(chain.masses_mg[0]))


def nesterenko_speed_ratio(overlap_ratio):
    """V_s/c0 of the long-wave Hertz solitary wave against ξ_r = δ_m/δ0 > 1 (Nesterenko 2001, ch. 1)."""
    x = np.asarray(overlap_ratio, dtype=float)
    return np.sqrt(4.0 / 15.0 * (3.0 + 2.0 * x**2.5 - 5.0 * x)) / (x - 1.0)
