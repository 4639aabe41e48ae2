"""Many chains at once: the batched integrator behind ``taperchain sweep``.

The physics is exactly that of the single-chain kernel (kernel.py, seed
eq. 1.6 with walls §1.3.4 and Walton–Braun restitution §1.3.3)::

    m_i z̈_i = F(δ_{i−1,i}) − F(δ_{i,i+1}),   F(δ) = n·a·δ^(n−1) for δ > 0,
    δ_{i,i+1} = u_i − u_{i+1},  δ_head = −u_0,  δ_tail = u_{N−1},

unloading force (1 − ω)·F while δ has not grown since the previous force
evaluation, velocity Verlet (or Yoshida's 4th-order composition) with the
chain's own time step, and the same first-peak events (tail kinetic energy,
then tail-wall overlap) refined by :func:`observables.hermite_extremum`.

What differs is the layout. Chains of the same N and kernel (exponent,
restitution rule, integrator) run W = 8 at a time — one SIMD block, the 8
float64 lanes of an AVX-512 register. A block's state is one flat buffer
``(1 + N rows, FIELDS, W)``: a parameter row, then the grains head first,
each field (u, v, a, restitution history, k, 1/m, …) holding the W chains
contiguously, so the inner loops run across chains and LLVM emits SIMD code
for them (``vsqrtpd``, masked selects). Each chain has its own time step,
masses, strengths, ω and walls (a missing wall is a zero strength: an exact
0.0 is added). One pass over the rows does a whole Verlet step: drift row
i+1, the force of pair (i, i+1), then row i's acceleration
a_i = (F_{i−1,i} − F_{i,i+1})/m_i and its second half kick — the
floating-point operations of kernel.py in its order, so the two agree to
the last bit in practice (tests/discrete/test_batch.py asserts 1e-12).

The features a scene may ask for (docs/discrete_features.md) follow the
single-chain kernel too: a preload starts every lane from its static state
(preload.py; the tail wall's offset Δ sits in the parameter row's U slot, and
the whole chain is swept from the first step, since no row is at rest
exactly), and a dashpot (contact_law.py) keeps its coefficient in the P2 slot
of the row of its contact (damped kernels keep no restitution history). A
chain where a contact beyond the nearest neighbour could close (gaps.py) is
not batched: the solver runs it through the single-chain kernel, which
watches for it.

Two things cost nothing in accuracy:

- contacts are open below kernel.py's floor (δ^(n−1) < 1e-200), exactly as
  the single-chain kernel: no subnormal number is ever formed;
- rows ahead of the precursor front, where u = v = a = 0 exactly in every
  chain of the block, are not touched until the front reaches them (the
  single-chain kernel computes the same zeros).

A chain that has found its peaks keeps being integrated (cheaper than
masking it) with its results frozen; the block stops when all W are done.
Chains are sorted by their expected number of steps before being blocked,
so lanes finish at similar times. :class:`BatchTiming` reports the work
(grain-steps as the solver counts them, and lane-rows actually swept) and
the kernel time, for ns per grain-step.

Units: mm, µs, mg, kN, J.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from functools import lru_cache

import numba
import numpy as np

from taperchain.errors import SceneError
from taperchain.model.run import Observables

from . import events as EV
from . import kernel as K
from .cache_key import cached, variant_key
from .contact_law import (DAMPING, LAWS, NO_DAMPING, contact_of, law_form, open_below, table_omega, turns,
                          variable_contact_of)
from .events import (arrives, found_flags, initial_events, peaks_known, power_turns, push_turns, tail_events,
                     velocity_turns)
from .restitution import may_turn, seed_factor
from .verlet import acceleration, drift, kick
from .observables import first_peaks
from .problem import AUTO_DURATION_CONTACTS_PER_GRAIN, ChainProblem

#: Chains per SIMD block: the 8 float64 lanes of an AVX-512 register.
W = 8

# A block of W chains is one flat float64 buffer of 1 + N rows (a parameter
# row, then the grains head first) of FIELDS slots, each slot the W lanes.
# Every row repeats the per-chain constants (KEEP and the sub-step
# factors): then every address in a sweep is a row pointer plus a
# compile-time constant, which is what lets LLVM prove that the W lanes do not
# overlap and emit SIMD code without run-time alias checks.
# Row fields: U, V, A displacement/velocity/acceleration; P, P2, PHI the
# restitution history (the two previous overlaps and the last unloading
# factor, restitution.py) and K = n·a of the contact with the next row (tail
# row: the tail wall; parameter row: the head wall); M = 1/m; FL the force
# on the row from its head side; D the clipped overlap (scratch); HS + 3j,
# + 1, + 2 = s, s²/2, s/2 of Verlet sub-step j (s = w_j·dt).
F_U, F_V, F_A, F_P, F_P2, F_PHI, F_K, F_M, F_FL, F_KEEP, F_D, F_HS = range(12)
FIELDS = F_HS + 9
# Features in slots their kernels leave free: a contact's dashpot coefficient
# in P2 (a damped kernel is never lossy), the preload's tail-wall offset Δ in
# the parameter row's U (it has no grain).
F_C, F_OFF = F_P2, F_U
# ω(v) (contact_law.variable_contact_of; Verlet only, so the Yoshida sub-steps' slots are free): a
# contact's largest approach speed since closing, 1/dt and its speed scale; its own 1 − ω in KEEP.
F_VMAX, F_INVH, F_SCALE = F_HS + 3, F_HS + 4, F_HS + 5
# per-lane event rows, after the single-chain kernel's EV_* layout
_V_PREV, _A_PREV, _U_PREV, _DONE, _LIMIT = EV.EV_SIZE, EV.EV_SIZE + 1, EV.EV_SIZE + 2, EV.EV_SIZE + 3, EV.EV_SIZE + 4
_A_PREV2 = EV.EV_A_PREV2
EVENTS = EV.EV_SIZE + 5


@dataclass(frozen=True)
class ChainSetup:
    """The numbers one chain of a batch needs (plain arrays: cheap to pickle).

    masses_mg (N,), k_pairs (N−1,) = n·a per pair, k_head/k_tail = n·a of the
    walls (0 where none), keep = 1 − ω, dt_us, max_steps (run.duration_us),
    v0_mm_us the head grain's initial speed; under a preload u0_mm (N,) the
    static state, tail_offset_mm and preload_kN (problem.py); damping and
    dashpots (N+1,) in the kernels' history order (pairs, head wall, tail wall); law the elastic force law
    (contact_law.LAWS).
    """

    masses_mg: np.ndarray
    k_pairs: np.ndarray
    k_head: float
    k_tail: float
    tail_wall: bool
    keep: float
    dt_us: float
    max_steps: int
    v0_mm_us: float
    exponent: float
    integrator: str
    switch: str = "located"
    u0_mm: np.ndarray | None = None
    tail_offset_mm: float = 0.0
    preload_kN: float = 0.0
    damping: str = "none"
    dashpots: np.ndarray | None = None
    omega_tables: np.ndarray | None = None
    speed_scales: np.ndarray | None = None
    law: str = "power"

    @property
    def grains(self) -> int:
        return len(self.masses_mg)

    @property
    def group(self) -> tuple:
        """Chains that can share a batch: same N, compiled kernel and ω(v) tables."""
        tables = () if self.omega_tables is None else (self.omega_tables.tobytes(),)
        return (self.grains,) + self.kernel + tables

    @property
    def kernel(self) -> tuple:
        """The arguments of :func:`build_batch_kernel` for this chain."""
        variable = self.omega_tables is not None
        lossy = self.keep < 1.0 or variable
        return (self.exponent, lossy, self.switch if lossy else "seed", self.integrator, self.damping,
                self.preload_kN > 0.0, variable, self.law)

    def estimated_steps(self) -> float:
        """A cheap guess at the steps to the first peaks, for sorting batches."""
        return float(self.max_steps) / AUTO_DURATION_CONTACTS_PER_GRAIN * 1.5

    @classmethod
    def of(cls, problem: ChainProblem) -> "ChainSetup":
        """A translated problem's numbers (the same time step and duration as solver.solve)."""
        chain, n_exp = problem.chain, problem.exponent
        if problem.law != "power":   # never run as Hertz: solver.solve_many runs these through the single-chain kernel
            raise SceneError("contact.law", f'"{problem.contact_law}" is not in the batched kernel yet (issue 22): '
                                            "run these chains one at a time (taperchain run)")
        return cls(masses_mg=chain.masses_mg, k_pairs=n_exp * chain.pair_strengths,
                   k_head=n_exp * chain.wall_strength("head"), k_tail=n_exp * chain.wall_strength("tail"),
                   tail_wall=chain.tail_wall != "none", keep=1.0 - problem.restitution, dt_us=problem.dt_us,
                   max_steps=problem.steps, v0_mm_us=problem.v0_mm_us, exponent=problem.exponent,
                   integrator=problem.integrator, switch=problem.switch, u0_mm=problem.u0_mm,
                   tail_offset_mm=problem.tail_offset_mm, preload_kN=problem.preload_kN, damping=problem.damping,
                   dashpots=problem.dashpots, omega_tables=problem.omega_tables, speed_scales=problem.speed_scales,
                   law=problem.law)


@dataclass(frozen=True)
class ChainOutcome:
    """First-peak observables of one chain (None where a peak was not reached), its step and steps.

    The observables read as attributes too (``outcome.E_K``): whatever observables.first_peaks finds.
    """

    observables: Observables
    dt_us: float
    steps: int

    def __getattr__(self, name):
        if name.startswith("__") or name == "observables":   # (copy, pickle: not yet set)
            raise AttributeError(name)
        return getattr(self.observables, name)


@dataclass(frozen=True)
class BatchTiming:
    """Work and kernel time of a batch run: ns/grain-step = 1e9·kernel_s/grain_steps.

    grain_steps counts N × steps of every chain up to its own stop (the
    solver's definition); lane_steps what the kernel actually swept (finished
    chains still riding along, rows ahead of the front skipped).
    """

    grain_steps: int
    lane_steps: int
    kernel_s: float

    @property
    def ns_per_grain_step(self) -> float:
        return 1e9 * self.kernel_s / max(self.grain_steps, 1)

    def __add__(self, other: "BatchTiming") -> "BatchTiming":
        return BatchTiming(self.grain_steps + other.grain_steps, self.lane_steps + other.lane_steps,
                           self.kernel_s + other.kernel_s)


# slot offsets as unsigned integers: unsigned indices carry no negative-index
# wraparound, so LLVM sees W consecutive addresses and emits SIMD loads/stores
_U, _V, _A, _P, _P2, _PHI, _K, _M, _FL, _KEEP, _D = (np.uint64(f * W) for f in range(F_HS))
_C, _OFF = np.uint64(F_C * W), np.uint64(F_OFF * W)
_VMAX, _INVH, _SCALE = np.uint64(F_VMAX * W), np.uint64(F_INVH * W), np.uint64(F_SCALE * W)
_HS = tuple(np.uint64((F_HS + 3 * j) * W) for j in range(3))
_ROW = np.uint64(FIELDS * W)
#: ω(v) tables for a kernel's warm-up (never read: nothing turns).
NO_TABLES = np.zeros((4, 1))
_ONE = np.uint64(W)


@lru_cache(maxsize=None)
def _contact_of(law, form, lossy, located, correct, damping):
    """``contact(S, r, d, l, m_exp, floor, rate)``: the force of the contact stored in row ``r`` at
    overlap d, the shared law (contact_law.contact_of) with these compile-time constants.

    Its restitution history lives in the row's P (both switches), P2 and PHI
    (the located switch) slots (restitution.py); ``correct`` applies the located
    switch's turn correction (False where no lane turns). Damped: its dashpot
    in the C slot, ``rate`` = δ̇.
    """
    law_at = contact_of(law, form, lossy, correct, damping)

    @numba.njit(inline="always")
    def contact(S, r, d, l, m_exp, floor, rate):
        p1 = S[r + _P + l]
        c = S[r + _C + l] if damping != NO_DAMPING else 0.0
        f, dd, new, _ = law_at(d, S[r + _K + l], p1, S[r + _P2 + l], S[r + _PHI + l], S[r + _KEEP + l], m_exp, floor,
                               c, rate)
        if lossy:
            if located:
                S[r + _P2 + l] = p1
                S[r + _PHI + l] = new
            S[r + _P + l] = dd
        return f

    return contact


@numba.njit(inline="always")
def _drift(S, q, r, l, hs, hh, hk):
    """Drift and first half kick of grain row ``q`` (verlet.drift; step sizes in row ``r``); returns its new u."""
    u1, v1 = drift(S[q + _U + l], S[q + _V + l], S[q + _A + l], S[r + hs + l], S[r + hh + l], S[r + hk + l])
    S[q + _U + l] = u1
    S[q + _V + l] = v1
    return u1


@numba.njit(inline="always")
def _drift_overlap(S, q, r, l, hs, hh, hk, floor):
    """Drift row ``q`` (:func:`_drift`), then the overlap of the contact of rows ``r`` and ``q``, clipped at
    the floor (0 when open), into row r's D slot; returns it (the two-pass sweeps' first pass)."""
    u1 = _drift(S, q, r, l, hs, hh, hk)
    d = S[r + _U + l] - u1
    dd = d if d > floor else 0.0
    S[r + _D + l] = dd
    return dd


@numba.njit(inline="always")
def _kick(S, r, q, l, hk, f):
    """Grain row ``r``: a = (F_left − F_right)/m with F_right = f, second half kick (verlet.kick); f becomes
    row q's F_left."""
    _last_kick(S, r, l, hk, f)
    S[q + _FL + l] = f


@numba.njit(inline="always")
def _predicted(S, q, l, hk):
    """Row q's velocity at the force evaluation, v + (s/2)·a_old (kernel.py's damped overlap rates)."""
    return S[q + _V + l] + S[q + hk + l] * S[q + _A + l]


@lru_cache(maxsize=None)
def _initial_forces_of(law, form, damping):
    """``initial(S, base, n, m_exp, floor, width)``: the solver's force evaluation at t = 0
    (kernel.accelerations), every row's A from the initial state.

    Only preloaded blocks need it (elsewhere every force is 0 at t = 0).
    The rates are v_i − v_{i+1} (nothing predicted at rest).
    """
    contact = _contact_of(law, form, False, False, False, damping)

    @numba.njit(inline="always")
    def initial(S, base, n, m_exp, floor, width):
        p = base
        r = base + _ROW
        for lane in range(width):
            l = np.uint64(lane)
            S[r + _FL + l] = contact(S, p, -S[r + _U + l], l, m_exp, floor, -S[r + _V + l])
        for i in range(n - 1):
            q = r + _ROW
            for lane in range(width):
                l = np.uint64(lane)
                f = contact(S, r, S[r + _U + l] - S[q + _U + l], l, m_exp, floor, S[r + _V + l] - S[q + _V + l])
                S[r + _A + l] = acceleration(S[r + _FL + l], f, S[r + _M + l])
                S[q + _FL + l] = f
            r = q
        for lane in range(width):
            l = np.uint64(lane)
            f = contact(S, r, S[r + _U + l] + S[base + _OFF + l], l, m_exp, floor, S[r + _V + l])
            S[r + _A + l] = acceleration(S[r + _FL + l], f, S[r + _M + l])

    return initial


@lru_cache(maxsize=None)
def _sweep_of(law, form, lossy, located, damping, preload):
    """``sweep(S, base, n, hs, front, m_exp, floor, width, tables)``: one Verlet (sub)step of the W chains
    of the block at ``S[base:]``, for these compile-time constants (``tables`` is not read: the signature of
    :func:`_variable_sweep_of`'s sweep).

    Per row i: drift row i+1 (u += s·v + s²/2·a, v += s/2·a), the force f of
    pair (i, i+1), then a_i = (f_{i−1} − f)/m_i and v_i += s/2·a_i — the
    operations of kernel.py in its order, branch-free so that the lane loops
    vectorise. Rows above ``front`` are exactly zero in every lane and are
    skipped. ``hs`` is the slot of the sub-step's factors. Returns the new
    front: one row further once the force reaches the first resting row.
    Damped (``damping``): each contact's rate from the predicted velocities
    (:func:`_predicted`); ``preload``: the tail wall's overlap is u + Δ.
    """
    damped = damping != NO_DAMPING
    contact = _contact_of(law, form, lossy, located, located, damping)
    if located:
        rows = _located_rows_of(law, form)
    else:
        rows = _rows_of(contact, damped)

    @numba.njit(inline="always")
    def sweep(S, base, n, hs, front, m_exp, floor, width, tables):
        hh = hs + _ONE
        hk = hs + _ONE + _ONE
        p = base              # parameter row: the head wall
        r = base + _ROW       # row 0
        for lane in range(width):
            l = np.uint64(lane)
            _drift(S, r, r, l, hs, hh, hk)
            rate = -_predicted(S, r, l, hk) if damped else 0.0
            S[r + _FL + l] = contact(S, p, -S[r + _U + l], l, m_exp, floor, rate)
        r = rows(S, r, front, hs, hh, hk, m_exp, floor, width)
        if front == n - 1:
            for lane in range(width):
                l = np.uint64(lane)
                rate = _predicted(S, r, l, hk) if damped else 0.0
                d = S[r + _U + l] + S[base + _OFF + l] if preload else S[r + _U + l]
                _last_kick(S, r, l, hk, contact(S, r, d, l, m_exp, floor, rate))
            return front
        return _advance_front(S, r, hk, front, width)

    return sweep


@lru_cache(maxsize=None)
def _rows_of(contact, damped):
    """``rows(S, r, front, hs, hh, hk, m_exp, floor, width)``: the pairs of rows r … r + front of a sweep, one
    pass per row (drift, force, kick); returns the last row."""
    @numba.njit(inline="always")
    def rows(S, r, front, hs, hh, hk, m_exp, floor, width):
        for i in range(front):
            q = r + _ROW
            for lane in range(width):
                l = np.uint64(lane)
                u1 = _drift(S, q, r, l, hs, hh, hk)
                rate = _predicted(S, r, l, hk) - _predicted(S, q, l, hk) if damped else 0.0
                _kick(S, r, q, l, hk, contact(S, r, S[r + _U + l] - u1, l, m_exp, floor, rate))
            r = q
        return r

    return rows


@lru_cache(maxsize=None)
def _located_rows_of(law, form):
    """:func:`_rows_of` for the located switch (lossy, undamped): two passes per row, the overlaps
    first, so that the switch's division is paid only in the rare rows where a contact turns."""
    turning = _contact_of(law, form, True, True, True, NO_DAMPING)
    plain = _contact_of(law, form, True, True, False, NO_DAMPING)

    @numba.njit(inline="always")
    def rows(S, r, front, hs, hh, hk, m_exp, floor, width):
        for i in range(front):
            q = r + _ROW
            fixes = 0
            for lane in range(width):
                l = np.uint64(lane)
                dd = _drift_overlap(S, q, r, l, hs, hh, hk, floor)
                p1 = S[r + _P + l]
                fixes += may_turn(seed_factor(dd, p1, S[r + _KEEP + l]), S[r + _PHI + l], p1, S[r + _P2 + l])
            if fixes:
                for lane in range(width):
                    l = np.uint64(lane)
                    _kick(S, r, q, l, hk, turning(S, r, S[r + _D + l], l, m_exp, floor, 0.0))
            else:   # no lane turns: the law without its turn correction (the same numbers, vectorised)
                for lane in range(width):
                    l = np.uint64(lane)
                    _kick(S, r, q, l, hk, plain(S, r, S[r + _D + l], l, m_exp, floor, 0.0))
            r = q
        return r

    return rows


@numba.njit(inline="always")
def _last_kick(S, r, l, hk, f):
    """The tail row ``r``: a = (F_left − f)/m with f its tail-wall force, second half kick (verlet.kick)."""
    acc, v1 = kick(S[r + _V + l], S[r + _FL + l], f, S[r + _M + l], S[r + hk + l])
    S[r + _A + l] = acc
    S[r + _V + l] = v1


@numba.njit(inline="always")
def _advance_front(S, r, hk, front, width):
    """Front row ``r`` short of the tail: its kick from the force on its head side alone; the new front,
    one row further if that force reached it in some lane."""
    moved = 0
    for lane in range(width):
        l = np.uint64(lane)
        acc, v1 = kick(S[r + _V + l], S[r + _FL + l], 0.0, S[r + _M + l], S[r + hk + l])   # nothing on its tail side
        S[r + _A + l] = acc
        S[r + _V + l] = v1
        moved += acc != 0.0
    return front + 1 if moved else front


# ω(v) (contact.restitution = "fem-calibrated" | "table"): compiled only into the kernels built with
# ``variable`` (build_batch_kernel). The scenes that reach them are lossy, undamped, not preloaded and
# Verlet (problem.check).

@lru_cache(maxsize=None)
def _contact_variable_of(law, form, correct):
    """``contact(S, r, d, l, m_exp, floor)``: :func:`_contact_of`'s contact with ω(v)
    (contact_law.variable_contact_of): the contact's own 1 − ω in KEEP (read by :func:`_read_turns` where
    it turns), its largest approach speed in VMAX, 1/dt in INVH and its speed scale in SCALE; the history
    in P, P2, PHI as the located switch keeps it (both switches)."""
    law_at = variable_contact_of(law, form, correct)

    @numba.njit(inline="always")
    def contact(S, r, d, l, m_exp, floor):
        p1 = S[r + _P + l]
        f, dd, new, _, kept, vmax = law_at(d, S[r + _K + l], p1, S[r + _P2 + l], S[r + _PHI + l], S[r + _KEEP + l],
                                           S[r + _VMAX + l], S[r + _INVH + l], S[r + _SCALE + l], m_exp, floor)
        S[r + _P2 + l] = p1
        S[r + _PHI + l] = new
        S[r + _P + l] = dd
        S[r + _KEEP + l] = kept
        S[r + _VMAX + l] = vmax
        return f

    return contact


@numba.njit(inline="always")
def _read_turns(S, r, tables, row, floor, width):
    """ω(v): keep = 1 − ω(v_c), v_c → −v_c in every lane where row r's contact turns now (contact_law.turns).

    The contact's overlap is in the row's D slot; its table is ``tables[row]``, ``tables[row + 1]``.
    A branch-free count first: the table is read only where a lane turns (a read inside the force
    loop made it ~17× slower).
    """
    count = 0
    for lane in range(width):
        l = np.uint64(lane)
        count += turns(S[r + _D + l], S[r + _P + l], S[r + _PHI + l], S[r + _VMAX + l], floor)
    if count:
        for lane in range(width):
            l = np.uint64(lane)
            if turns(S[r + _D + l], S[r + _P + l], S[r + _PHI + l], S[r + _VMAX + l], floor):
                S[r + _KEEP + l] = 1.0 - table_omega(S[r + _VMAX + l], tables, row)
                S[r + _VMAX + l] = -S[r + _VMAX + l]


@lru_cache(maxsize=None)
def _variable_sweep_of(law, form, located):
    """:func:`_sweep_of`'s sweep (Verlet, lossy, undamped, no preload) with ω(v) from ``tables`` (4, K):
    pair ln v, ω; wall ln v, ω.

    Every contact's ω_c is read (:func:`_read_turns`) after its overlap and before its force, so each
    row takes the two passes of the located switch, whichever the switch: its overlaps first (in D),
    then the force, with the turn correction only in rows where a lane's branch changes (``located``).
    """
    contact = _contact_variable_of(law, form, located)
    plain = _contact_variable_of(law, form, False)

    @numba.njit(inline="always")
    def sweep(S, base, n, hs, front, m_exp, floor, width, tables):
        hh = hs + _ONE
        hk = hs + _ONE + _ONE
        p = base              # parameter row: the head wall
        r = base + _ROW       # row 0
        for lane in range(width):
            l = np.uint64(lane)
            S[p + _D + l] = -_drift(S, r, r, l, hs, hh, hk)
        _read_turns(S, p, tables, 2, floor, width)
        for lane in range(width):
            l = np.uint64(lane)
            S[r + _FL + l] = contact(S, p, -S[r + _U + l], l, m_exp, floor)
        for i in range(front):
            q = r + _ROW
            fixes = 0
            for lane in range(width):
                l = np.uint64(lane)
                dd = _drift_overlap(S, q, r, l, hs, hh, hk, floor)
                p1 = S[r + _P + l]
                # a branch change (this contact's ω is fixed only at its turn: contact_law.py)
                fixes += ((dd > p1) != (S[r + _PHI + l] == 1.0)) & (p1 > 0.0) & (S[r + _P2 + l] > 0.0)
            _read_turns(S, r, tables, 0, floor, width)
            if fixes:
                for lane in range(width):
                    l = np.uint64(lane)
                    _kick(S, r, q, l, hk, contact(S, r, S[r + _D + l], l, m_exp, floor))
            else:   # no lane turns: the law without its turn correction (the same numbers, vectorised)
                for lane in range(width):
                    l = np.uint64(lane)
                    _kick(S, r, q, l, hk, plain(S, r, S[r + _D + l], l, m_exp, floor))
            r = q
        if front == n - 1:   # the tail wall's ω_c, then its force
            for lane in range(width):
                l = np.uint64(lane)
                S[r + _D + l] = S[r + _U + l]
            _read_turns(S, r, tables, 2, floor, width)
            for lane in range(width):
                l = np.uint64(lane)
                _last_kick(S, r, l, hk, contact(S, r, S[r + _U + l], l, m_exp, floor))
            return front
        return _advance_front(S, r, hk, front, width)

    return sweep


@numba.njit(inline="always")
def _watch_tail(S, t, E, step, tail_wall, base, preload):
    """The first-peak events (events.tail_events) of each lane after step ``step``; returns lanes finished.

    A branch-free screen over the lanes first (vectorised): the rule runs only in a step where some
    lane's tail grain may have turned (events.py's tests, looser), is complete or at its limit.
    """
    hits = 0
    for l in range(W):
        vt = S[t + _V + np.uint64(l)]
        at = S[t + _A + np.uint64(l)]
        vp = E[_V_PREV, l]
        ap = E[_A_PREV, l]
        ke = E[EV.EV_KE_FOUND, l] > 0.0
        complete = ke & ((E[EV.EV_F_FOUND, l] > 0.0) | (not tail_wall[l]))
        net = (not ke) & (E[EV.EV_N_FOUND, l] == 0.0) & push_turns(ap, at)
        arrival = (E[EV.EV_A_FOUND, l] == 0.0) & arrives(vt, E[EV.EV_A_V2, l])
        hits += power_turns(vp, ap, vt, at) | velocity_turns(vp, vt) | (step >= E[_LIMIT, l]) | complete | net \
            | arrival
    finished = 0
    if hits:
        for l in range(W):
            if E[_DONE, l] != 0.0:
                continue
            ut = S[t + _U + np.uint64(l)]
            closed = ut + S[base + _OFF + np.uint64(l)] > 0.0 if preload else ut > 0.0
            found = tail_events(E, l, step, found_flags(E, l), tail_wall[l], closed, S[t + _M + np.uint64(l)],
                                E[_V_PREV, l], E[_A_PREV, l], E[_A_PREV2, l], E[_U_PREV, l],
                                S[t + _V + np.uint64(l)], S[t + _A + np.uint64(l)], ut)
            if peaks_known(found, tail_wall[l]) or step >= E[_LIMIT, l]:
                E[_DONE, l] = step
                finished += 1
    for l in range(W):
        E[_V_PREV, l] = S[t + _V + np.uint64(l)]
        E[_A_PREV2, l] = E[_A_PREV, l]
        E[_A_PREV, l] = S[t + _A + np.uint64(l)]
        E[_U_PREV, l] = S[t + _U + np.uint64(l)]
    return finished


@lru_cache(maxsize=32)
def build_batch_kernel(exponent: float, lossy: bool, switch: str, integrator: str, damping: str = "none",
                       preload: bool = False, variable: bool = False, law_name: str = "power"):
    """Compile (or load from numba's cache) the block integrator for one group.

    The returned ``integrate(S, E, tail_wall, n, rows_swept, W[, tables])`` runs every
    block of ``S`` (blocks × (1 + n) × FIELDS × W, flattened) until all
    its lanes have found their peaks or reached their step limit; per-lane
    results land in ``E`` (blocks × EVENTS × W), lane-rows swept per block in
    ``rows_swept``. With ω(v) (``variable``) ``tables`` (4, K) are the group's
    ω(v) tables.

    Every part is specialised on the group's constants before numba sees it: the sweep
    (:func:`_sweep_of`, :func:`_variable_sweep_of`) and the preload's first force evaluation
    (:func:`_initial_forces_of`) are factories' functions with the constants in their closures, so
    that numba prunes every other law, switch and damping before it inlines them (a constant passed
    down as an argument leaves all of them compiled in at every call site: twice the compile time).
    The kernel reaches them as the global names ``_SWEEP`` and ``_INITIAL``, bound in its own globals
    (cache_key.cached), so that numba's on-disk cache finds the kernel again (cache_key.py).
    """
    if variable and (integrator != "verlet" or damping != "none" or preload):
        raise ValueError("ω(v) is compiled only for the lossy, undamped, unpreloaded Verlet kernel "
                         "(problem.check refuses the other combinations)")
    form, m_exp, floor = law_form(exponent), exponent - 1.0, open_below(exponent)
    located = lossy and switch == "located"
    n_sub = 1 if integrator == "verlet" else 3
    hs0, hs1, hs2 = _HS
    kind = DAMPING[damping]
    law = LAWS[law_name]
    key = variant_key(law, form, lossy, located, kind, preload, variable)   # the cache key: _SWEEP and _INITIAL
    sweep = _variable_sweep_of(law, form, located) if variable else _sweep_of(law, form, lossy, located, kind, preload)

    def integrate(S, E, tail_wall, n, rows_swept, width, tables=None):
        if key < 0:   # never (a compile-time constant): it only makes the cache key
            return
        size = np.uint64((1 + n) * FIELDS * W)
        for b in range(E.shape[0]):
            base = np.uint64(b) * size
            t = base + np.uint64(n * FIELDS * W)
            Eb = E[b]
            twb = tail_wall[b]
            active = 0
            for l in range(W):
                if Eb[_DONE, l] == 0.0:
                    active += 1
            front = 0 if n == 1 else 1
            if preload:  # no row is at rest exactly: sweep them all, from the static state's forces
                front = n - 1
                _INITIAL(S, base, n, m_exp, floor, width)
                for l in range(W):
                    Eb[_V_PREV, l] = S[t + _V + np.uint64(l)]
                    Eb[_A_PREV, l] = S[t + _A + np.uint64(l)]
                    Eb[_U_PREV, l] = S[t + _U + np.uint64(l)]
            step = 0
            rows = 0
            while active > 0:
                step += 1
                rows += (front + 1) * n_sub
                front = _SWEEP(S, base, n, hs0, front, m_exp, floor, width, tables)
                if n_sub == 3:
                    front = _SWEEP(S, base, n, hs1, front, m_exp, floor, width, tables)
                    front = _SWEEP(S, base, n, hs2, front, m_exp, floor, width, tables)
                if front == n - 1:
                    active -= _watch_tail(S, t, Eb, step, twb, base, preload)
                elif step >= Eb[_LIMIT].min():
                    active -= _watch_tail(S, t, Eb, step, twb, base, preload)
            rows_swept[b] = rows

    return cached(integrate, K.KERNEL_OPTIONS, _SWEEP=sweep, _INITIAL=_initial_forces_of(law, form, kind))



def solve_problems(problems: list[ChainProblem]) -> tuple[list[ChainOutcome], BatchTiming]:
    """:func:`solve_batch` of translated problems (problem.py)."""
    return solve_batch([ChainSetup.of(p) for p in problems])


def solve_batch(setups: list[ChainSetup]) -> tuple[list[ChainOutcome], BatchTiming]:
    """Integrate every chain to its first peaks; outcomes in the order given.

    Chains are grouped (same N, exponent, integrator, lossy or not), sorted
    by their expected number of steps and run W at a time.
    """
    outcomes: list[ChainOutcome | None] = [None] * len(setups)
    timing = BatchTiming(0, 0, 0.0)
    groups: dict[tuple, list[int]] = {}
    for index, setup in enumerate(setups):
        groups.setdefault(setup.group, []).append(index)
    for members in groups.values():
        members.sort(key=lambda i: setups[i].estimated_steps())
        results, t = _run_group([setups[i] for i in members])
        timing = timing + t
        for i, result in zip(members, results):
            outcomes[i] = result
    return outcomes, timing


def _pack(setups: list[ChainSetup]):
    """The flat block buffer S, events E and tail-wall flags of a group (padded to W)."""
    n = setups[0].grains
    n_sub = 1 if setups[0].integrator == "verlet" else 3
    weights = (1.0,) if n_sub == 1 else (K.YOSHIDA_W1, K.YOSHIDA_W0, K.YOSHIDA_W1)
    blocks = -(-len(setups) // W)
    padded = setups + [setups[0]] * (blocks * W - len(setups))
    rows = np.zeros((blocks * W, 1 + n, FIELDS))    # lane, row (parameter row first), field
    E = np.zeros((blocks * W, EVENTS))
    tail_wall = np.zeros(blocks * W, dtype=np.bool_)
    for c, s in enumerate(padded):
        for j, w in enumerate(weights):
            step = w * s.dt_us if n_sub > 1 else s.dt_us
            rows[c, :, F_HS + 3 * j] = step
            rows[c, :, F_HS + 3 * j + 1] = 0.5 * step * step
            rows[c, :, F_HS + 3 * j + 2] = 0.5 * step
        rows[c, :, F_KEEP] = s.keep
        rows[c, :, F_PHI] = s.keep   # the history the solver's initial force evaluation leaves
        if s.omega_tables is not None:   # ω(v): keep starts at 1 (s.keep is 1), speed scales in history order
            rows[c, :, F_INVH] = 1.0 / s.dt_us
            rows[c, 0, F_SCALE] = s.speed_scales[n - 1]
            rows[c, 1:-1, F_SCALE] = s.speed_scales[:n - 1]
            rows[c, -1, F_SCALE] = s.speed_scales[n]
        rows[c, 0, F_K] = s.k_head
        rows[c, 1:, F_M] = 1.0 / s.masses_mg
        rows[c, 1:-1, F_K] = s.k_pairs
        rows[c, -1, F_K] = s.k_tail
        if s.u0_mm is not None:      # the static state under a preload
            rows[c, 1:, F_U] = s.u0_mm
            rows[c, 0, F_OFF] = s.tail_offset_mm
        if s.dashpots is not None:   # history order: pairs, head wall, tail wall
            rows[c, 0, F_C] = s.dashpots[n - 1]
            rows[c, 1:-1, F_C] = s.dashpots[:n - 1]
            rows[c, -1, F_C] = s.dashpots[n]
        rows[c, 1, F_V] = s.v0_mm_us
        E[c, :EV.EV_SIZE] = initial_events(n, 0.5 * s.masses_mg[0] * s.v0_mm_us**2, s.masses_mg[-1])
        E[c, _LIMIT] = s.max_steps
        E[c, _DONE] = 0.0 if c < len(setups) else -1.0   # padding lanes never count
        if n == 1:  # the head is the tail: its kinetic energy peaks at t = 0
            E[c, _V_PREV] = s.v0_mm_us
        tail_wall[c] = s.tail_wall
    # (blocks, rows, fields, W): the lane index contiguous
    S = _aligned(rows.reshape(blocks, W, 1 + n, FIELDS).transpose(0, 2, 3, 1).reshape(-1))
    E = np.ascontiguousarray(E.reshape(blocks, W, EVENTS).transpose(0, 2, 1))
    return S, E, np.ascontiguousarray(tail_wall.reshape(blocks, W))


def _aligned(values: np.ndarray, alignment: int = 64) -> np.ndarray:
    """A copy of ``values`` whose data starts on a cache line (each W-lane slot is one line)."""
    raw = np.empty(values.size + alignment // 8, dtype=np.float64)
    start = (-raw.ctypes.data % alignment) // 8
    out = raw[start:start + values.size]
    out[:] = values
    return out


def _run_group(setups: list[ChainSetup]) -> tuple[list[ChainOutcome], BatchTiming]:
    """All chains of one group key, W per block."""
    first = setups[0]
    n = first.grains
    integrate = prepare_kernel(first)
    S, E, tail_wall = _pack(setups)
    rows_swept = np.zeros(E.shape[0], dtype=np.int64)
    start = time.perf_counter()
    integrate(S, E, tail_wall, n, rows_swept, W, *_tables(first))
    kernel_s = time.perf_counter() - start
    ev = E.transpose(0, 2, 1).reshape(-1, EVENTS)
    outcomes = []
    for c, setup in enumerate(setups):
        ke_in = 0.5 * setup.masses_mg[0] * setup.v0_mm_us**2
        outcomes.append(_refine(ev[c], setup, ke_in, int(ev[c, _DONE])))
    grain_steps = n * sum(o.steps for o in outcomes)
    return outcomes, BatchTiming(grain_steps, int(rows_swept.sum()) * W, kernel_s)


def prepare_kernel(setup: ChainSetup):
    """The compiled kernel for a chain's group (compiled or loaded from cache now)."""
    integrate = build_batch_kernel(*setup.kernel)
    _warm_up(integrate, setup.grains, setup.omega_tables is not None)
    return integrate


def _warm_up(integrate, n: int, variable: bool = False) -> None:
    """Compile or load the kernel outside the timed call (a block with nothing to do)."""
    S = np.zeros((1 + n) * FIELDS * W)
    E = np.zeros((1, EVENTS, W))
    E[0, _DONE] = -1.0
    integrate(S, E, np.zeros((1, W), dtype=np.bool_), n, np.zeros(1, dtype=np.int64), W,
              *((NO_TABLES,) if variable else ()))


def _tables(setup: ChainSetup) -> tuple:
    """The kernel's last arguments: the group's ω(v) tables (4, K) as it reads them, or none."""
    return () if setup.omega_tables is None else (np.ascontiguousarray(setup.omega_tables, dtype=float),)


def _refine(events: np.ndarray, setup: ChainSetup, ke_in: float, steps: int) -> ChainOutcome:
    """The first-peak observables from one chain's brackets (observables.first_peaks, as the solver)."""
    dt = setup.dt_us
    peaks = first_peaks(events, grains=setup.grains, tail_mass_mg=setup.masses_mg[-1], ke_in_J=ke_in,
                        k_tail=setup.k_tail, exponent=setup.exponent, dt_us=dt, tail_offset_mm=setup.tail_offset_mm,
                        preload_kN=setup.preload_kN)
    return ChainOutcome(Observables(KE_in_J=float(ke_in), **peaks), dt, steps)
