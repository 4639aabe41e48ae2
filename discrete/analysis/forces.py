"""Net forces on single grains and the seed's force ratio F_N (seed §2.3.2, Appendix E, Fig. 2.7, 2.9).

The net force on grain i (m·a, + = towards the tail) from the recorded
``contact_forces`` (rows × N+1, chain order: head wall, pairs (1, 2) …
(N−1, N), tail wall; compressions ≥ 0) is

    F_i = F_(i−1,i) − F_(i,i+1).

The seed's F_out is "the first minimum felt by the last grain since the
direction of a negative force is into the wall" (its sign is the opposite of
ours), i.e. the first peak of the net force pushing the tail grain into the
tail wall, F_i > 0 here; Appendix E normalises every chain "by itself", by what
its first grain felt: the first peak of the net force that stops the head
grain (F_1 < 0 here). So

    F_N = F_tail_net / F_head_net,
    F_tail_net = first maximum of F_N (> 0),   F_head_net = |first minimum of F_1|,

which, like E_K, is independent of grain size, material and speed. This is not
the force on the tail wall (``observables.F_out_kN``, what a protected object
feels), which is larger: the tail grain's own inertia adds to it.

A first peak counts only above FIRST_PEAK_FRACTION of the largest |F| the
grain felt in the record, so that round-off-level forces ahead of the pulse are
never taken for it. Peaks are read off the samples: record every time step
(the error is then O((dt/t_contact)²) ≈ 1e-6 relative at the automatic step).

Units: kN.
"""
from __future__ import annotations

import numpy as np

#: A first peak of a net force counts only above this fraction of the grain's largest |force|.
FIRST_PEAK_FRACTION = 1.0e-3


def net_forces_kN(contact_forces_kN: np.ndarray) -> np.ndarray:
    """(rows × N) net force on every grain, F_(i−1,i) − F_(i,i+1), from (rows × N+1) chain-order forces."""
    f = np.asarray(contact_forces_kN, float)
    return f[:, :-1] - f[:, 1:]


def first_maximum(values: np.ndarray, *, fraction: float = FIRST_PEAK_FRACTION) -> int | None:
    """Index of the first local maximum above ``fraction``·max|values| (None if there is none)."""
    y = np.asarray(values, float)
    scale = float(np.max(np.abs(y))) if y.size else 0.0
    if scale == 0.0 or y.size < 3:
        return None
    inner = (y[1:-1] > fraction * scale) & (y[1:-1] >= y[:-2]) & (y[1:-1] > y[2:])
    hits = np.flatnonzero(inner)
    return int(hits[0]) + 1 if hits.size else None


def seed_force_ratio(contact_forces_kN: np.ndarray, t_us: np.ndarray) -> dict:
    """The seed's F_out and F_N of one recorded run (module docstring).

    Returns {"F_tail_net_kN", "t_F_tail_net_us", "F_head_net_kN", "t_F_head_net_us", "F_N"}
    (NaN where a first peak is not in the record).
    """
    net = net_forces_kN(contact_forces_kN)
    out = {}
    for name, values in (("tail", net[:, -1]), ("head", -net[:, 0])):
        j = first_maximum(values)
        out[f"F_{name}_net_kN"] = float(values[j]) if j is not None else np.nan
        out[f"t_F_{name}_net_us"] = float(t_us[j]) if j is not None else np.nan
    out["F_N"] = out["F_tail_net_kN"] / out["F_head_net_kN"]
    return out
