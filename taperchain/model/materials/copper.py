"""OFHC copper, the seed's chapter-4 "pancake" material.

Elastic: E = 124 GPa, ν = 0.34 (handbook). ρ = 8.93 mg/mm³, the reference
density of the Hugoniot data below, so that the EOS pressure is zero at rest.

Johnson–Cook (Johnson & Cook 1983, 7th Int. Symp. Ballistics, The Hague):
A = 90 MPa, B = 292 MPa, n = 0.31, C = 0.025, m = 1.09, T_melt = 1356 K,
ε̇_0 = 1/s, T_room = 294 K; c_p = 383 J/(kg·K) (same paper).

Mie–Grüneisen (Steinberg 1996, UCRL-MA-106439; also LLNL/LS-DYNA tables):
c0 = 3.94 mm/µs, s = 1.489, Γ0 = 2.02, ρ0 = 8.93 mg/mm³.
"""
from .base import JohnsonCook, Material, MieGruneisen

COPPER = Material(
    "Cu", 8.93, 124.0, 0.34,
    johnson_cook=JohnsonCook(A_GPa=0.090, B_GPa=0.292, n=0.31, C=0.025, m=1.09, melt_K=1356.0),
    mie_gruneisen=MieGruneisen(c0_mm_us=3.94, s=1.489, gamma0=2.02),
    specific_heat_J_mgK=3.83e-4,
    source="E, ν handbook; JC and c_p Johnson & Cook 1983; MG Steinberg 1996")
