"""Velocity distributions and Gaussian fits (seed §2.3.4, Fig. 2.15, 2.16, 2.25).

The seed bins each grain's velocity over a long (10 ms) run into 50 bins
on [−0.01, 0.01] mm/µs (= ±10 m/s) and overlays a Gaussian

    g(v) = A·exp(−(v − μ)²/(2σ²)).

The relaxation of |v|max(t) is fitted (eq. 2.15, sign as intended: a decay
centred on t = 0) by

    Y(t) = A + B·exp(−½ (t/σ)²).
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import curve_fit


def gaussian(x, amplitude, mean, sigma):
    """A·exp(−(x − μ)²/(2σ²))."""
    return amplitude * np.exp(-0.5 * ((x - mean) / sigma) ** 2)


def velocity_histogram(v_m_s: np.ndarray, *, bins: int = 50, limit_m_s: float = 10.0):
    """(centres, counts) of the samples on [−limit, limit] in ``bins`` equal bins."""
    counts, edges = np.histogram(np.asarray(v_m_s).ravel(), bins=bins, range=(-limit_m_s, limit_m_s))
    return 0.5 * (edges[:-1] + edges[1:]), counts.astype(float)


def fit_gaussian(centres: np.ndarray, counts: np.ndarray) -> tuple[float, float, float]:
    """Least-squares (A, μ, σ) of :func:`gaussian` to a histogram; σ > 0."""
    x, y = np.asarray(centres, float), np.asarray(counts, float)
    total = y.sum()
    mean0 = float((x * y).sum() / total) if total > 0 else 0.0
    sigma0 = float(np.sqrt((y * (x - mean0) ** 2).sum() / total)) if total > 0 else 1.0
    p0 = (max(y.max(), 1e-12), mean0, max(sigma0, 1e-6 * (x.max() - x.min())))
    (a, mu, sigma), _ = curve_fit(gaussian, x, y, p0=p0, maxfev=20000)
    return float(a), float(mu), float(abs(sigma))


def relaxation_model(t, offset, amplitude, sigma):
    """Y = A + B·exp(−½ (t/σ)²) (eq. 2.15)."""
    return offset + amplitude * np.exp(-0.5 * (t / sigma) ** 2)


def fit_relaxation(t_us: np.ndarray, y: np.ndarray) -> tuple[float, float, float]:
    """(A, B, σ_us) of eq. 2.15 fitted to |v|max(t)."""
    t, y = np.asarray(t_us, float), np.asarray(y, float)
    tail = float(np.median(y[-max(1, y.size // 10):]))
    p0 = (tail, float(y[0] - tail), 0.3 * float(t[-1]))
    (a, b, s), _ = curve_fit(relaxation_model, t, y, p0=p0, maxfev=20000)
    return float(a), float(b), float(abs(s))
