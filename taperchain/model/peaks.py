"""First peaks located between two time steps, for every solver alike.

A solver that steps in time brackets a peak by two consecutive states and
hands both here; the peak is then located on the cubic Hermite interpolant
through them (values and derivatives at both ends), accurate to O(dt⁴) and
independent of where the steps happen to fall:

- a grain's kinetic energy ½·m·v(t)², with dv/dt = a: the peak is at the zero
  of a on the interpolant of v (:func:`kinetic_energy_peak`);
- a wall overlap u(t), with du/dt = v: the peak overlap at the zero of v
  (:func:`overlap_peak`), whose force is k·u_max^(n−1) for a power law.

A quantity known only by its values (a net force m·a, whose rate is not
stepped) is bracketed by three consecutive samples and its extremum taken at
the vertex of the parabola through them (:func:`parabola_extremum`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

#: A first peak counts only above this fraction of the input kinetic energy, so that
#: round-off-level motion ahead of a pulse is never taken for the pulse (seed §2.3.2).
PEAK_THRESHOLD = 1.0e-6


@dataclass(frozen=True)
class Bracket:
    """Two consecutive states around a peak: value y and slope dy/dt at steps ``step − 1`` and ``step``."""

    step: int
    y0: float
    slope0: float
    y1: float
    slope1: float


def hermite_extremum(y0: float, d0: float, y1: float, d1: float, h: float) -> tuple[float, float]:
    """Extremum of the cubic Hermite interpolant on [0, h] whose slope goes d0 → d1.

    Returns (τ, y(τ)) with 0 ≤ τ ≤ h. The slope is the quadratic
    p'(s) = A s² + B s + C in s = τ/h; its root in [0, 1] is taken.
    """
    # p(s) = y0 + h d0 s + (3Δ - h(2 d0 + d1)) s² + (h(d0 + d1) - 2Δ) s³, Δ = y1 - y0
    delta = y1 - y0
    c2 = 3.0 * delta - h * (2.0 * d0 + d1)
    c3 = h * (d0 + d1) - 2.0 * delta
    qa, qb, qc = 3.0 * c3, 2.0 * c2, h * d0
    roots = []
    if abs(qa) < 1e-300:
        if qb != 0.0:
            roots.append(-qc / qb)
    else:
        disc = max(qb * qb - 4.0 * qa * qc, 0.0)
        sq = math.sqrt(disc)
        # numerically stable pair of roots
        q = -0.5 * (qb + math.copysign(sq, qb))
        if q != 0.0:
            roots += [q / qa, qc / q]
        else:
            roots.append(0.0)
    inside = sorted(s for s in roots if -1e-12 <= s <= 1.0 + 1e-12)
    s = min(max(inside[0] if inside else (0.0 if abs(d0) < abs(d1) else 1.0), 0.0), 1.0)
    value = y0 + h * d0 * s + c2 * s * s + c3 * s**3
    return s * h, value


@dataclass(frozen=True)
class Samples:
    """Three consecutive samples y at steps ``step − 2``, ``step − 1``, ``step``, the middle one extreme."""

    step: int
    y0: float
    y1: float
    y2: float


def parabola_extremum(samples: Samples, *, dt_us: float) -> tuple[float, float]:
    """(time µs, value) at the vertex of the parabola through three equally spaced samples.

    With curvature c = y0 − 2y1 + y2 the vertex is s = (y0 − y2)/(2c) steps after
    the middle sample (|s| ≤ ½ when the middle one is the extreme) and its value
    y1 − (y0 − y2)²/(8c).
    """
    c = samples.y0 - 2.0 * samples.y1 + samples.y2
    s = 0.0 if c == 0.0 else min(max(0.5 * (samples.y0 - samples.y2) / c, -0.5), 0.5)
    value = samples.y1 - 0.125 * (samples.y0 - samples.y2) ** 2 / c if c != 0.0 else samples.y1
    return (samples.step - 1 + s) * dt_us, value


def kinetic_energy_peak(bracket: Bracket, *, mass_mg: float, dt_us: float) -> tuple[float, float]:
    """(time µs, ½·m·v_peak² J) of a kinetic-energy peak bracketed in (v, a)."""
    tau, v_peak = hermite_extremum(bracket.y0, bracket.slope0, bracket.y1, bracket.slope1, dt_us)
    return (bracket.step - 1) * dt_us + tau, 0.5 * mass_mg * v_peak**2


def overlap_peak(bracket: Bracket, *, dt_us: float) -> tuple[float, float]:
    """(time µs, u_max mm) of an overlap peak bracketed in (u, v)."""
    tau, u_peak = hermite_extremum(bracket.y0, bracket.slope0, bracket.y1, bracket.slope1, dt_us)
    return (bracket.step - 1) * dt_us + tau, u_peak
