"""E_K and the force ratios over a grid of scene keys (seed Fig. 2.8, 2.9, 2.26, 3.3).

Every grid point runs to its first peaks. Two force ratios are reported:

- ``F_N``, the seed's (§2.3.2, Appendix E; :mod:`.forces`): the first peak of
  the net force pushing the tail grain into the wall over the first peak of the
  net force stopping the head grain, from the recorded ``contact_forces``
  sampled at every step. With it F_N ≈ 2·E_K, as the seed says (F_N/E_K ≈ 1.8
  for lossless chains, rising with ω; docs/figures.md);
- ``F_N_wall`` = F_out/F_in: the first peak of the force on the tail wall
  (``F_out_kN``, what a protected object feels) over F_in, the peak force the
  head grain (mass m₀, radius R₀, speed v) would put on the tail wall if it hit
  it directly, without the chain,

      F_in = n·a_w·δ_m^(n−1),  δ_m = (m₀ v²/(2a_w))^(1/n),  a_w = a_wall(R₀),

  the factor by which the chain reduces the force on the wall (≈ 3–4 E_K).

Both, like E_K, do not depend on grain size, material or speed. Without the
net forces (``net_forces=False``) the grid runs through the batched kernel
(:func:`discrete.solver.solve_many`), which gives the same E_K and F_out to
round-off.
"""
from __future__ import annotations

import itertools
import logging

import numpy as np

from taperchain.model.chain import Chain
from taperchain.model.hertz import peak_force_kN
from taperchain.model.units import mm_us

from ..problem import problem_of
from ..solver import solve, solve_many
from .forces import seed_force_ratio

log = logging.getLogger(__name__)

#: The quantities :func:`surface` returns with ``net_forces``; without, only the first three.
QUANTITIES = ("E_K", "F_out_kN", "F_N_wall", "F_N", "F_tail_net_kN", "F_head_net_kN")


def direct_hit_force_kN(chain, speed_mm_us: float, exponent: float) -> float:
    """F_in of the module docstring (kN): the head grain hitting the tail wall directly."""
    head = Chain(chain.radii_mm[:1], chain.material, "none", chain.tail_wall if chain.tail_wall != "none" else "elastic")
    return peak_force_kN(chain.masses_mg[0], head.wall_strength("tail"), speed_mm_us, exponent)


def recorded_forces_run(scene):
    """``solve`` of ``scene`` to its first peaks with ``contact_forces`` sampled at every time step."""
    dt = problem_of(scene).dt_us
    return solve(scene.replace(**{"outputs.interval_us": dt}), series=("contact_forces",))


def surface(base_scene, axes: dict[str, list], *, net_forces: bool = False) -> dict[str, np.ndarray]:
    """E_K, F_out_kN, F_N_wall (and with ``net_forces`` F_N and the net forces) on the grid of ``axes``.

    ``axes`` = {"section.key": values}; arrays of shape (len(values₁),
    len(values₂), …) in the order of ``axes``; points without a first peak
    (none expected) are NaN.
    """
    keys = list(axes)
    shape = tuple(len(axes[k]) for k in keys)
    names = QUANTITIES if net_forces else QUANTITIES[:3]
    out = {name: np.full(shape, np.nan) for name in names}
    indices = list(itertools.product(*(range(s) for s in shape)))
    scenes = [base_scene.replace(**{k: axes[k][i] for k, i in zip(keys, index)}) for index in indices]
    runs = [recorded_forces_run(s) for s in scenes] if net_forces else solve_many(scenes)
    for index, scene, run in zip(indices, scenes, runs):
        o = run.observables
        if o.E_K is not None:
            out["E_K"][index] = o.E_K
        if o.F_out_kN is not None:
            out["F_out_kN"][index] = o.F_out_kN
            f_in = direct_hit_force_kN(run.chain, mm_us(scene.impact.velocity_m_s), scene.contact.exponent)
            out["F_N_wall"][index] = o.F_out_kN / f_in
        if net_forces:
            forces = run.series["contact_forces"]
            ratio = seed_force_ratio(forces.values, forces.t_us)
            for name in ("F_N", "F_tail_net_kN", "F_head_net_kN"):
                out[name][index] = ratio[name]
    log.info("surface over %s: %d runs", ", ".join(keys), len(indices))
    return out
