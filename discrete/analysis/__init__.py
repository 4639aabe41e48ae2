"""Analyses of recorded chain runs: the numbers behind the seed's chapters 1–3.

Pure numpy/scipy functions of arrays (no plotting, no solver calls except in
:mod:`.surfaces`). One concept per module:

- :mod:`.energy` — energy partition KE/PE(t), the transit window, virial expectations (eq. 2.11,
  2.12), time and per-grain averages, KE snapshots, |v|max(t);
- :mod:`.distributions` — velocity histograms and Gaussian fits, the
  relaxation fit of eq. 2.15;
- :mod:`.fluctuations` — F(t) = |KE(t) − ⟨KE⟩|, ⟨F⟩, the fit of eq. 2.13 and
  the seed's coefficient laws eq. 2.14;
- :mod:`.oscillator` — the single-particle half period (eq. 1.9–1.11) and
  power-law fits;
- :mod:`.weibull` — the E_K(ω, q) model of eq. 2.16/2.17 and its fit;
- :mod:`.forces` — net forces on single grains and the seed's F_N (§2.3.2, App. E);
- :mod:`.surfaces` — E_K, F_out and the force ratios over a grid of scene keys.

Units: as :func:`discrete.solver.solve` records them in its Series (µs, m/s, J, kN).
"""
from .distributions import fit_gaussian, fit_relaxation, gaussian, relaxation_model, velocity_histogram
from .energy import (energy_partition, grain_average_upto, max_speed, snapshot, time_average,
                     virial_kinetic_fraction, virial_per_grain)
from .fluctuations import (fit_exponential_plateau, fit_fluctuation_decay, fit_sigmoid, fluctuation,
                           fluctuation_model, mean_fluctuation, seed_fluctuation_amplitude,
                           seed_fluctuation_plateau, seed_mean_fluctuation)
from .oscillator import fit_power_law, half_period_exact_us, half_periods_us, quarter_period_integral
from .weibull import ek_model, fit_ek_model, seed_ek_model

__all__ = [name for name in dir() if not name.startswith("_")]
