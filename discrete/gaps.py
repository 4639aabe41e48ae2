"""Contacts beyond the nearest neighbour: when the grains two places apart touch.

The discrete model lets a grain touch only its neighbours (and a wall only
the grain beside it). With tiny interstitials (small f) hit hard, the two
large grains beside an interstitial can close the gap between them — the
seed's own open question (§3.3.2: "possibility of multiple grains overlap for
very small f"). On the axis the overlap of grains i and i + 2 is

    δ_(i,i+2) = R_i + R_{i+2} − (z_{i+2} − z_i) = δ_(i,i+1) + δ_(i+1,i+2) − 2·R_{i+1}
              = u_i − u_{i+2} − 2·R_{i+1},

so it opens only once grain i + 1 is squeezed to nothing along the axis
(the sum of its two overlaps exceeds its diameter); likewise the head wall
and grain 1 (−u_1 − 2R_0) and grain N − 2 and the tail wall
(u_{N−2} + Δ − 2R_{N−1}). Long before that the Hertz law has left its
small-strain range, so the run is stopped there rather than continued with
invented contacts: the kernel returns the step, and the solver names the
grains, the time and the reason (solver.py; docs/discrete_features.md).

The watch costs a comparison per grain and step, so it is compiled in only
where an energy bound cannot rule it out (:func:`may_close`): no contact can
store more than the total energy E (kinetic + the preload's), so
a·δⁿ ≤ E, δ ≤ (E/a)^(1/n) for every contact, and no gap can close where the
two bounds beside every grain sum to less than its diameter. The bound is
taken with 2E (Verlet's energy error at the coarsest accepted step is far
smaller). None of the seed's chains at 10 m/s comes near it.

Layout (the kernels' ``features[F_GAP]``, N entries): j < N − 2 the grains
j and j + 2 (threshold 2R_{j+1}); N − 2 the head wall and grain 1 (2R_0);
N − 1 grain N − 2 and the tail wall (2R_{N−1}).

Units: mm, J.
"""
from __future__ import annotations

import numpy as np

from taperchain.model.chain import Chain

from .preload import contact_strengths

#: The energy bound is taken with this multiple of the total energy.
ENERGY_MARGIN = 2.0


def thresholds_mm(chain: Chain) -> np.ndarray:
    """(N,) the diameter of the grain between each second-neighbour pair, in the kernels' layout."""
    r = chain.radii_mm
    n = chain.grains
    out = np.full(n, np.inf)
    if n >= 2:
        out[:n - 2] = 2.0 * r[1:n - 1]
        out[n - 2] = 2.0 * r[0] if chain.head_wall != "none" else np.inf
        out[n - 1] = 2.0 * r[n - 1] if chain.tail_wall != "none" else np.inf
    return out


def overlap_bounds_mm(chain: Chain, exponent: float, energy_J: float) -> np.ndarray:
    """(N+1,) the largest overlap each contact (head wall, pairs, tail wall) can reach with energy E."""
    a = contact_strengths(chain)
    with np.errstate(divide="ignore"):
        return np.where(a > 0.0, (ENERGY_MARGIN * energy_J / np.where(a > 0.0, a, 1.0)) ** (1.0 / exponent), 0.0)


def may_close(chain: Chain, exponent: float, energy_J: float) -> bool:
    """False when no grain can be squeezed to nothing between its neighbours with energy E (module doc)."""
    if chain.grains < 2:
        return False
    bound = overlap_bounds_mm(chain, exponent, energy_J)
    squeeze = bound[:-1] + bound[1:]          # the two overlaps on grain j: contacts j and j + 1
    return bool(np.any(squeeze >= 2.0 * chain.radii_mm))


def describe(chain: Chain, which: int) -> str:
    """Which contact closed, in words (grains numbered from 1 at the head, as the outputs)."""
    n = chain.grains
    r = chain.radii_mm
    if which < n - 2:
        first, second, middle = f"grains {which + 1} and {which + 3}", which + 1, which + 2
    elif which == n - 2:
        first, middle = "the head wall and grain 2", 1
    else:
        first, middle = f"grain {n - 1} and the tail wall", n
    return (f"{first} overlap, grain {middle} (r = {r[middle - 1]:.4g} mm) squeezed to nothing between them, "
            "beyond the model (nearest-neighbour contacts only)")


def squeeze_ratio(chain: Chain, u_mm: np.ndarray, *, tail_offset_mm: float = 0.0) -> np.ndarray:
    """(rows, N) how far each grain is squeezed: (u_{j−1} − u_{j+1})/(2R_j) from displacements u (rows, N).

    The walls are the ghost neighbours u_{−1} = 0 and u_N = −Δ; an end grain
    without a wall has no second neighbour there (nan). 1 is where the grains
    (or wall) on either side of grain j touch: the kernels stop above it.
    """
    u = np.atleast_2d(np.asarray(u_mm, dtype=float))
    rows = len(u)
    head = np.zeros((rows, 1)) if chain.head_wall != "none" else np.full((rows, 1), np.nan)
    tail = np.full((rows, 1), -tail_offset_mm) if chain.tail_wall != "none" else np.full((rows, 1), np.nan)
    padded = np.concatenate((head, u, tail), axis=1)
    return (padded[:, :-2] - padded[:, 2:]) / (2.0 * chain.radii_mm[None, :])
