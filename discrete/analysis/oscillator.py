"""One grain between two walls: the half period (seed §1.4.1, eq. 1.7–1.11).

A grain just touching both walls and given a speed v oscillates: it presses
into one wall (V = a·δⁿ), comes back through its start at −v and presses into
the other. Half a period is one wall contact. From the first integral
(eq. 1.8) and the quarter-period integral (eq. 1.9), in physical units,

    δ_m = (m v²/(2a))^(1/n),
    T/2 = 2·I(n)·δ_m/v = 2·I(n)·(m/(2a))^(1/n) · v^(−(n−2)/n),
    I(n) = ∫₀¹ du/√(1 − uⁿ) = √π·Γ(1 + 1/n)/Γ(1/2 + 1/n),

so T/2 = A(n)·v^(−x(n)) with x(n) = (n − 2)/n exactly (eq. 1.10, 1.11).
For n = 2 this is T = 2π·√(m/(2a)), the harmonic period.

Units: mass mg, strength kN/mmⁿ, speed mm/µs, time µs.
"""
from __future__ import annotations

import math

import numpy as np


def quarter_period_integral(exponent: float) -> float:
    """I(n) = ∫₀¹ du/√(1 − uⁿ) = √π Γ(1 + 1/n)/Γ(1/2 + 1/n)."""
    return math.sqrt(math.pi) * math.gamma(1.0 + 1.0 / exponent) / math.gamma(0.5 + 1.0 / exponent)


def half_period_exact_us(mass_mg: float, strength: float, speed_mm_us: float, exponent: float) -> float:
    """T/2 from eq. 1.9 for one grain on a wall of strength a (see module docstring)."""
    overlap = (mass_mg * speed_mm_us**2 / (2.0 * strength)) ** (1.0 / exponent)
    return 2.0 * quarter_period_integral(exponent) * overlap / speed_mm_us


def half_periods_us(t_us: np.ndarray, displacement_mm: np.ndarray) -> np.ndarray:
    """Intervals between successive zero crossings of the displacement from the start.

    The grain passes its start position once per half period; crossings are
    located by linear interpolation between samples (the t = 0 start counts).
    """
    t, u = np.asarray(t_us, float), np.asarray(displacement_mm, float)
    sign = np.sign(u[1:])
    j = np.nonzero(sign[1:] * sign[:-1] < 0)[0] + 1  # u changes sign between samples j and j+1
    crossings = t[j] - u[j] * (t[j + 1] - t[j]) / (u[j + 1] - u[j])
    return np.diff(np.concatenate(([t[0]], crossings)))


def fit_power_law(speed: np.ndarray, half_period: np.ndarray) -> tuple[float, float]:
    """(A, x) of T/2 = A·v^(−x) by a straight line in log–log coordinates."""
    slope, intercept = np.polyfit(np.log(speed), np.log(half_period), 1)
    return float(np.exp(intercept)), float(-slope)
