"""Fluctuations of the system kinetic energy about its mean (seed §2.3.4).

With KE(t) the system kinetic energy as a fraction of the energy put in,

    F(t) = √((KE(t) − ⟨KE⟩)²) = |KE(t) − ⟨KE⟩|,   ⟨F⟩ = time mean of F,

and the seed's decay with the number of grains (eq. 2.13)

    ⟨F⟩(N) = A(n)·exp(−k(n)·N) + B(n),

with its fitted coefficient laws (eq. 2.14, ⟨k⟩ ≈ 0.3)

    A(n) = 0.2052·exp(−0.1898 n) + 0.04246,
    B(n) = −0.07877 + (0.1563 + 0.07877)/(1 + exp((3.673 − n)/2.216)).
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import curve_fit

#: Seed eq. 2.14 and the text after it.
SEED_K = 0.3
SEED_A = (0.2052, 0.1898, 0.04246)                 # α, β, γ of α·exp(−βn) + γ
SEED_B = (-0.07877, 0.1563, 3.673, 2.216)          # bottom, top, n½, width of the sigmoid


def fluctuation(ke_fraction: np.ndarray) -> np.ndarray:
    """F(t) = |KE(t) − ⟨KE⟩| of a (rows,) series of KE/E."""
    ke = np.asarray(ke_fraction, float)
    return np.abs(ke - ke.mean())


def mean_fluctuation(ke_fraction: np.ndarray) -> float:
    """⟨F⟩, the mean of :func:`fluctuation` over the samples."""
    return float(fluctuation(ke_fraction).mean())


def fluctuation_model(grains, amplitude, rate, plateau):
    """⟨F⟩ = A·exp(−k·N) + B (eq. 2.13)."""
    return amplitude * np.exp(-rate * np.asarray(grains, float)) + plateau


def fit_fluctuation_decay(grains: np.ndarray, mean_f: np.ndarray) -> tuple[float, float, float]:
    """(A, k, B) of eq. 2.13 by nonlinear least squares (scipy; the seed used Prism)."""
    n_grains, f = np.asarray(grains, float), np.asarray(mean_f, float)
    p0 = (max(f[0] - f[-1], 1e-6) * np.exp(0.3 * n_grains[0]), 0.3, f[-1])
    (a, k, b), _ = curve_fit(fluctuation_model, n_grains, f, p0=p0, maxfev=20000)
    return float(a), float(k), float(b)


def exponential_plateau(n, alpha, beta, gamma):
    """α·exp(−β n) + γ (the form of A(n), eq. 2.14; also A(n) of eq. 1.11)."""
    return alpha * np.exp(-beta * np.asarray(n, float)) + gamma


def fit_exponential_plateau(n: np.ndarray, y: np.ndarray, *, p0=None) -> tuple[float, float, float]:
    """(α, β, γ) of :func:`exponential_plateau` by least squares."""
    n, y = np.asarray(n, float), np.asarray(y, float)
    if p0 is None:
        p0 = ((y[0] - y[-1]) * np.exp(0.5 * n[0]), 0.5, y[-1])
    lower, upper = (-np.inf, 0.0, -np.inf), (np.inf, 10.0, np.inf)  # β ≥ 0: a decay, not a line
    p0 = (p0[0], min(max(p0[1], 1e-3), 9.9), p0[2])
    popt, _ = curve_fit(exponential_plateau, n, y, p0=p0, bounds=(lower, upper), maxfev=20000)
    return tuple(float(p) for p in popt)


def sigmoid(n, bottom, top, middle, width):
    """bottom + (top − bottom)/(1 + exp((n½ − n)/w)) (the form of B(n), eq. 2.14)."""
    return bottom + (top - bottom) / (1.0 + np.exp((middle - np.asarray(n, float)) / width))


def fit_sigmoid(n: np.ndarray, y: np.ndarray) -> tuple[float, float, float, float]:
    """(bottom, top, n½, w) of :func:`sigmoid` by least squares, started from the seed's values."""
    popt, _ = curve_fit(sigmoid, np.asarray(n, float), np.asarray(y, float), p0=SEED_B, maxfev=20000)
    return tuple(float(p) for p in popt)


def seed_fluctuation_amplitude(n):
    """The seed's A(n) (eq. 2.14)."""
    return exponential_plateau(n, *SEED_A)


def seed_fluctuation_plateau(n):
    """The seed's B(n) (eq. 2.14)."""
    return sigmoid(n, *SEED_B)


def seed_mean_fluctuation(n, grains):
    """The seed's full model ⟨F⟩(n, N) = A(n)·exp(−0.3 N) + B(n) (Fig. 2.24)."""
    return fluctuation_model(grains, seed_fluctuation_amplitude(n), SEED_K, seed_fluctuation_plateau(n))
