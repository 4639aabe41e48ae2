"""Energy partition and the virial theorem (seed §2.3.3, §2.3.4).

For a potential homogeneous of degree n (V ∝ δⁿ) the time averages obey the
virial theorem ½·n·⟨PE⟩ = ⟨KE⟩; with ⟨KE⟩ + ⟨PE⟩ = E,

    ⟨KE⟩/E = n/(n + 2)                      (seed eq. 2.11)

and, if it is shared equally among N grains, (n/(n + 2))/N per grain (eq. 2.12).

Arrays: ``t_us`` (rows,), system energies (rows,), per-grain ``ke_J`` and
``v_m_s`` (rows × N): the ``values`` of the ``energy``, ``kinetic_energy`` and
``velocities`` series of a :class:`taperchain.model.run.Run`.
"""
from __future__ import annotations

import numpy as np


def virial_kinetic_fraction(exponent: float) -> float:
    """⟨KE⟩/E = n/(n + 2) (eq. 2.11)."""
    return exponent / (exponent + 2.0)


def virial_per_grain(exponent: float, grains: int) -> float:
    """⟨KE_i⟩/E = (n/(n + 2))/N (eq. 2.12)."""
    return virial_kinetic_fraction(exponent) / grains


def energy_partition(kinetic_J: np.ndarray, potential_J: np.ndarray, total_J: float) -> tuple[np.ndarray, np.ndarray]:
    """(KE/E, PE/E) at every sample; ``total_J`` is the energy put in (KE_in)."""
    return np.asarray(kinetic_J) / total_J, np.asarray(potential_J) / total_J


def time_average(values: np.ndarray, t_us: np.ndarray, *, start_us: float = 0.0, stop_us: float | None = None):
    """Trapezoidal time average of ``values`` (rows, ...) over [start, stop]."""
    t = np.asarray(t_us)
    keep = (t >= start_us) & (t <= (t[-1] if stop_us is None else stop_us))
    tk, vk = t[keep], np.asarray(values)[keep]
    if tk.size < 2:
        return vk.mean(axis=0)
    w = np.gradient(tk)  # trapezoid weights for uniform and near-uniform sampling
    w[0], w[-1] = 0.5 * (tk[1] - tk[0]), 0.5 * (tk[-1] - tk[-2])
    return np.tensordot(w, vk, axes=(0, 0)) / (tk[-1] - tk[0])


def grain_average_upto(ke_J: np.ndarray, t_us: np.ndarray, stop_us: float, total_J: float) -> np.ndarray:
    """(N,) time-averaged KE of each grain over [0, stop], as a fraction of E (Fig. 2.19–2.21)."""
    return time_average(ke_J, t_us, stop_us=stop_us) / total_J


def snapshot(values: np.ndarray, t_us: np.ndarray, at_us: float) -> np.ndarray:
    """(N,) per-grain values linearly interpolated to time ``at_us`` (Fig. 2.13, 3.4)."""
    t = np.asarray(t_us)
    j = int(np.clip(np.searchsorted(t, at_us), 1, t.size - 1))
    s = (at_us - t[j - 1]) / (t[j] - t[j - 1])
    return (1.0 - s) * values[j - 1] + s * values[j]


def max_speed(v_m_s: np.ndarray) -> np.ndarray:
    """(rows,) |v|max over the grains at every sample (Fig. 2.25)."""
    return np.max(np.abs(v_m_s), axis=1)


#: Width of a Hertz solitary wave in grains (Nesterenko: ≈ 5 diameters; seed §2.3.1: "closer to 5 or 7").
SOLITARY_WAVE_GRAINS = 5
#: The pulse has reached the tail wall once the wall's force exceeds this fraction of its first peak.
ARRIVAL_FRACTION = 0.01


def transit_window_us(t_us: np.ndarray, ke_J: np.ndarray, tail_wall_kN: np.ndarray, first_wall_peak_kN: float | None,
                      *, formed_after: int = SOLITARY_WAVE_GRAINS,
                      arrival_fraction: float = ARRIVAL_FRACTION) -> tuple[float, float]:
    """(start, stop) µs of the pulse's transit of a chain, between the walls (seed §2.3.3, Fig. 2.11).

    start: the first kinetic-energy peak of grain ``formed_after`` + 1 — the
    pulse has travelled one solitary-wave width from the head, so the wave has
    formed and the head's residual motion is behind it; stop: the tail-wall
    force first exceeds ``arrival_fraction`` of its first peak — the pulse
    reaches the tail and the wall starts to store its energy as potential energy.
    In between, the system's KE/E is that of a travelling wave (the seed's
    "55–57 % kinetic"), untouched by either wall. ``ke_J`` (rows × N),
    ``tail_wall_kN`` (rows,) on ``t_us``; NaNs where the chain is too short or
    the pulse does not arrive in the record.
    """
    from .forces import first_maximum

    t = np.asarray(t_us, float)
    ke = np.asarray(ke_J, float)
    if ke.shape[1] <= formed_after + 1:
        return float("nan"), float("nan")
    j = first_maximum(ke[:, formed_after])
    start = float(t[j]) if j is not None else float("nan")
    if first_wall_peak_kN is None:     # the pulse never reached the tail wall in the run
        return start, float("nan")
    arrived = np.flatnonzero(np.asarray(tail_wall_kN, float) > arrival_fraction * first_wall_peak_kN)
    stop = float(t[arrived[0]]) if arrived.size else float("nan")
    return start, stop
