"""Hard-sphere approximation (HSA) of the tapered chains, seed §2.2 and §3.2.

In the HSA the potential is infinitely steep (n → ∞) and there are no walls:
the impulse travels as a cascade of independent binary collisions, each grain
k moving with velocity v_k hitting grain k+1 at rest (seed §2.2, Wu's binary
collision model). Momentum and energy balance give, with μ = m_{k+1}/m_k,

    m_k v_k = m_k v'_k + m_{k+1} v'_{k+1},
    v_k² = v'_k² + μ v'_{k+1}² + Ẽ_L,     Ẽ_L = E_L v_k v'_{k+1}        (2.3, 2.8)

    ⇒  v'_{k+1}/v_k = (2μ − E_L) / (μ (1 + μ))                          (2.5, 2.9)

and the normalised kinetic energy of the tail grain after N − 1 collisions is

    E_K = KE_out/KE_in = (m_N/m_1) Π_k (v'_{k+1}/v_k)²
        = Π_k (2μ_k − E_L)² / (μ_k (1 + μ_k)²).                          (2.6, 3.1)

:func:`cascade_energy_ratio` evaluates this for any masses; the seed's closed
forms are its special cases. E_L is the seed's loss constant (dimensionless;
the loss per collision is ½ m_k E_L v_k v'_{k+1}); the cascade is physical
only for 0 ≤ E_L ≤ μ_k (beyond, the striker would pass through its target).
Results do not depend on grain size, material or impact speed.

    >>> round(float(simple_lossless(20, 0.0)), 12)
    1.0
    >>> round(float(decorated(5, 0.0, 0.7)), 12) == round(float(simple_lossless(5, 0.3)), 12)
    True
"""
from __future__ import annotations

import numpy as np


def cascade_velocity_ratios(masses, *, loss=0.0) -> np.ndarray:
    """(…, N−1) v'_{k+1}/v_k of each collision of the cascade (eq. 2.5, 2.9).

    ``masses`` (…, N), any units; ``loss`` = E_L (broadcast against (…)).
    """
    m = np.asarray(masses, dtype=float)
    mu = m[..., 1:] / m[..., :-1]
    loss = np.asarray(loss, dtype=float)[..., np.newaxis]
    return (2.0 * mu - loss) / (mu * (1.0 + mu))


def cascade_energy_ratio(masses, *, loss=0.0) -> np.ndarray:
    """E_K = (m_N/m_1)·(v'_N/v_1)² of the collision cascade (eq. 2.6, 3.1).

    ``masses`` (…, N) head first, any units; returns (…). N = 1 gives 1.
    """
    m = np.asarray(masses, dtype=float)
    ratios = cascade_velocity_ratios(m, loss=loss)
    return m[..., -1] / m[..., 0] * np.prod(ratios**2, axis=-1)


def _epsilon(taper, small_end):
    taper = np.asarray(taper, dtype=float)
    return 1.0 + taper if small_end else 1.0 - taper


def simple_lossless(grains, taper, *, small_end=False) -> np.ndarray:
    """Lossless STC, eq. 2.7: E_K = {4ε³/(1 + ε³)²}^(N−1), ε = 1 − q.

    ``small_end``: the impulse enters the small end, r_{i+1} = (1 + q) r_i
    (seed Fig. 2.3), the same derivation with ε = 1 + q. Broadcasts N and q.
    """
    e3 = _epsilon(taper, small_end) ** 3
    return (4.0 * e3 / (1.0 + e3) ** 2) ** (np.asarray(grains) - 1)


def simple_lossy(grains, taper, loss, *, small_end=False) -> np.ndarray:
    """Lossy STC, eq. 2.10: E_K = {(2ε³ − E_L)² / (ε³ (1 + ε³)²)}^(N−1).

    ε = 1 − q (or 1 + q with ``small_end``, Fig. 2.3); E_L = ``loss``,
    physical for 0 ≤ E_L ≤ ε³. E_L = 0 gives eq. 2.7. Broadcasts N, q, E_L.
    """
    e3 = _epsilon(taper, small_end) ** 3
    loss = np.asarray(loss, dtype=float)
    return ((2.0 * e3 - loss) ** 2 / (e3 * (1.0 + e3) ** 2)) ** (np.asarray(grains) - 1)


def decorated(grains, taper, interstitial) -> np.ndarray:
    """Decorated chain (DTC), eq. 3.20-3.25, N odd, q_d = ``taper``, f = ``interstitial``.

    Masses in units of the head grain (eq. 3.3): large grains ε^{3(j−1)},
    j = 1 … (N+1)/2, ε = 1 − q_d; every interstitial A = f³ ε^{3(N−1)/2}.
    Each pair of collisions (large j → interstitial → large j+1) gives

        v'_N/v_1 = Π_{j=1}^{(N−1)/2} [2ε^{3(j−1)}/(A + ε^{3(j−1)})]·[2A/(ε^{3j} + A)]   (3.20)

    and with m_N/m_1 = ε^{3(N−1)/2} (3.24)

        E_K = (4Aε^{3/2})^{N−1} {Π_j ε^{3(j−1)} / ((A + ε^{3(j−1)})(ε^{3j} + A))}².   (3.25)

    Broadcasts N, q_d and f.
    """
    n, q, f = np.broadcast_arrays(np.asarray(grains), np.asarray(taper, dtype=float),
                                  np.asarray(interstitial, dtype=float))
    if np.any(n % 2 != 1):
        raise ValueError("decorated chains need an odd number of grains N")
    eps = 1.0 - q
    pairs = (n - 1) // 2
    big_a = f**3 * eps ** (3.0 * pairs)
    product = np.ones(n.shape)
    for j in range(1, int(pairs.max(initial=0)) + 1):
        term = eps ** (3 * (j - 1)) / ((big_a + eps ** (3 * (j - 1))) * (eps ** (3 * j) + big_a))
        product = np.where(j <= pairs, product * term, product)
    return (4.0 * big_a * eps**1.5) ** (n - 1) * product**2


def decorated_untapered(grains, interstitial) -> np.ndarray:
    """DTC at q_d = 0, eq. 3.26: E_K = {4f³/(f³ + 1)²}^(N−1).

    This is eq. 2.7 with f ↔ 1 − q_s at the same N: the chain 1, f, 1, f, …
    has N − 1 collisions each passing 4f³/(1 + f³)² of the energy, whether the
    light grain hits the heavy one or the reverse.
    """
    f3 = np.asarray(interstitial, dtype=float) ** 3
    return (4.0 * f3 / (f3 + 1.0) ** 2) ** (np.asarray(grains) - 1)


def decorated_masses(grains: int, taper: float, interstitial: float) -> np.ndarray:
    """(N,) DTC masses relative to the head grain (eq. 3.3)."""
    pairs = (grains - 1) // 2
    eps3 = (1.0 - taper) ** 3
    m = np.full(grains, interstitial**3 * eps3**pairs)
    m[0::2] = eps3 ** np.arange(pairs + 1)
    return m
