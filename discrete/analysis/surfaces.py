"""E_K and F_out over a grid of scene keys (seed Fig. 2.8, 2.9, 2.26, 3.3).

One :func:`discrete.solver.solve` per grid point, each run stopping at the
first peaks. :func:`surface` is the one place a parallel sweep engine would
plug in.

Force normalisation (our choice; the seed's Appendix E says only that each
chain is normalised by itself, and its F_N ≈ 2·E_K is not reproduced by any
normalisation we tried): F_N = F_out/F_in with F_in the peak force the head
grain (mass m₀, radius R₀, speed v) would put on the tail wall if it hit it
directly, without the chain,

    F_in = n·a_w·δ_m^(n−1),  δ_m = (m₀ v²/(2a_w))^(1/n),  a_w = a_wall(R₀),

so F_N is the factor by which the chain reduces the force on the wall and,
like E_K, does not depend on grain size, material or speed.
"""
from __future__ import annotations

import itertools
import logging

import numpy as np

from taperchain.model.chain import Chain
from taperchain.model.hertz import peak_force_kN
from taperchain.model.units import mm_us

from ..solver import solve

log = logging.getLogger(__name__)


def direct_hit_force_kN(chain, speed_mm_us: float, exponent: float) -> float:
    """F_in of the module docstring (kN): the head grain hitting the tail wall directly."""
    head = Chain(chain.radii_mm[:1], chain.material, "none", chain.tail_wall if chain.tail_wall != "none" else "elastic")
    return peak_force_kN(chain.masses_mg[0], head.wall_strength("tail"), speed_mm_us, exponent)


def surface(base_scene, axes: dict[str, list]) -> dict[str, np.ndarray]:
    """E_K, F_out_kN and F_N on the grid spanned by ``axes`` = {"section.key": values}.

    Returns arrays of shape (len(values₁), len(values₂), …) in the order of
    ``axes``; points that have no first peak (none expected) are NaN.
    """
    keys = list(axes)
    shape = tuple(len(axes[k]) for k in keys)
    e_k, f_out, f_n = (np.full(shape, np.nan) for _ in range(3))
    for index in itertools.product(*(range(s) for s in shape)):
        scene = base_scene.replace(**{k: axes[k][i] for k, i in zip(keys, index)})
        run = solve(scene)
        o = run.observables
        if o.E_K is not None:
            e_k[index] = o.E_K
        if o.F_out_kN is not None:
            f_out[index] = o.F_out_kN
            f_in = direct_hit_force_kN(run.chain, mm_us(scene.impact.velocity_m_s), scene.contact.exponent)
            f_n[index] = o.F_out_kN / f_in
    log.info("surface over %s: %d runs", ", ".join(keys), e_k.size)
    return {"E_K": e_k, "F_out_kN": f_out, "F_N": f_n}
