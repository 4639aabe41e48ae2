"""Ti6Al4V, the seed's grains for elastic (ω = 0) chains.

Elastic: ρ = 4.42 mg/mm³ and D = 0.01206 mm²/kN exactly as seed Table 1.1,
E from D with ν = 0.342 (E ≈ 110 GPa).

Johnson–Cook (Lesuer 2000, LLNL report UCRL-ID-134691 / DOT/FAA/AR-00/25):
A = 1098 MPa, B = 1092 MPa, n = 0.93, C = 0.014, m = 1.1, T_melt = 1878 K,
ε̇_0 = 1/s, T_room = 294 K.

Mie–Grüneisen (Steinberg 1996, Equation of State and Strength Properties of
Selected Materials, UCRL-MA-106439): c0 = 5.130 mm/µs, s = 1.028, Γ0 = 1.23.
c_p = 526 J/(kg·K) (Lesuer 2000).
"""
from .base import JohnsonCook, MieGruneisen, from_seed

TI6AL4V = from_seed(
    "Ti6Al4V", 4.42, 0.01206, 0.342,
    johnson_cook=JohnsonCook(A_GPa=1.098, B_GPa=1.092, n=0.93, C=0.014, m=1.1, melt_K=1878.0),
    mie_gruneisen=MieGruneisen(c0_mm_us=5.130, s=1.028, gamma0=1.23),
    specific_heat_J_mgK=5.26e-4,
    source="seed Table 1.1 (ρ, D), ν 0.342; JC Lesuer 2000; MG Steinberg 1996")
