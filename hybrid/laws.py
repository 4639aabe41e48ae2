"""The contact law of a hybrid chain's grains (``contact.law``), as the arrays the compiled tail reads.

``"hertz"``: the discrete solver's power law (hybrid/tail.py, ``discrete.contact_law.contact_of``). The
continuum-calibrated laws (``"continuum-elastic"``, ``"continuum-plastic"``, ``"continuum-plastic-rate"``;
taperchain/model/contact_law.py has the equations, docs/contact_laws.md the calibration): per contact the
constants of :func:`taperchain.model.contact_tables.contact_laws` (K, the finite-sphere c and c₂, the yield
overlap δ_y, 1/V_y, its master curve's rows) for ``discrete.contact_law.continuum_contact`` and
``dynamic_overlap``, in the tail's chain order: j = 0 the head wall, 1 … N−1 the pairs (j−1, j), N the tail
wall.

At the FEM interface the first grain's half of the pair (k−1, k) follows the same law with the pair's
constants: F = L(δ_g/s_g), δ_g the grain's share of the approach (hybrid/interface.py). For Hertz that is
exactly the grain's half-compliance; for the corrected elastic law it carries the grain's share of the
pair's finite-sphere term (exactly so for two equal spheres, where s_g = ½ and each holds half of c); for the
plastic laws it assumes the pair's symmetric deformation (two equal spheres of one material).

Units: mm, µs, mg, kN.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LawArrays:
    """The compiled laws' arrays for the N + 1 contacts of a chain (module docstring's order)."""

    name: str
    plastic: bool
    exists: np.ndarray
    K: np.ndarray
    c: np.ndarray
    c2: np.ndarray
    dy0: np.ndarray
    inv_vy: np.ndarray
    crow: np.ndarray
    frow: np.ndarray
    s0: np.ndarray
    curves: np.ndarray
    factors: np.ndarray
    inv_du: float
    inv_ds: float

    @property
    def continuum(self) -> bool:
        return self.name != "hertz"


def law_arrays(chain, law: str) -> LawArrays | None:
    """The arrays of ``law`` for ``chain`` (taperchain.model.chain.Chain); None for "hertz"."""
    if law == "hertz":
        return None
    from discrete.contact_law import continuum_arrays
    from taperchain.model.contact_law import MasterCurve
    from taperchain.model.contact_tables import contact_laws, table_for

    table = table_for(law, chain.material)
    laws = contact_laws(chain, law, table)   # pairs (i, i+1), head wall, tail wall
    n = chain.grains
    ordered = [laws[n - 1]] + laws[: n - 1] + [laws[n]]
    plastic = law != "continuum-elastic"
    source = (table.rate_curves if law == "continuum-plastic-rate" else table.curves) if plastic else \
        {"rigid": MasterCurve(1.0, (0.0, 0.0), (0.0, 0.0))}
    curves, factors, rows, inv_du, inv_ds = continuum_arrays(dict(source))
    kinds = {id(v): k for k, v in source.items()}

    def column(get, default, dtype=float):
        return np.array([get(x) if x is not None else default for x in ordered], dtype=dtype)

    kind = lambda x: kinds[id(x.curve)] if plastic else "rigid"  # noqa: E731
    return LawArrays(law, plastic, column(lambda x: True, False, bool), column(lambda x: x.K, 0.0),
                     column(lambda x: x.c, 0.0), column(lambda x: x.c2, 0.0),
                     column(lambda x: x.delta_y_mm if plastic else 1.0, 1.0),
                     column(lambda x: 1.0 / x.yield_speed_mm_us if plastic else 1.0, 1.0),
                     column(lambda x: rows[kind(x)][0], 0, np.int64), column(lambda x: rows[kind(x)][1], 0, np.int64),
                     column(lambda x: source[kind(x)].s0, 0.0), curves, factors, float(inv_du), float(inv_ds))
