"""Elastic grain materials.

The seed (Table 1.1) gives density ρ and the contact compliance
D = 3/2·(1 − ν²)/E (eq. 1.5, same material on both sides) rather than E and ν;
for SiC and Ti6Al4V ρ and D are taken exactly as printed there and E follows
from D with a nominal Poisson ratio (needed only by the continuum models).

Units: ρ in mg/mm³ (1 mg/mm³ = 1000 kg/m³), E in kN/mm² (= GPa),
D in mm²/kN.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Material:
    """An isotropic elastic material.

    Attributes
    ----------
    name : label used in outputs.
    density_mg_mm3 : ρ.
    youngs_GPa : E (kN/mm²).
    poisson : ν.
    """

    name: str
    density_mg_mm3: float
    youngs_GPa: float
    poisson: float

    @property
    def compliance_mm2_kN(self) -> float:
        """Same-material contact compliance D = 3/4·2(1 − ν²)/E (seed eq. 1.5)."""
        return 1.5 * (1.0 - self.poisson**2) / self.youngs_GPa

    @property
    def contact_modulus_GPa(self) -> float:
        """Hertz effective modulus of a same-material pair, E* = 3/(4D)."""
        return 0.75 / self.compliance_mm2_kN

    @property
    def dilatational_speed_mm_us(self) -> float:
        """c_d = √((λ + 2μ)/ρ), mm/µs."""
        e, nu = self.youngs_GPa, self.poisson
        modulus = e * (1 - nu) / ((1 + nu) * (1 - 2 * nu))
        return (modulus / self.density_mg_mm3) ** 0.5


def _from_seed(name: str, density: float, compliance: float, poisson: float) -> Material:
    """Material with the seed's ρ and D (Table 1.1) reproduced exactly."""
    return Material(name, density, 1.5 * (1.0 - poisson**2) / compliance, poisson)


#: Built-in materials. SiC and Ti6Al4V: seed Table 1.1 (ρ, D) with nominal ν
#: (SiC 0.14, Ti6Al4V 0.342). Cu (OFHC) and steel: nominal handbook values.
MATERIALS: dict[str, Material] = {
    "SiC": _from_seed("SiC", 3.2, 0.003266, 0.14),
    "Ti6Al4V": _from_seed("Ti6Al4V", 4.42, 0.01206, 0.342),
    "Cu": Material("Cu", 8.96, 124.0, 0.34),
    "steel": Material("steel", 7.85, 200.0, 0.30),
}
