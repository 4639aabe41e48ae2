"""Closed forms of an elastic power-law contact (Hertz for n = 5/2), written once.

The overlap potential of a contact is V = a·δⁿ and its force F = n·a·δ^(n−1)
(seed eq. 1.3–1.6), with the seed's strength for every n

    a = 2/(5D)·√R*,   D = 3/4·((1 − ν₁²)/E₁ + (1 − ν₂²)/E₂) = 3/(4E*),     (1.5)

so that n = 5/2 is Hertz, F = (4/3)·E*·√R*·δ^{3/2}. A wall is a sphere of
infinite radius (§1.3.4): R* = R; an elastic wall of the grain's material has
the pair's D, a rigid wall only the grain's compliance (D/2).

An isolated collision of reduced mass m* closing at speed v conserves
½m*v² = a·δ_m^n, so

    δ_m = (m* v² / (2a))^(1/n),    t_c = 2·I(n)·δ_m / v,
    I(n) = ∫₀¹ du/√(1 − uⁿ) = √π·Γ(1 + 1/n)/Γ(1/2 + 1/n),

which for Hertz is t_c = 2.868·(m*²/(R*·E*²·v))^(1/5) and
δ_m = (15 m* v²/(16 E* √R*))^{2/5} (Johnson, Contact Mechanics, §11.4).
The contact radius is √(R*·δ), the peak force n·a·δ_m^(n−1) and the peak
(central) pressure p0 = (2/π)·E*·√(δ/R*).

First yield (Johnson §11.4): p0 reaches p_y ≈ 1.6·Y at δ_y = R*·(π·p_y/(2E*))²,
i.e. at the closing speed V_y = √(2a·δ_y^{5/2}/m*); for a sphere on a rigid
flat (m* = m, R* = R) this is Johnson's V_y = 1.56·√(p_y⁵/(E*⁴ρ)).

Units: mm, µs, mg, kN, GPa (= kN/mm²), J.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Johnson's yield criterion for a Hertz contact: p0 = P_Y_OVER_Y · Y at first yield (§11.4, ν ≈ 0.3).
P_Y_OVER_Y = 1.6


def compliance_mm2_kN(youngs_GPa: float, poisson: float, other_youngs_GPa: float | None = None,
                      other_poisson: float | None = None) -> float:
    """D = 3/4·((1 − ν₁²)/E₁ + (1 − ν₂²)/E₂) (eq. 1.5); the other body rigid when its E is inf."""
    other = 0.0 if other_youngs_GPa is None or math.isinf(other_youngs_GPa) else \
        (1.0 - other_poisson**2) / other_youngs_GPa
    return 0.75 * ((1.0 - poisson**2) / youngs_GPa + other)


def strength(reduced_radius_mm, compliance: float):
    """a = 2/(5D)·√R* (eq. 1.5), kN/mmⁿ; works on arrays of R*."""
    return 2.0 / (5.0 * compliance) * np.sqrt(reduced_radius_mm)


def overlap_integral(exponent: float) -> float:
    """I(n) = ∫₀¹ du/√(1 − uⁿ) = √π·Γ(1 + 1/n)/Γ(1/2 + 1/n) (I(5/2) = 1.4716…)."""
    return math.sqrt(math.pi) * math.gamma(1.0 + 1.0 / exponent) / math.gamma(0.5 + 1.0 / exponent)


def max_overlap_mm(reduced_mass_mg: float, strength_: float, speed_mm_us: float, exponent: float = 2.5) -> float:
    """δ_m = (m* v²/(2a))^(1/n) of an isolated collision."""
    return (reduced_mass_mg * speed_mm_us**2 / (2.0 * strength_)) ** (1.0 / exponent)


def contact_time_us(reduced_mass_mg: float, strength_: float, speed_mm_us: float, exponent: float = 2.5) -> float:
    """t_c = 2·I(n)·δ_m/v of an isolated collision (Hertz: 2.868·(m*²/(R*E*²v))^(1/5))."""
    return 2.0 * overlap_integral(exponent) * max_overlap_mm(reduced_mass_mg, strength_, speed_mm_us, exponent) \
        / speed_mm_us


def contact_time_above_us(reduced_mass_mg: float, strength_: float, speed_mm_us: float, fraction: float,
                          exponent: float = 2.5) -> float:
    """How long the force of an isolated collision exceeds ``fraction`` of its peak (µs): the contact time by a
    threshold relative to the peak (model/events.py, CONTACT_ON_FRACTION), shorter than t_c by the two ends
    below it. F/F_max = (δ/δ_m)^(n−1), so the force is above the threshold for δ/δ_m > u₀ =
    fraction^(1/(n−1)), and with ½m*δ̇² = a(δ_mⁿ − δⁿ)::

        t = 2·(δ_m/v)·(I(n) − ∫₀^u₀ du/√(1 − uⁿ)),
        ∫₀^u₀ = Σ_k C(2k, k)/4^k · u₀^(nk+1)/(nk + 1)

    (Hertz, fraction 1e-3: u₀ = 0.01, t = t_c·(1 − 0.0068)).
    """
    u0 = fraction ** (1.0 / (exponent - 1.0))
    below, term, k = 0.0, 1.0, 0
    while True:   # binomial series of (1 − uⁿ)^(−1/2), integrated; u₀ⁿ < 1 converges geometrically
        part = term * u0 ** (exponent * k + 1.0) / (exponent * k + 1.0)
        below += part
        if part < 1e-17 * below or k > 200:
            break
        k += 1
        term *= (2 * k - 1) / (2 * k)
    delta = max_overlap_mm(reduced_mass_mg, strength_, speed_mm_us, exponent)
    return 2.0 * delta / speed_mm_us * (overlap_integral(exponent) - below)


def peak_force_kN(reduced_mass_mg: float, strength_: float, speed_mm_us: float, exponent: float = 2.5) -> float:
    """F_max = n·a·δ_m^(n−1) of an isolated collision."""
    return exponent * strength_ * max_overlap_mm(reduced_mass_mg, strength_, speed_mm_us, exponent) ** (exponent - 1.0)


def contact_radius_mm(reduced_radius_mm: float, overlap_mm: float) -> float:
    """Hertz contact radius a_c = √(R*·δ)."""
    return math.sqrt(reduced_radius_mm * overlap_mm)


def first_yield_pressure_ratio(poisson: float) -> float:
    """p0/Y at first von Mises yield under a Hertz contact, for Poisson's ratio ν (1.613 at 0.3, 1.664 at 0.342).

    On the axis below the centre (Johnson, Contact Mechanics, eq. 3.45)::

        σ_r/p0 = −(1 + ν)(1 − ζ·atan(1/ζ)) + ½/(1 + ζ²),   σ_z/p0 = −1/(1 + ζ²),   ζ = z/a

    the von Mises stress is |σ_r − σ_z|, largest at ζ ≈ 0.48–0.49; p0/Y is its inverse.
    P_Y_OVER_Y = 1.6 is Johnson's rounded value for ν ≈ 0.3.
    """
    zeta = np.linspace(0.2, 1.0, 8001)
    sr = -(1.0 + poisson) * (1.0 - zeta * np.arctan(1.0 / zeta)) + 0.5 / (1.0 + zeta**2)
    return float(1.0 / np.max(np.abs(sr + 1.0 / (1.0 + zeta**2))))


def yield_velocity_mm_us(*, reduced_mass_mg: float, reduced_radius_mm: float, contact_modulus_GPa: float,
                         yield_stress_GPa: float, pressure_ratio: float = P_Y_OVER_Y) -> float:
    """Closing speed at which the Hertz peak pressure reaches ``pressure_ratio``·Y (default 1.6: first
    yield, Johnson §11.4; :func:`first_yield_pressure_ratio` gives the ν-exact ratio)."""
    p_y = pressure_ratio * yield_stress_GPa
    overlap = reduced_radius_mm * (math.pi * p_y / (2.0 * contact_modulus_GPa)) ** 2
    a = strength(reduced_radius_mm, 0.75 / contact_modulus_GPa)
    return math.sqrt(2.0 * a * overlap**2.5 / reduced_mass_mg)


def thornton_restitution(yield_velocity: float, velocity: float) -> float:
    """Thornton (1997) elastic–perfectly-plastic restitution, r = V_y/V ≤ 1 (1 below yield)::

        e = (6√3/5)^½·√(1 − r²/6)·[r/(r + 2√(6/5 − r²/5))]^¼     (→ 1.185·r^¼ for V ≫ V_y)
    """
    r = yield_velocity / velocity
    if r >= 1.0:
        return 1.0
    return math.sqrt(6.0 * math.sqrt(3.0) / 5.0) * math.sqrt(1.0 - r * r / 6.0) * \
        (r / (r + 2.0 * math.sqrt(6.0 / 5.0 - r * r / 5.0))) ** 0.25


# --------------------------------------------------------------------------
# One impact of two spheres, or a sphere on a wall (n = 5/2)


@dataclass(frozen=True)
class HertzImpact:
    """Hertz numbers of one impact: contact time, maximum overlap, peak force, contact radius at the peak."""

    t_c_us: float
    delta_max_mm: float
    F_max_kN: float
    radius_mm: float


def hertz_impact(*, reduced_mass_mg: float, reduced_radius_mm: float, modulus_GPa: float,
                 speed_mm_us: float) -> HertzImpact:
    """The closed forms above for m*, R*, E* and the closing speed v (n = 5/2)."""
    a = strength(reduced_radius_mm, 0.75 / modulus_GPa)
    delta = max_overlap_mm(reduced_mass_mg, a, speed_mm_us)
    return HertzImpact(contact_time_us(reduced_mass_mg, a, speed_mm_us),
                       delta, peak_force_kN(reduced_mass_mg, a, speed_mm_us),
                       contact_radius_mm(reduced_radius_mm, delta))


def sphere_pair(material, r1_mm: float, r2_mm: float, speed_mm_us: float) -> HertzImpact:
    """Two spheres of ``material`` (radii r1, r2) closing at ``speed_mm_us`` (E* = E/(2(1 − ν²)))."""
    rho = material.density_mg_mm3
    m1, m2 = (4.0 / 3.0 * math.pi * r**3 * rho for r in (r1_mm, r2_mm))
    return hertz_impact(reduced_mass_mg=m1 * m2 / (m1 + m2), reduced_radius_mm=r1_mm * r2_mm / (r1_mm + r2_mm),
                        modulus_GPa=0.5 * material.plane_modulus_GPa, speed_mm_us=speed_mm_us)


def sphere_on_wall(material, radius_mm: float, speed_mm_us: float, *, wall: str) -> HertzImpact:
    """A sphere hitting a "rigid" flat (E* = E/(1 − ν²)) or an "elastic" half-space of its own material."""
    mass = 4.0 / 3.0 * math.pi * radius_mm**3 * material.density_mg_mm3
    modulus = material.plane_modulus_GPa * (1.0 if wall == "rigid" else 0.5)
    return hertz_impact(reduced_mass_mg=mass, reduced_radius_mm=radius_mm, modulus_GPa=modulus,
                        speed_mm_us=speed_mm_us)
