"""The Weibull-type model of E_K(ω, q) for N = 20 (seed §2.4, eq. 2.16, 2.17).

    E_K(ω, q) = A·exp(B(q)·q^C)·exp(D(q)·ω^E),   C = 3/2, E = 1   (eq. 2.16)

with B and D 4th-order polynomials in q and A = E_K(N, q = 0, ω = 0). The
seed's fit (eq. 2.17) has q in per cent (0–10) and ω as a fraction (0–0.1):

    A = 0.35544,
    B(q) = −1.5055e−5 q⁴ + 4.016e−4 q³ − 3.981e−3 q² + 0.0147 q − 0.05435,
    D(q) =  4.144e−5 q⁴ + 1.955e−3 q³ − 0.03962 q² + 0.02887 q − 8.341.

(The units of q are not printed; per cent is the reading for which B matters:
with q as a fraction B·q^{3/2} would stay below 2e−3.) Taking logarithms,
ln E_K − ln A is linear in the ten polynomial coefficients, so the fit is a
linear least-squares problem (the seed's "4th order polynomial fits").
"""
from __future__ import annotations

import numpy as np

SEED_A = 0.35544
#: Highest power first (numpy.polyval order), q in per cent.
SEED_B = (-1.5055e-5, 4.016e-4, -3.981e-3, 0.0147, -0.05435)
SEED_D = (4.144e-5, 1.955e-3, -0.03962, 0.02887, -8.341)
Q_POWER = 1.5


def ek_model(q_percent, omega, *, prefactor: float, b_poly, d_poly):
    """E_K(ω, q) of eq. 2.16 with C = 3/2, E = 1."""
    q = np.asarray(q_percent, float)
    return prefactor * np.exp(np.polyval(b_poly, q) * q**Q_POWER) * np.exp(np.polyval(d_poly, q) * np.asarray(omega, float))


def seed_ek_model(q_percent, omega):
    """The seed's eq. 2.17 (N = 20)."""
    return ek_model(q_percent, omega, prefactor=SEED_A, b_poly=SEED_B, d_poly=SEED_D)


def fit_ek_model(q_percent, omega, e_k, *, prefactor: float | None = None, degree: int = 4):
    """(A, b_poly, d_poly) of eq. 2.16 fitted to samples of E_K (flat arrays).

    ``prefactor`` defaults to the sample at q = ω = 0 (the seed's choice);
    the polynomials are returned highest power first.
    """
    q, w, y = (np.asarray(a, float).ravel() for a in (q_percent, omega, e_k))
    if prefactor is None:
        origin = (q == 0) & (w == 0)
        if not origin.any():
            raise ValueError("no sample at q = ω = 0 to take the prefactor from; pass prefactor=")
        prefactor = float(y[origin][0])
    powers = np.arange(degree, -1, -1)
    columns = [q**p * q**Q_POWER for p in powers] + [q**p * w for p in powers]
    design = np.column_stack(columns)
    coef, *_ = np.linalg.lstsq(design, np.log(y) - np.log(prefactor), rcond=None)
    return prefactor, tuple(coef[:degree + 1]), tuple(coef[degree + 1:])
