"""The automatic time step: a fixed fraction of the shortest contact time.

The contact time of every pair and wall of the chain is that of an isolated
collision of its reduced mass, t_c = 2·I(n)·δ_m/v with δ_m = (m*v²/(2a))^(1/n)
(:func:`taperchain.model.hertz.contact_time_us`; for Hertz
t_c = 2.868·(m*²/(R*·E*²·v))^(1/5)). The closing speed of every contact is taken as the highest
grain speed the lossless hard-sphere cascade predicts (seed eq. 2.5:
v_{i+1} = 2 m_i/(m_i + m_{i+1})·v_i, never below the impact speed), which is
conservative: t_c ∝ v^(−(n−2)/n) shrinks only weakly with speed.

Under a preload F0 (preload.py) a contact is also a spring of tangent
stiffness k_lin about its static overlap, and a small pulse rings it at
ω = √(k_lin/m*): its contact time is then taken as the shorter of the Hertz
t_c and the half-period π/ω (without a preload nothing changes).

``dt = fraction × min t_c``. The default fraction (``run.contact_time_fraction``,
1/1500) keeps E_K within 1e-6 of a dt = 1e-5 µs run for the seed's whole
chapter-2 grid and the decorated chains of chapter 3 (``taperchain accuracy``
and ``tests/discrete/test_accuracy.py`` show it).

Units: mm, µs, mg.
"""
from __future__ import annotations

import math

import numpy as np

from taperchain.model.chain import Chain, cascade_speeds  # noqa: F401  (cascade_speeds: used here, re-exported)
from taperchain.model.hertz import contact_time_us

from .preload import tangent_stiffness_kN_mm


def contact_times_us(chain: Chain, speed_mm_us: float, exponent: float, preload_kN: float = 0.0) -> np.ndarray:
    """Contact time of every pair and present wall at the chain's top speed (under F0: or π/ω if shorter)."""
    m = chain.masses_mg
    top = max(speed_mm_us, float(cascade_speeds(m, speed_mm_us).max()))
    contacts = [(m[i] * m[i + 1] / (m[i] + m[i + 1]), a) for i, a in enumerate(chain.pair_strengths)]
    for end, mass in (("head", m[0]), ("tail", m[-1])):
        a = chain.wall_strength(end)
        if a > 0.0:
            contacts.append((mass, a))
    times = [contact_time_us(mass, a, top, exponent) for mass, a in contacts]
    if preload_kN > 0.0:
        times = [min(t, math.pi * math.sqrt(mass / tangent_stiffness_kN_mm(preload_kN, a, exponent)))
                 for t, (mass, a) in zip(times, contacts)]
    return np.array(times)


def auto_timestep_us(chain: Chain, speed_mm_us: float, exponent: float, fraction: float,
                     preload_kN: float = 0.0) -> float:
    """dt = fraction × shortest contact time (the ``"auto"`` time step)."""
    times = contact_times_us(chain, speed_mm_us, exponent, preload_kN)
    if times.size == 0:  # a single grain with no walls never collides
        return fraction * 1.0
    return fraction * float(times.min())


def stability_limit_us(chain: Chain, speed_mm_us: float, exponent: float, preload_kN: float = 0.0) -> float:
    """Largest time step we accept: a tenth of the shortest contact time.

    Verlet on a contact resolved by fewer than ~10 steps loses energy by tens
    of per cent or lets grains pass through each other; such a step is refused.
    """
    times = contact_times_us(chain, speed_mm_us, exponent, preload_kN)
    return 0.1 * float(times.min()) if times.size else math.inf
