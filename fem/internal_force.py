"""The internal-force interface the integrator calls: the constitutive part, swappable.

The explicit step needs, for the current displacement u, the internal nodal
force f_int(u) (M a = f_ext − f_int) and, when it samples, the stored energy.
Elasticity (:class:`fem.elastic.ElasticForce`) is f_int = K·u with K
assembled once and no quadrature-point state; a plastic model would keep
state at quadrature points (strain, plastic strain, back stress), evaluate
ε = B·u with precomputed element gradient operators, do its radial return
and scatter f_int = Bᵀ(w σ) — behind the same two methods, so the integrator
does not change.

Arrays: u is (n_local·bs,) with ghosts current (dof = bs·node + component);
``out`` is (n_owned·bs,) and receives the owned rows only. Units: mm → kN, J.
"""
from __future__ import annotations

from typing import Protocol

import numpy as np


class InternalForce(Protocol):
    def force(self, u: np.ndarray, out: np.ndarray) -> None:
        """out[:] = f_int(u) on the owned dofs (kN)."""

    def energy(self, u: np.ndarray) -> np.ndarray:
        """(n_owned,) stored (strain) energy attributed to each owned node, J; sums to the body's energy."""
