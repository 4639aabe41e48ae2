"""AISI 4340 steel (``"steel"``).

Elastic: ρ = 7.83 mg/mm³, E = 200 GPa, ν = 0.29 (Johnson & Cook 1985).

Johnson–Cook (Johnson & Cook 1983, 7th Int. Symp. Ballistics): A = 792 MPa,
B = 510 MPa, n = 0.26, C = 0.014, m = 1.03, T_melt = 1793 K, ε̇_0 = 1/s,
T_room = 294 K; c_p = 477 J/(kg·K).

Mie–Grüneisen (Steinberg 1996, UCRL-MA-106439, "steel 4340"): c0 = 3.574 mm/µs,
s = 1.920, Γ0 = 1.69, ρ0 = 7.83 mg/mm³.
"""
from .base import JohnsonCook, Material, MieGruneisen

STEEL_4340 = Material(
    "steel", 7.83, 200.0, 0.29,
    johnson_cook=JohnsonCook(A_GPa=0.792, B_GPa=0.510, n=0.26, C=0.014, m=1.03, melt_K=1793.0),
    mie_gruneisen=MieGruneisen(c0_mm_us=3.574, s=1.920, gamma0=1.69),
    specific_heat_J_mgK=4.77e-4,
    source="Johnson & Cook 1983/1985; MG Steinberg 1996")
