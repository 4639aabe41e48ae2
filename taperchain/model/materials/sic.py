"""Silicon carbide, the seed's grains for lossy (ω ≠ 0) chains.

ρ = 3.2 mg/mm³ and D = 0.003266 mm²/kN exactly as seed Table 1.1 prints them;
E follows from D with the nominal ν = 0.14. A brittle ceramic: no
Johnson–Cook or Mie–Grüneisen data (the FEM's plastic effects refuse it).
"""
from .base import from_seed

SIC = from_seed("SiC", 3.2, 0.003266, 0.14, specific_heat_J_mgK=7.5e-4,
                source="seed Table 1.1 (ρ, D); ν nominal; c_p 750 J/(kg·K) handbook")
