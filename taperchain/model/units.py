"""Units: inside taperchain everything is mm, µs, mg, kN, J (seed §1.3.2).

Then 1 kN = 1 mg·mm/µs², 1 J = 1 kN·mm, a speed of 1 mm/µs = 1000 m/s, a
stress of 1 kN/mm² = 1 GPa and a density of 1 mg/mm³ = 1000 kg/m³. Inputs and
outputs carry their units in their names (``velocity_m_s``, ``t_us``,
``F_out_kN``); these constants convert at those edges, and nowhere else.
"""
from __future__ import annotations

#: m/s per mm/µs.
M_S_PER_MM_US = 1000.0
#: kg/m³ per mg/mm³.
KG_M3_PER_MG_MM3 = 1000.0
#: MPa per GPa (= per kN/mm²).
MPA_PER_GPA = 1000.0
#: J/(kg·K) per J/(mg·K).
J_KGK_PER_J_MGK = 1.0e6
#: 1/s per 1/µs.
PER_S_PER_PER_US = 1.0e6


def mm_us(speed_m_s: float) -> float:
    """A speed in m/s as mm/µs."""
    return speed_m_s / M_S_PER_MM_US


def m_s(speed_mm_us: float) -> float:
    """A speed in mm/µs as m/s."""
    return speed_mm_us * M_S_PER_MM_US
