"""Hertz closed forms for a head-on impact of two elastic bodies (PHYSICS.md, "Useful closed forms").

With reduced mass m* = m₁m₂/(m₁ + m₂), reduced radius R* = R₁R₂/(R₁ + R₂),
contact modulus 1/E* = (1 − ν₁²)/E₁ + (1 − ν₂²)/E₂ and approach speed v::

    δ_max = (15 m* v² / (16 E* √R*))^{2/5}
    F_max = (4/3) E* √R* δ_max^{3/2}
    a     = √(R* δ_max)                       (contact radius at maximum compression)
    t_c   = 2.868 (m*² / (R* E*² v))^{1/5}    (contact duration)

A sphere on a rigid flat: m* = m, R* = R, E* = E/(1 − ν²); on an elastic
half-space of its own material E* = E/(2(1 − ν²)).

Units: mg, mm, GPa (kN/mm²), mm/µs → mm, kN, µs.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class HertzImpact:
    """Hertz numbers of one impact: t_c_us, delta_max_mm, F_max_kN, radius_mm (contact radius a)."""

    t_c_us: float
    delta_max_mm: float
    F_max_kN: float
    radius_mm: float


def hertz_impact(*, reduced_mass_mg: float, reduced_radius_mm: float, modulus_GPa: float,
                 speed_mm_us: float) -> HertzImpact:
    """The closed forms above for m*, R*, E*, v."""
    m, r, e, v = reduced_mass_mg, reduced_radius_mm, modulus_GPa, speed_mm_us
    delta = (15.0 * m * v * v / (16.0 * e * math.sqrt(r))) ** 0.4
    force = 4.0 / 3.0 * e * math.sqrt(r) * delta**1.5
    t_c = 2.868 * (m * m / (r * e * e * v)) ** 0.2
    return HertzImpact(t_c, delta, force, math.sqrt(r * delta))


def sphere_pair(material, r1_mm: float, r2_mm: float, speed_mm_us: float) -> HertzImpact:
    """Two spheres of ``material`` (radii r1, r2) approaching at ``speed_mm_us``."""
    rho = material.density_mg_mm3
    m1, m2 = (4.0 / 3.0 * math.pi * r**3 * rho for r in (r1_mm, r2_mm))
    return hertz_impact(reduced_mass_mg=m1 * m2 / (m1 + m2), reduced_radius_mm=r1_mm * r2_mm / (r1_mm + r2_mm),
                        modulus_GPa=0.5 * material.plane_modulus_GPa, speed_mm_us=speed_mm_us)


def sphere_on_wall(material, radius_mm: float, speed_mm_us: float, *, wall: str) -> HertzImpact:
    """A sphere hitting a "rigid" flat or an "elastic" half-space of its own material."""
    mass = 4.0 / 3.0 * math.pi * radius_mm**3 * material.density_mg_mm3
    modulus = material.plane_modulus_GPa * (1.0 if wall == "rigid" else 0.5)
    return hertz_impact(reduced_mass_mg=mass, reduced_radius_mm=radius_mm, modulus_GPa=modulus, speed_mm_us=speed_mm_us)
